// jaco-fw options -> core configuration: units, joint map, precedence of the
// command line over the file, and rejection before anything is opened.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

extern "C" {
#include "fw_options.h"
}

namespace {

struct Argv {
  std::vector<std::string> s;
  std::vector<char *> p;
  explicit Argv(std::vector<std::string> a) : s(std::move(a))
  {
    s.insert(s.begin(), "jaco-fw");
    for (auto &x : s) p.push_back(&x[0]);
    p.push_back(nullptr);
  }
  int argc() const { return (int)s.size(); }
  char **argv() { return p.data(); }
};

int parse(fw_options *o, std::vector<std::string> args, std::string *err = nullptr)
{
  Argv a(std::move(args));
  char buf[1024] = "";
  fw_options_default(o);
  int rc = fw_options_parse(o, a.argc(), a.argv(), buf, sizeof buf);
  if (err) *err = buf;
  return rc;
}

TEST(FwOptions, DefaultsAreTheCoreDefaults)
{
  fw_options o;
  ASSERT_EQ(parse(&o, {}), 0);
  jc_config c, d;
  char err[256];
  ASSERT_EQ(fw_options_to_core(&o, &c, err, sizeof err), 0) << err;
  jc_config_default(&d);
  for (int j = 0; j < 6; j++) {
    EXPECT_DOUBLE_EQ(c.gains.kp_1_s2[j], d.gains.kp_1_s2[j]);
    EXPECT_DOUBLE_EQ(c.limits.tau_max_Nm[j], d.limits.tau_max_Nm[j]);
    EXPECT_NEAR(c.limits.tau_rate_Nm_per_cycle[j], d.limits.tau_rate_Nm_per_cycle[j], 1e-12);
    EXPECT_NEAR(c.limits.qd_max_rad_s[j], d.limits.qd_max_rad_s[j], 1e-12);
    EXPECT_EQ(c.joint_map.sign[j], 1);
  }
  EXPECT_NEAR(c.limits.track_pos_err_max_m, d.limits.track_pos_err_max_m, 1e-15);
  EXPECT_NEAR(c.limits.track_rot_err_max_rad, d.limits.track_rot_err_max_rad, 1e-15);
  EXPECT_EQ(c.period_ns, 2000000);
  EXPECT_EQ(c.reply_timeout_ns, 1800000);  // 0.9 period in realtime
  EXPECT_STREQ(c.controller, "ct_joint_pd");
}

TEST(FwOptions, JointMapAndUnitsReachTheCore)
{
  fw_options o;
  ASSERT_EQ(parse(&o, {"--joint2-sign", "-1", "--joint2-offset-deg", "12.5", "--joint4-torque-sign", "-1",
                       "--joint5-tau-rate-Nm-s", "100", "--joint1-qd-max-deg-s", "36", "--joint3-amplitude-deg",
                       "-10", "--clock", "lockstep", "--link-startup-timeout-ms", "20",
                       "--limits-track-pos-err-max-mm", "30", "--limits-track-rot-err-max-deg", "10"}),
            0);
  jc_config c;
  char err[256];
  ASSERT_EQ(fw_options_to_core(&o, &c, err, sizeof err), 0) << err;
  EXPECT_EQ(c.joint_map.sign[1], -1);
  EXPECT_DOUBLE_EQ(c.joint_map.zero_offset_deg[1], 12.5);
  EXPECT_EQ(c.joint_map.torque_meas_sign[3], -1);
  EXPECT_EQ(c.joint_map.sign[0], 1);
  EXPECT_NEAR(c.limits.tau_rate_Nm_per_cycle[4], 0.2, 1e-12);  // 100 Nm/s x 2 ms
  EXPECT_NEAR(c.limits.qd_max_rad_s[0], 36.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(c.traj.amplitude_rad[2], -10.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(c.limits.track_pos_err_max_m, 0.030, 1e-15);
  EXPECT_NEAR(c.limits.track_rot_err_max_rad, 10.0 * M_PI / 180.0, 1e-12);
  EXPECT_EQ(c.reply_timeout_ns, 100000000);   // lockstep default
  EXPECT_EQ(c.startup_timeout_ns, 100000000); // raised to the reply timeout in lockstep
}

TEST(FwOptions, CommandLineOverridesTheFileWhateverTheOrder)
{
  char path[] = "/tmp/jaco-fwopt-XXXXXX";
  int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  const char text[] = "[link]\nbaud = 2000000\n[joint1]\nkp = 10\n";
  ASSERT_EQ(write(fd, text, sizeof text - 1), (ssize_t)(sizeof text - 1));
  close(fd);
  fw_options o;
  ASSERT_EQ(parse(&o, {"--baud", "1000000", "--config", path}), 0);
  EXPECT_EQ(o.baud, 1000000u);
  EXPECT_DOUBLE_EQ(o.kp_1_s2[0], 10.0);
  unlink(path);
}

TEST(FwOptions, BadValuesAreNamed)
{
  fw_options o;
  std::string err;
  EXPECT_EQ(parse(&o, {"--joint7-kp", "1"}, &err), FW_EXIT_USAGE);
  EXPECT_NE(err.find("--joint7-kp"), std::string::npos) << err;
  EXPECT_EQ(parse(&o, {"--joint4-tau-max-Nm", "7"}, &err), FW_EXIT_USAGE);  // above the K-58 peak
  EXPECT_NE(err.find("tau_max_Nm"), std::string::npos) << err;
  EXPECT_EQ(parse(&o, {"--joint1-qd-max-deg-s", "80"}, &err), FW_EXIT_USAGE);  // above no-load speed
  EXPECT_EQ(parse(&o, {"--rt-priority", "100"}, &err), FW_EXIT_USAGE);
  EXPECT_EQ(parse(&o, {"--limits-track-pos-err-max-mm", "0"}, &err), FW_EXIT_USAGE);  // must be > 0
  EXPECT_NE(err.find("track_pos_err_max_mm"), std::string::npos) << err;
  EXPECT_EQ(parse(&o, {"--limits-track-rot-err-max-deg", "nan"}, &err), FW_EXIT_USAGE);
  EXPECT_EQ(parse(&o, {"--duration"}, &err), FW_EXIT_USAGE);
  EXPECT_NE(err.find("needs a value"), std::string::npos) << err;
  EXPECT_EQ(parse(&o, {"--allow-non-rt", "extra"}, &err), FW_EXIT_USAGE);
  EXPECT_NE(err.find("extra"), std::string::npos) << err;
  // Sign 0 passes the range check but not the core mapping.
  ASSERT_EQ(parse(&o, {"--joint2-sign", "0"}), 0);
  jc_config c;
  char buf[256];
  EXPECT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), FW_EXIT_USAGE);
  EXPECT_NE(std::string(buf).find("joint2"), std::string::npos) << buf;
  ASSERT_EQ(parse(&o, {"--joint2-q-min-deg", "10", "--joint2-q-max-deg", "5"}), 0);
  EXPECT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), FW_EXIT_USAGE);
}

TEST(FwOptions, ShippedExampleIsTheDefaults)
{
  fw_options o;
  std::string err;
  ASSERT_EQ(parse(&o, {"--config", JACO_EXAMPLE_INI}, &err), 0) << err;
  fw_options d;
  fw_options_default(&d);
  char a[65536], b[65536];
  FILE *fa = fmemopen(a, sizeof a, "w");
  FILE *fb = fmemopen(b, sizeof b, "w");
  fw_options_print_ini(&o, fa);
  fw_options_print_ini(&d, fb);
  fclose(fa);
  fclose(fb);
  EXPECT_STREQ(a, b) << "config/jaco-fw.ini differs from the defaults: regenerate it with --print-config";
}

}  // namespace
