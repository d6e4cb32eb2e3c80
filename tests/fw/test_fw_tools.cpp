// tools/plot and tools/fw on a real jaco-fw log: jaco-plot writes a PNG,
// jaco-fw-summary recomputes the same tracking figures jaco-fw printed; both find the
// gaps of a log thinned here; jaco-plot --truth against hostsim's truth log; jaco-plot-task.
#include <gtest/gtest.h>

#include <lcm/eventlog.h>

#include <fstream>
#include <string>
#include <vector>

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

// Runs a tool, its output in DIR/NAME.out and .err; returns its exit code.
int tool(const TempDir &d, const std::string &name, const std::vector<std::string> &argv)
{
  return wait_exit(spawn(argv, d.file(name + ".out"), d.file(name + ".err")), 120);
}

bool is_png(const std::string &path)
{
  std::ifstream f(path, std::ios::binary);
  char sig[8] = {0};
  f.read(sig, 8);
  return std::string(sig, 8) == std::string("\x89PNG\r\n\x1a\n", 8);
}

// One lockstep run, its jaco-fw log and hostsim's truth log, shared by the tests below.
class FwLogTools : public ::testing::Test {
 protected:
  static void SetUpTestSuite()
  {
    d_ = new TempDir;
    Hostsim hs(*d_, {"--no-friction", "--no-armature"});
    ASSERT_TRUE(hs.up());
    FwRun r = run_fw(*d_, hs.link(), {"--trajectory", "sinusoid", "--duration", "2"});
    EXPECT_EQ(hs.finish(), 0);
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    log_ = r.log;
    truth_ = hs.truth();
  }
  static void TearDownTestSuite() { delete d_; }
  void SetUp() override { ASSERT_FALSE(log_.empty()); }
  // A copy of src edited by tests/fw/lcmlog_edit.py (the lcm EventLog API).
  static std::string edited(const std::string &src, const std::string &name, const std::vector<std::string> &args)
  {
    std::vector<std::string> argv = {JACO_PYTHON, JACO_LCMLOG_EDIT, src, d_->file(name), "--lcmtypes", JACO_LCMTYPES_PY};
    argv.insert(argv.end(), args.begin(), args.end());
    const int rc = tool(*d_, name + ".edit", argv);
    EXPECT_EQ(rc, 0) << read_text(d_->file(name + ".edit.err"));
    return d_->file(name);
  }
  static TempDir *d_;
  static std::string log_, truth_;
};
TempDir *FwLogTools::d_ = nullptr;
std::string FwLogTools::log_, FwLogTools::truth_;

TEST_F(FwLogTools, ACompleteLogHasNoGaps)
{
  const TempDir &d = *d_;
  ASSERT_EQ(tool(d, "sum", {JACO_SUMMARY_EXE, log_}), 0) << read_text(d.file("sum.err"));
  const std::string text = read_text(d.file("sum.out"));
  EXPECT_NE(text.find("telemetry gaps JOINTS  none"), std::string::npos) << text;
  EXPECT_NE(text.find("telemetry gaps STATUS  none"), std::string::npos) << text;
  EXPECT_EQ(text.find("LOSSY"), std::string::npos) << text;
  ASSERT_EQ(tool(d, "plot", {JACO_PLOT_EXE, log_, "-o", d.file("full.png")}), 0) << read_text(d.file("plot.err"));
  EXPECT_NE(read_text(d.file("plot.out")).find("telemetry gaps: no gaps"), std::string::npos)
      << read_text(d.file("plot.out"));
}

