// jaco-fw-config-gen round trip: the configuration compiled into an MCU image
// (generated at build time for jaco-fw-hostsim.ini and the main job's options)
// is what jaco-fw makes of the same options: the same --print-config text, the
// same fw_options bit for bit, the same jc_config.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

extern "C" {
#include "fw_config_builtin.h"
#include "fw_options.h"
}

namespace {

// The generator's jaco-fw options, as the build passed them ('|'-separated).
std::vector<std::string> gen_args()
{
  std::vector<std::string> out;
  std::string s = JACO_GEN_ARGS;
  size_t at = 0;
  for (size_t sep; (sep = s.find('|', at)) != std::string::npos; at = sep + 1) {
    out.push_back(s.substr(at, sep - at));
  }
  out.push_back(s.substr(at));
  return out;
}

int parse(fw_options *o, std::vector<std::string> args, std::string *err)
{
  args.insert(args.begin(), "jaco-fw");
  std::vector<char *> p;
  for (auto &a : args) p.push_back(&a[0]);
  p.push_back(nullptr);
  char buf[1024] = "";
  fw_options_default(o);
  int rc = fw_options_parse(o, (int)args.size(), p.data(), buf, sizeof buf);
  *err = buf;
  return rc;
}

std::string print_ini(const fw_options &o)
{
  char *buf = nullptr;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  fw_options_print_ini(&o, f);
  fclose(f);
  std::string s(buf, len);
  free(buf);
  return s;
}

// stdout of jaco-fw with args (quoted for the shell).
std::string run_jaco_fw(const std::vector<std::string> &args, int *status)
{
  std::string cmd = "'" JACO_FW_EXE "'";
  for (const auto &a : args) cmd += " '" + a + "'";
  FILE *p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while (p && (n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  *status = p ? pclose(p) : -1;
  return out;
}

TEST(FwConfigGen, BuiltinPrintsWhatJacoFwPrints)
{
  auto args = gen_args();
  ASSERT_GE(args.size(), 2u);
  args.push_back("--print-config");
  int status = -1;
  const std::string want = run_jaco_fw(args, &status);
  ASSERT_EQ(status, 0);
  ASSERT_GT(want.size(), 1000u);
  EXPECT_NE(want.find("controller = ct_joint_pd"), std::string::npos);
  EXPECT_EQ(print_ini(fw_config_builtin), want);
  EXPECT_EQ(std::string(fw_config_builtin_ini), want);
}

TEST(FwConfigGen, SourceNamesTheOptions)
{
  std::string joined;
  for (const auto &a : gen_args()) joined += (joined.empty() ? "" : " ") + a;
  EXPECT_EQ(std::string(fw_config_builtin_source), joined);
  EXPECT_EQ(std::string(fw_config_builtin_source).rfind("--config /", 0), 0u);
}

TEST(FwConfigGen, BuiltinIsTheParsedOptionsBitForBit)
{
  fw_options parsed;
  std::string err;
  ASSERT_EQ(parse(&parsed, gen_args(), &err), 0) << err;
  // Both have zero padding: fw_options_default memsets, the builtin is static.
  EXPECT_EQ(std::memcmp(&parsed, &fw_config_builtin, sizeof parsed), 0);
  // Not a decimal-exact double, so the hex float carried every bit.
  EXPECT_EQ(fw_config_builtin.fric_eps_deg_s, parsed.fric_eps_deg_s);
  EXPECT_EQ(fw_config_builtin.fric_eps_deg_s, 1.15);
  EXPECT_EQ(fw_config_builtin.duration_s, 16.0);
  EXPECT_EQ(fw_config_builtin.clock, (int)FW_CLOCK_LOCKSTEP);
  EXPECT_STREQ(fw_config_builtin.trajectory, "sinusoid");

  // The comparison sees a one-option difference.
  auto other = gen_args();
  other.push_back("--duration");
  other.push_back("17");
  fw_options moved;
  ASSERT_EQ(parse(&moved, other, &err), 0) << err;
  EXPECT_NE(std::memcmp(&moved, &fw_config_builtin, sizeof moved), 0);
}

TEST(FwConfigGen, CoreConfigurationIsJacoFws)
{
  fw_options parsed;
  std::string err;
  ASSERT_EQ(parse(&parsed, gen_args(), &err), 0) << err;
  jc_config from_fw, from_builtin, mcu;
  std::memset(&from_fw, 0, sizeof from_fw);
  std::memset(&from_builtin, 0, sizeof from_builtin);
  std::memset(&mcu, 0, sizeof mcu);
  char e[512] = "";
  ASSERT_EQ(fw_options_to_core(&parsed, &from_fw, e, sizeof e), 0) << e;
  ASSERT_EQ(fw_options_to_core(&fw_config_builtin, &from_builtin, e, sizeof e), 0) << e;
  // What the MCU's fw_options_to_core does (no device name to check).
  ASSERT_EQ(fw_options_convert(&fw_config_builtin, &mcu, e, sizeof e), 0) << e;
  EXPECT_EQ(std::memcmp(&from_fw, &from_builtin, sizeof from_fw), 0);
  EXPECT_EQ(std::memcmp(&from_fw, &mcu, sizeof from_fw), 0);
  EXPECT_STREQ(from_builtin.controller, "ct_joint_pd");
  EXPECT_GT(from_builtin.gains.fric_coulomb_Nm[0], 0.0);  // hostsim.ini's friction

  // The comparison sees a one-key difference in the core.
  auto other = gen_args();
  other.push_back("--joint1-kp");
  other.push_back("101");
  fw_options moved;
  ASSERT_EQ(parse(&moved, other, &err), 0) << err;
  jc_config c;
  std::memset(&c, 0, sizeof c);
  ASSERT_EQ(fw_options_to_core(&moved, &c, e, sizeof e), 0) << e;
  EXPECT_NE(std::memcmp(&c, &from_builtin, sizeof c), 0);
}

}  // namespace
