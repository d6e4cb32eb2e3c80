// tools/plot and tools/fw on a real jaco-fw log: jaco-plot writes a PNG,
// jaco-fw-summary recomputes the same tracking figures jaco-fw printed.
#include <gtest/gtest.h>

#include <fstream>

#include "hil_util.h"

using namespace hil;

namespace {

TEST(FwTools, PlotAndSummaryReadAJacoFwLog)
{
  TempDir d;
  Hostsim hs(d, {"--no-friction", "--no-armature"});
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--trajectory", "sinusoid", "--duration", "4"});
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  Summary fw = parse_summary(r.out);
  ASSERT_TRUE(fw.ok);

  std::string png = d.file("plot.png");
  int rc = wait_exit(spawn({JACO_PLOT_EXE, r.log, "-o", png}, d.file("plot.out"), d.file("plot.err")), 120);
  ASSERT_EQ(rc, 0) << read_text(d.file("plot.err"));
  std::ifstream f(png, std::ios::binary);
  char sig[8] = {0};
  f.read(sig, 8);
  EXPECT_EQ(std::string(sig, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  f.seekg(0, std::ios::end);
  EXPECT_GT(f.tellg(), 20000) << "a 12-panel plot is larger than that";

  rc = wait_exit(spawn({JACO_SUMMARY_EXE, r.log}, d.file("sum.out"), d.file("sum.err")), 120);
  ASSERT_EQ(rc, 0) << read_text(d.file("sum.err"));
  std::string text = read_text(d.file("sum.out"));
  Summary s = parse_summary(text + "final state            X\n");
  ASSERT_TRUE(s.ok) << text;
  for (int j = 0; j < 6; j++) {
    // jaco-fw prints 4 decimals; both computed from the same records.
    EXPECT_NEAR(s.rms_deg[j], fw.rms_deg[j], 1.5e-4) << "joint " << j + 1;
    EXPECT_NEAR(s.max_deg[j], fw.max_deg[j], 1.5e-4) << "joint " << j + 1;
  }
  EXPECT_NE(text.find("TORQUE_ENTRY -> RUNNING (TORQUE_MODE)"), std::string::npos) << text;

  // Bad input: a clear message and a non-zero exit.
  rc = wait_exit(spawn({JACO_PLOT_EXE, d.file("nope.lcmlog")}, d.file("p2.out"), d.file("p2.err")), 60);
  EXPECT_NE(rc, 0);
  EXPECT_NE(read_text(d.file("p2.err")).find("no such file"), std::string::npos);
}

}  // namespace