TEST_F(FwLogTools, AThinnedLogIsReportedLossy)
{
  const TempDir &d = *d_;
  // Every 5th message of JACO_FW_JOINTS and of JACO_FW_STATUS left out: 20 % lost.
  const std::string thin = edited(log_, "thin.lcmlog", {"--drop-every", "5", "--channel", "JACO_FW_JOINTS"});
  const std::string thin2 = edited(thin, "thin2.lcmlog", {"--drop-every", "5", "--channel", "JACO_FW_STATUS"});
  EXPECT_EQ(tool(d, "sumthin", {JACO_SUMMARY_EXE, thin2}), 3) << read_text(d.file("sumthin.err"));
  const std::string text = read_text(d.file("sumthin.out"));
  const size_t at = text.find("telemetry gaps JOINTS  ");
  ASSERT_NE(at, std::string::npos) << text;
  long gaps = std::stol(text.substr(at + 23));
  const long msgs = (long)read_fw_log(log_).joints.size();
  // Every 5th dropped; a last message dropped leaves no gap behind it.
  EXPECT_GE(gaps, msgs / 5 - 1) << text;
  EXPECT_LE(gaps, msgs / 5) << text;
  EXPECT_NE(text.find("largest 1 cycles after cycle 4 (t 0.006 s)"), std::string::npos) << text;
  EXPECT_NE(text.find("telemetry gaps STATUS  "), std::string::npos) << text;
  EXPECT_EQ(text.find("telemetry gaps STATUS  none"), std::string::npos) << text;
  EXPECT_NE(text.find("LOSSY LOG"), std::string::npos) << text;

  // One longer gap: JOINTS only, the largest named with its place.
  const std::string one = edited(log_, "one.lcmlog", {"--drop-every", "400", "--channel", "JACO_FW_JOINTS"});
  EXPECT_EQ(tool(d, "sumone", {JACO_SUMMARY_EXE, one}), 3);
  EXPECT_NE(read_text(d.file("sumone.out")).find("largest 1 cycles after cycle 399 (t 0.796 s)"), std::string::npos)
      << read_text(d.file("sumone.out"));

  ASSERT_EQ(tool(d, "plotthin", {JACO_PLOT_EXE, thin2, "-o", d.file("thin.png")}), 0) << read_text(d.file("plotthin.err"));
  const std::string p = read_text(d.file("plotthin.out"));
  EXPECT_NE(p.find("telemetry gaps: " + std::to_string(gaps) + " gaps"), std::string::npos) << p;
  EXPECT_TRUE(is_png(d.file("thin.png")));
}

TEST_F(FwLogTools, SummaryBadInputExits2)
{
  const TempDir &d = *d_;
  EXPECT_EQ(tool(d, "sb1", {JACO_SUMMARY_EXE, d.file("nope.lcmlog")}), 2);
  EXPECT_NE(read_text(d.file("sb1.err")).find("no such file"), std::string::npos);
  EXPECT_EQ(tool(d, "sb2", {JACO_SUMMARY_EXE, truth_}), 2);  // an LCM log without jaco-fw's messages
  EXPECT_NE(read_text(d.file("sb2.err")).find("no JACO_FW_STATUS"), std::string::npos) << read_text(d.file("sb2.err"));
  std::ofstream(d.file("text.lcmlog")) << "not a log\n";
  EXPECT_EQ(tool(d, "sb3", {JACO_SUMMARY_EXE, d.file("text.lcmlog")}), 2) << read_text(d.file("sb3.err"));
  EXPECT_EQ(tool(d, "sb4", {JACO_SUMMARY_EXE, log_, "--period-ms", "-1"}), 2);
  EXPECT_EQ(tool(d, "sb5", {JACO_SUMMARY_EXE}), 2);
  EXPECT_EQ(tool(d, "sb6", {JACO_SUMMARY_EXE, "--help"}), 0);
  EXPECT_NE(read_text(d.file("sb6.out")).find("Exit codes"), std::string::npos) << read_text(d.file("sb6.out"));
}

TEST_F(FwLogTools, TruthPlotOfARealRunAndItsRefusals)
{
  const TempDir &d = *d_;
  const std::string png = d.file("truth.png");
  ASSERT_EQ(tool(d, "tr", {JACO_PLOT_EXE, "--truth", truth_, log_, "-o", png}), 0) << read_text(d.file("tr.err"));
  EXPECT_TRUE(is_png(png));
  const std::string out = read_text(d.file("tr.out"));
  EXPECT_NE(out.find("truth shifted +"), std::string::npos) << out;
  // Measured against true angles of the same run: encoder resolution, far below 0.01 deg.
  const size_t at = out.find(" deg RMS measured - true");
  ASSERT_NE(at, std::string::npos) << out;
  const size_t from = out.rfind(", ", at);
  EXPECT_LT(std::stod(out.substr(from + 2, at - from - 2)), 0.01) << out;

  struct Bad { const char *name; std::vector<std::string> argv; const char *says; };
  const std::string off = edited(truth_, "truth-off.lcmlog", {"--truth-offset-deg", "5"});
  const std::string far = edited(truth_, "truth-far.lcmlog", {"--truth-shift-cycles", "100000"});
  const std::vector<Bad> bad = {
      {"tb1", {JACO_PLOT_EXE, "--truth", d.file("nope.lcmlog"), log_, "-o", d.file("b1.png")}, "no such file"},
      {"tb2", {JACO_PLOT_EXE, "--truth", log_, truth_, "-o", d.file("b2.png")}, "it is a truth log"},  // swapped
      {"tb3", {JACO_PLOT_EXE, "--truth", log_, log_, "-o", d.file("b3.png")}, "no JACO_SIM_TRUTH"},
      {"tb4", {JACO_PLOT_EXE, "--truth", off, log_, "-o", d.file("b4.png")}, "does not match"},
      {"tb5", {JACO_PLOT_EXE, "--truth", far, log_, "-o", d.file("b5.png")}, "do not overlap"},
      {"tb6", {JACO_PLOT_EXE, "--truth", truth_, log_, "-o", d.file("missing/dir/b6.png")}, "does not exist"},
  };
  for (const Bad &b : bad) {
    EXPECT_EQ(tool(d, b.name, b.argv), 2) << b.name << ": " << read_text(d.file(std::string(b.name) + ".err"));
    EXPECT_NE(read_text(d.file(std::string(b.name) + ".err")).find(b.says), std::string::npos)
        << b.name << ": " << read_text(d.file(std::string(b.name) + ".err"));
  }
  for (const char *p : {"b1.png", "b2.png", "b3.png", "b4.png", "b5.png"}) {
    EXPECT_FALSE(std::ifstream(d.file(p)).good()) << p << " written although refused";
  }
}

TEST_F(FwLogTools, PlotTaskRunsUnderItsLauncherAndRefusesBadInput)
{
  const TempDir &d = *d_;
  EXPECT_EQ(tool(d, "pt0", {JACO_PLOT_TASK_EXE, "--help"}), 0) << read_text(d.file("pt0.err"));
  EXPECT_NE(read_text(d.file("pt0.out")).find("Exit codes"), std::string::npos);
  // Under its own shebang (the venv's python): lcm and matplotlib import, PNGs come out.
  ASSERT_EQ(tool(d, "pt1", {JACO_PLOT_TASK_EXE, log_, "-o", d.file("task"), "--metrics", d.file("m.json")}), 0)
      << read_text(d.file("pt1.err"));
  EXPECT_TRUE(is_png(d.file("task_task.png")));
  EXPECT_TRUE(is_png(d.file("task_error.png")));
  EXPECT_NE(read_text(d.file("m.json")).find("\"rms_pos_mm\""), std::string::npos);

  struct Bad { const char *name; std::vector<std::string> argv; const char *says; };
  std::ofstream(d.file("text.lcmlog")) << "not a log\n";
  const std::vector<Bad> bad = {
      {"pb1", {JACO_PLOT_TASK_EXE, d.file("nope.lcmlog"), "-o", d.file("x")}, "no such file"},
      {"pb2", {JACO_PLOT_TASK_EXE, log_}, "required"},
      {"pb3", {JACO_PLOT_TASK_EXE, log_, "-o", d.file("x"), "--xf", "1,2,3"}, "six numbers"},
      {"pb4", {JACO_PLOT_TASK_EXE, log_, "-o", d.file("x"), "--tf", "0"}, "--tf"},
      {"pb5", {JACO_PLOT_TASK_EXE, log_, "-o", d.file("x"), "--period-ms", "nan"}, "--period-ms"},
      {"pb6", {JACO_PLOT_TASK_EXE, truth_, "-o", d.file("x")}, "no RUNNING JACO_FW_JOINTS"},
      {"pb7", {JACO_PLOT_TASK_EXE, d.file("text.lcmlog"), "-o", d.file("x")}, "text.lcmlog"},
      {"pb8", {JACO_PLOT_TASK_EXE, log_, "-o", d.file("missing/dir/x")}, "does not exist"},
      {"pb9", {JACO_PLOT_TASK_EXE, log_, "-o", d.file("x"), "--metrics", d.file("missing/m.json")}, "does not exist"},
      {"pb10", {JACO_PLOT_TASK_EXE, log_, "-o", d.file("x"), "--task-ref", "linear"}, "invalid choice"},
  };
  for (const Bad &b : bad) {
    EXPECT_EQ(tool(d, b.name, b.argv), 2) << b.name << ": " << read_text(d.file(std::string(b.name) + ".err"));
    EXPECT_NE(read_text(d.file(std::string(b.name) + ".err")).find(b.says), std::string::npos)
        << b.name << ": " << read_text(d.file(std::string(b.name) + ".err"));
  }
  EXPECT_FALSE(std::ifstream(d.file("x_task.png")).good()) << "written although refused";
}

// Event stamps of a log, first to last, microseconds (the lcm file format's own header).
long long stamp_span_us(const std::string &path)
{
  lcm_eventlog_t *log = lcm_eventlog_create(path.c_str(), "r");
  if (!log) return -1;
  long long first = -1, last = -1;
  bool decreasing = false;  // a player cannot replay that
  for (lcm_eventlog_event_t *ev; (ev = lcm_eventlog_read_next_event(log)) != nullptr;) {
    if (first < 0) first = ev->timestamp;
    decreasing = decreasing || ev->timestamp < last;
    last = ev->timestamp;
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
  return first < 0 || decreasing ? -1 : last - first;
}

TEST_F(FwLogTools, RetimedLogReplaysOnSimulatedTime)
{
  const TempDir &d = *d_;
  const std::string out = d.file("replay.lcmlog");
  ASSERT_EQ(tool(d, "rt", {JACO_RETIME_EXE, log_, out}), 0) << read_text(d.file("rt.err"));
  const FwLog L = read_fw_log(out);
  ASSERT_FALSE(L.joints.empty());
  // lcm-logplayer paces by the stamps: now the run's simulated span, not the wall time it took.
  const long long sim_us = L.joints.back().utime - L.joints.front().utime;
  EXPECT_EQ(stamp_span_us(out), sim_us);
  EXPECT_EQ(L.joints.size(), read_fw_log(log_).joints.size()) << "every message copied";
  // Bad input: exit 2, nothing written.
  EXPECT_EQ(tool(d, "rt1", {JACO_RETIME_EXE, log_, out}), 2);  // exists, no --force
  EXPECT_NE(read_text(d.file("rt1.err")).find("--force"), std::string::npos);
  EXPECT_EQ(tool(d, "rt2", {JACO_RETIME_EXE, log_, out, "--force"}), 0) << read_text(d.file("rt2.err"));
  EXPECT_EQ(tool(d, "rt3", {JACO_RETIME_EXE, d.file("nope.lcmlog"), d.file("r3.lcmlog")}), 2);
  EXPECT_EQ(tool(d, "rt4", {JACO_RETIME_EXE, log_, d.file("missing/r4.lcmlog")}), 2);
  EXPECT_EQ(tool(d, "rt5", {JACO_RETIME_EXE, log_, log_, "--force"}), 2);
  EXPECT_NE(read_text(d.file("rt5.err")).find("OUT is IN"), std::string::npos);
  std::ofstream(d.file("text.lcmlog")) << "not a log\n";
  EXPECT_EQ(tool(d, "rt6", {JACO_RETIME_EXE, d.file("text.lcmlog"), d.file("r6.lcmlog")}), 2);
  EXPECT_EQ(tool(d, "rt7", {JACO_RETIME_EXE, log_}), 2);
  for (const char *p : {"r3.lcmlog", "r6.lcmlog"}) EXPECT_FALSE(std::ifstream(d.file(p)).good()) << p;
  EXPECT_EQ(tool(d, "rt8", {JACO_RETIME_EXE, "--help"}), 0);
  EXPECT_NE(read_text(d.file("rt8.out")).find("Exit codes"), std::string::npos);
}

}  // namespace
