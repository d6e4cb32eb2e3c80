// jaco-fw options -> core configuration: units, joint map, precedence of the
// command line over the file, and rejection before anything is opened.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <sstream>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <set>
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

TEST(FwOptions, PlanKeysReachTheCore)
{
  fw_options o;
  jc_config c;
  char err[256];
  ASSERT_EQ(parse(&o, {}), 0);
  ASSERT_EQ(fw_options_to_core(&o, &c, err, sizeof err), 0) << err;
  EXPECT_EQ(c.plan_command, 0x200);  // the latest real-arm client's plan
  EXPECT_FALSE(c.plan_round_robin);
  const int kp[6] = {1000, 1500, 1000, 1750, 1750, 1750};
  for (int j = 0; j < 6; j++) {
    EXPECT_EQ(c.torque_kp_0x200[j], kp[j]) << j;
    EXPECT_EQ(c.control_mode_0x200[j], 1) << j;
    EXPECT_EQ(c.damping_0x200[j], 0) << j;
  }
  ASSERT_EQ(parse(&o, {"--plan-command", "0x14"}), 0);
  ASSERT_EQ(fw_options_to_core(&o, &c, err, sizeof err), 0) << err;
  EXPECT_EQ(c.plan_command, 0x14);
  ASSERT_EQ(parse(&o, {"--plan-round-robin", "--joint3-torque-kp-0x200", "1200", "--joint6-control-mode-0x200", "2",
                       "--joint2-damping-0x200", "7"}),
            0);
  ASSERT_EQ(fw_options_to_core(&o, &c, err, sizeof err), 0) << err;
  EXPECT_EQ(c.plan_command, 0x200);
  EXPECT_TRUE(c.plan_round_robin);
  EXPECT_EQ(c.torque_kp_0x200[2], 1200);
  EXPECT_EQ(c.control_mode_0x200[5], 2);
  EXPECT_EQ(c.damping_0x200[1], 7);
  std::string e;
  EXPECT_EQ(parse(&o, {"--plan-command", "0x15"}, &e), FW_EXIT_USAGE);
  EXPECT_NE(e.find("plan"), std::string::npos) << e;
}

// [model] scalar: the names in the order of jc_model_scalar_t, from the
// command line and the file; any other name is a usage error naming the key.
TEST(FwOptions, ModelScalarReachesTheCore)
{
  fw_options o;
  jc_config c;
  char err[256];
  ASSERT_EQ(parse(&o, {}), 0);
  ASSERT_EQ(fw_options_to_core(&o, &c, err, sizeof err), 0) << err;
  EXPECT_EQ(c.model_scalar, JC_MODEL_SCALAR_DOUBLE);
  const jc_model_scalar_t all[] = {JC_MODEL_SCALAR_DOUBLE, JC_MODEL_SCALAR_FLOAT, JC_MODEL_SCALAR_FIXED};
  for (jc_model_scalar_t s : all) {
    ASSERT_EQ(parse(&o, {"--model-scalar", jc_model_scalar_name(s)}), 0);
    ASSERT_EQ(fw_options_to_core(&o, &c, err, sizeof err), 0) << err;
    EXPECT_EQ(c.model_scalar, s) << jc_model_scalar_name(s);
  }
  char path[] = "/tmp/fw_options_scalar_XXXXXX";
  int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  const char ini[] = "[model]\nscalar = fixed\n";
  ASSERT_EQ(write(fd, ini, sizeof ini - 1), (ssize_t)(sizeof ini - 1));
  close(fd);
  ASSERT_EQ(parse(&o, {"--config", path}), 0);
  ASSERT_EQ(fw_options_to_core(&o, &c, err, sizeof err), 0) << err;
  EXPECT_EQ(c.model_scalar, JC_MODEL_SCALAR_FIXED);
  ASSERT_EQ(parse(&o, {"--config", path, "--model-scalar", "float"}), 0);
  ASSERT_EQ(fw_options_to_core(&o, &c, err, sizeof err), 0) << err;
  EXPECT_EQ(c.model_scalar, JC_MODEL_SCALAR_FLOAT);
  unlink(path);
  std::string e;
  for (const char *bad : {"single", "Double", "", "int32", "1"}) {
    EXPECT_EQ(parse(&o, {"--model-scalar", bad}, &e), FW_EXIT_USAGE) << bad;
    EXPECT_NE(e.find("[model] scalar"), std::string::npos) << e;
  }
}

// What is counted in cycles keeps its time at 1 kHz: the key is in 2 ms cycles.
TEST(FwOptions, CycleCountsAndRatesScaleWithThePeriod)
{
  fw_options o;
  jc_config c500, c1k, c3;
  char err[256];
  ASSERT_EQ(parse(&o, {}), 0);
  ASSERT_EQ(fw_options_to_core(&o, &c500, err, sizeof err), 0) << err;
  ASSERT_EQ(parse(&o, {"--run-period-ms", "1"}), 0);
  ASSERT_EQ(fw_options_to_core(&o, &c1k, err, sizeof err), 0) << err;
  EXPECT_EQ(c1k.period_ns, 1000000);
  EXPECT_EQ(c1k.max_consecutive_misses, 2u * c500.max_consecutive_misses);  // 10 ms either way
  EXPECT_EQ(c1k.gravity_cycles, 2u * c500.gravity_cycles);                  // 100 ms
  EXPECT_EQ(c1k.gravity_max_misses, 2u * c500.gravity_max_misses);
  EXPECT_EQ(c1k.stop_ramp_ns, c500.stop_ramp_ns);                           // already in time
  EXPECT_EQ(c1k.stop_brake_ns, c500.stop_brake_ns);
  EXPECT_DOUBLE_EQ(c1k.gains.period_s, 0.001);
  for (int j = 0; j < 6; j++)
    EXPECT_NEAR(c1k.limits.tau_rate_Nm_per_cycle[j], c500.limits.tau_rate_Nm_per_cycle[j] / 2.0, 1e-12);  // Nm/s
  EXPECT_EQ(c1k.reply_timeout_ns, 900000);  // 0.9 period in realtime
  // Rounded up: 5 cycles at 2 ms are 10 ms = 4 cycles at 3 ms.
  ASSERT_EQ(parse(&o, {"--run-period-ms", "3", "--limits-max-consecutive-misses", "5",
                       "--startup-gravity-max-misses", "0"}),
            0);
  ASSERT_EQ(fw_options_to_core(&o, &c3, err, sizeof err), 0) << err;
  EXPECT_EQ(c3.max_consecutive_misses, 4u);
  EXPECT_EQ(c3.gravity_max_misses, 0u);
  EXPECT_EQ(c3.gravity_cycles, 34u);  // 50 x 2 / 3 = 33.3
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

// --device sim:PATH is checked with the options: a name the simulation link
// cannot take is a usage error before anything is opened; any path is taken.
TEST(FwOptions, SimLinkDeviceNamesAreChecked)
{
  fw_options o;
  jc_config c;
  char buf[512];
  ASSERT_EQ(parse(&o, {"--device", "sim:"}), 0);
  EXPECT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), FW_EXIT_USAGE);
  EXPECT_NE(std::string(buf).find("link.device (--device): 'sim:' needs a socket path"), std::string::npos) << buf;
  ASSERT_EQ(parse(&o, {"--device", "sim:/tmp/" + std::string(110, 's')}), 0);
  EXPECT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), FW_EXIT_USAGE);
  EXPECT_NE(std::string(buf).find("longer than the 107"), std::string::npos) << buf;
  ASSERT_EQ(parse(&o, {"--device", "sim:/nobody/listens/here.sock"}), 0);
  EXPECT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), 0) << buf;
  ASSERT_EQ(parse(&o, {"--device", "/dev/ttyUSB3"}), 0);
  EXPECT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), 0) << buf;
}

// [teleop]: every setting of jc_tp_cfg in the units of its key.
TEST(FwOptions, TeleopKeysReachTheCore)
{
  fw_options o;
  jc_config c, d;
  char err[512];
  jc_config_default(&d);
  ASSERT_EQ(parse(&o, {}), 0);
  ASSERT_EQ(fw_options_to_core(&o, &c, err, sizeof err), 0) << err;
  EXPECT_EQ(memcmp(c.teleop.map, d.teleop.map, sizeof c.teleop.map), 0);
  EXPECT_EQ(memcmp(c.teleop.sign, d.teleop.sign, sizeof c.teleop.sign), 0);
  EXPECT_EQ(c.teleop.input_max_age_ns, d.teleop.input_max_age_ns);
  EXPECT_NEAR(c.teleop.joint_margin_rad, d.teleop.joint_margin_rad, 1e-15);
  EXPECT_FALSE(c.fingers) << "auto: off with another trajectory";
  EXPECT_EQ(c.finger_lost_misses, 5u);
  ASSERT_EQ(parse(&o, {"--trajectory", "teleop", "--teleop-map", " 1, 0,2,3 ,4,5", "--teleop-sign", "-1,1,1,1,1,-1",
                       "--teleop-input-range", "500", "--teleop-v-max-m-s", "0.1", "--teleop-w-max-rad-s", "0.5",
                       "--teleop-dead-band", "0.1", "--teleop-a-max-m-s2", "2", "--teleop-alpha-max-rad-s2", "3",
                       "--teleop-box-min-y-m", "-0.5", "--teleop-box-max-z-m", "0.7", "--teleop-joint-margin-deg", "10",
                       "--teleop-clik-gain-1-s", "15", "--teleop-dls-lambda-m", "0.02", "--teleop-input-max-age-ms", "80",
                       "--teleop-finger-axis", "5", "--teleop-finger-sign", "-1", "--teleop-finger-speed-deg-s", "30",
                       "--teleop-finger-min-deg", "5", "--teleop-finger-max-deg", "100", "--teleop-button-fingers", "3",
                       "--teleop-button-mode", "4", "--teleop-start-mode", "rotation", "--teleop-finger-lost-misses", "9"}),
            0);
  ASSERT_EQ(fw_options_to_core(&o, &c, err, sizeof err), 0) << err;
  const uint8_t map[6] = {1, 0, 2, 3, 4, 5};
  const int8_t sign[6] = {-1, 1, 1, 1, 1, -1};
  EXPECT_EQ(memcmp(c.teleop.map, map, 6), 0);
  EXPECT_EQ(memcmp(c.teleop.sign, sign, 6), 0);
  EXPECT_DOUBLE_EQ(c.teleop.input_range, 500);
  EXPECT_DOUBLE_EQ(c.teleop.v_max_m_s, 0.1);
  EXPECT_DOUBLE_EQ(c.teleop.w_max_rad_s, 0.5);
  EXPECT_DOUBLE_EQ(c.teleop.dead_band, 0.1);
  EXPECT_DOUBLE_EQ(c.teleop.a_max_m_s2, 2);
  EXPECT_DOUBLE_EQ(c.teleop.alpha_max_rad_s2, 3);
  EXPECT_DOUBLE_EQ(c.teleop.box_min_m[1], -0.5);
  EXPECT_DOUBLE_EQ(c.teleop.box_max_m[2], 0.7);
  EXPECT_NEAR(c.teleop.joint_margin_rad, 10 * M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(c.teleop.clik_gain_1_s, 15);
  EXPECT_DOUBLE_EQ(c.teleop.dls_lambda, 0.02);
  EXPECT_EQ(c.teleop.input_max_age_ns, 80000000);
  EXPECT_EQ(c.teleop.finger_axis, 5u);
  EXPECT_EQ(c.teleop.finger_sign, -1);
  EXPECT_DOUBLE_EQ(c.teleop.finger_v_max_deg_s, 30);
  EXPECT_DOUBLE_EQ(c.teleop.finger_min_deg, 5);
  EXPECT_DOUBLE_EQ(c.teleop.finger_max_deg, 100);
  EXPECT_EQ(c.teleop.button_fingers, 3u);
  EXPECT_EQ(c.teleop.button_mode, 4u);
  EXPECT_EQ(c.teleop.start_mode, JC_TP_MODE_ROTATION);
  EXPECT_EQ(c.finger_lost_misses, 9u);
  EXPECT_TRUE(c.fingers) << "auto: on with trajectory teleop";
  EXPECT_STREQ(c.trajectory, "teleop");
  ASSERT_EQ(parse(&o, {"--trajectory", "teleop", "--teleop-fingers", "off"}), 0);
  ASSERT_EQ(fw_options_to_core(&o, &c, err, sizeof err), 0) << err;
  EXPECT_FALSE(c.fingers);
  ASSERT_EQ(parse(&o, {"--trajectory", "hold", "--teleop-fingers", "on"}), 0);
  ASSERT_EQ(fw_options_to_core(&o, &c, err, sizeof err), 0) << err;
  EXPECT_TRUE(c.fingers);
  EXPECT_EQ(jc_tp_cfg_check(&c.teleop), JC_CTRL_OK);
}

// Every bad [teleop] value is a usage error naming its key.
TEST(FwOptions, BadTeleopValuesAreNamed)
{
  struct Case {
    std::vector<std::string> args;
    std::string key;
  };
  const std::vector<Case> cases = {
      {{"--teleop-map", "0,1,1,3,4,5"}, "map"},
      {{"--teleop-map", "0,1,2,3,4"}, "map"},
      {{"--teleop-map", "0,1,2,3,4,6"}, "map"},
      {{"--teleop-map", "0,1,2,3,4,5,"}, "map"},
      {{"--teleop-map", "0;1;2;3;4;5"}, "map"},
      {{"--teleop-map", "a,1,2,3,4,5"}, "map"},
      {{"--teleop-sign", "1,1,1,1,1,0"}, "sign"},
      {{"--teleop-sign", "1,1,1,1,1,2"}, "sign"},
      {{"--teleop-sign", "1,1,1,1,1"}, "sign"},
      {{"--teleop-box-min-x-m", "0.6"}, "box_min_x_m"},
      {{"--teleop-box-max-y-m", "-0.8"}, "box_min_y_m"},
      {{"--teleop-box-min-z-m", "0.9"}, "box_min_z_m"},
      {{"--teleop-box-max-z-m", "1.5"}, "box_max_z_m"},
      {{"--teleop-finger-sign", "0"}, "finger_sign"},
      {{"--teleop-finger-min-deg", "120"}, "finger_min_deg"},
      {{"--teleop-button-mode", "0"}, "button_mode"},
      {{"--teleop-button-fingers", "32"}, "button_fingers"},
      {{"--teleop-finger-axis", "6"}, "finger_axis"},
      {{"--teleop-dead-band", "1"}, "dead_band"},
      {{"--teleop-v-max-m-s", "0"}, "v_max_m_s"},
      {{"--teleop-input-max-age-ms", "0"}, "input_max_age_ms"},
      {{"--teleop-start-mode", "fingers"}, "start_mode"},
      {{"--teleop-source", "mouse"}, "source"},
      {{"--teleop-fingers", "maybe"}, "fingers"},
      {{"--teleop-finger-lost-misses", "0"}, "finger_lost_misses"},
      {{"--teleop-socket", std::string(120, 's')}, "socket"},
  };
  for (const Case &c : cases) {
    for (const char *traj : {"teleop", "hold"}) {
      fw_options o;
      std::string perr;
      std::vector<std::string> args = c.args;
      args.push_back("--trajectory");
      args.push_back(traj);
      int rc = parse(&o, args, &perr);
      if (rc == 0) {
        jc_config cfg;
        char err[512];
        rc = fw_options_to_core(&o, &cfg, err, sizeof err);
        perr = err;
      }
      EXPECT_EQ(rc, FW_EXIT_USAGE) << c.args[0] << " " << c.args[1];
      // The parser names "[teleop] key", the conversion "teleop.key (--teleop-key)".
      EXPECT_NE(perr.find(c.key), std::string::npos) << perr;
      EXPECT_NE(perr.find("teleop"), std::string::npos) << perr;
    }
  }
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

// Every task-space key, set to a value away from its default, lands in the
// matching jc_ctrl_gains field (units converted); the others keep their defaults.
struct KeyCase {
  std::string option;
  std::string value;
  double expect;                                 // in core units
  std::function<double(const jc_ctrl_gains &)> get;
};

std::vector<KeyCase> task_key_cases()
{
  const double d2r = M_PI / 180.0;
  std::vector<KeyCase> v;
  const char *ax[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; i++) {
    std::string a = ax[i];
    double k = 1.0 + i;  // distinct per axis: a wrong index fails
    v.push_back({"--task-kp-pos-" + a + "-N-m", std::to_string(300 + k), 300 + k,
                 [i](const jc_ctrl_gains &g) { return g.jt_kp_pos_N_m[i]; }});
    v.push_back({"--task-ki-pos-" + a + "-N-ms", std::to_string(100 + k), 100 + k,
                 [i](const jc_ctrl_gains &g) { return g.jt_ki_pos_N_ms[i]; }});
    v.push_back({"--task-kd-pos-" + a + "-Ns-m", std::to_string(30 + k), 30 + k,
                 [i](const jc_ctrl_gains &g) { return g.jt_kd_pos_Ns_m[i]; }});
    v.push_back({"--task-kp-ori-" + a + "-Nm-rad", std::to_string(10 + k), 10 + k,
                 [i](const jc_ctrl_gains &g) { return g.jt_kp_ori_Nm_rad[i]; }});
    v.push_back({"--task-ki-ori-" + a + "-Nm-rads", std::to_string(4 + k), 4 + k,
                 [i](const jc_ctrl_gains &g) { return g.jt_ki_ori_Nm_rads[i]; }});
    v.push_back({"--task-kd-ori-" + a + "-Nms-rad", std::to_string(0.25 + k), 0.25 + k,
                 [i](const jc_ctrl_gains &g) { return g.jt_kd_ori_Nms_rad[i]; }});
    v.push_back({"--posture-kp-pos-" + a + "-1-s", std::to_string(50 + k), 50 + k,
                 [i](const jc_ctrl_gains &g) { return g.pr_kp_pos_1_s[i]; }});
    v.push_back({"--posture-ki-pos-" + a + "-1-s2", std::to_string(12 + k), 12 + k,
                 [i](const jc_ctrl_gains &g) { return g.pr_ki_pos_1_s2[i]; }});
    v.push_back({"--posture-kd-pos-" + a, std::to_string(1.5 + k), 1.5 + k,
                 [i](const jc_ctrl_gains &g) { return g.pr_kd_pos[i]; }});
    v.push_back({"--posture-kp-ori-" + a + "-1-s", std::to_string(15 + k), 15 + k,
                 [i](const jc_ctrl_gains &g) { return g.pr_kp_ori_1_s[i]; }});
    v.push_back({"--posture-ki-ori-" + a + "-1-s2", std::to_string(6 + k), 6 + k,
                 [i](const jc_ctrl_gains &g) { return g.pr_ki_ori_1_s2[i]; }});
    v.push_back({"--posture-kd-ori-" + a, std::to_string(1 + k), 1 + k,
                 [i](const jc_ctrl_gains &g) { return g.pr_kd_ori[i]; }});
  }
  v.push_back({"--task-f-max-N", "42", 42, [](const jc_ctrl_gains &g) { return g.jt_f_max_N; }});
  v.push_back({"--task-mu-max-Nm", "4.5", 4.5, [](const jc_ctrl_gains &g) { return g.jt_mu_max_Nm; }});
  v.push_back({"--task-i-pos-max-m-s", "0.07", 0.07, [](const jc_ctrl_gains &g) { return g.task_i_pos_max_m_s; }});
  v.push_back({"--task-i-ori-max-rad-s", "0.3", 0.3, [](const jc_ctrl_gains &g) { return g.task_i_ori_max_rad_s; }});
  for (int j = 0; j < 6; j++) {
    std::string s = "--joint" + std::to_string(j + 1) + "-";
    double k = 0.01 * (j + 1);
    v.push_back({s + "armature-kgm2", std::to_string(0.1 + k), 0.1 + k,
                 [j](const jc_ctrl_gains &g) { return g.armature_kgm2[j]; }});
    v.push_back({s + "qd-soft-deg-s", std::to_string(40.0 + j), (40.0 + j) * d2r,
                 [j](const jc_ctrl_gains &g) { return g.jt_qd_soft_rad_s[j]; }});
    v.push_back({s + "kd-soft-Nms-rad", std::to_string(1.0 + k), 1.0 + k,
                 [j](const jc_ctrl_gains &g) { return g.jt_kd_soft_Nms_rad[j]; }});
    v.push_back({s + "posture-kv-1-s", std::to_string(100.0 + j), 100.0 + j,
                 [j](const jc_ctrl_gains &g) { return g.pr_kv_1_s[j]; }});
    v.push_back({s + "posture-qd-max-deg-s", std::to_string(30.0 + j), (30.0 + j) * d2r,
                 [j](const jc_ctrl_gains &g) { return g.pr_qd_max_rad_s[j]; }});
  }
  return v;
}

TEST(FwOptions, TaskKeysReachTheCoreGains)
{
  jc_config def;
  jc_config_default(&def);
  for (const KeyCase &kc : task_key_cases()) {
    // The test value must differ from the default, or the case proves nothing.
    ASSERT_GT(std::fabs(kc.get(def.gains) - kc.expect), 1e-9) << kc.option;
    fw_options o;
    std::string err;
    ASSERT_EQ(parse(&o, {kc.option, kc.value}, &err), 0) << kc.option << ": " << err;
    jc_config c;
    char buf[256];
    ASSERT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), 0) << kc.option << ": " << buf;
    EXPECT_NEAR(kc.get(c.gains), kc.expect, 1e-9) << kc.option;
    // ... and only there: every other case's field keeps its default.
    for (const KeyCase &other : task_key_cases()) {
      if (other.option != kc.option) {
        EXPECT_NEAR(other.get(c.gains), other.get(def.gains), 1e-9) << kc.option << " moved " << other.option;
      }
    }
  }
}

TEST(FwOptions, TaskKeysFromTheIniFile)
{
  char path[] = "/tmp/jaco-fwopt-XXXXXX";
  int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  const char text[] =
      "[control]\nquaternion_error = true\nsoft_deadband = false\ncoriolis = false\n"
      "[task]\nkp_pos_y_N_m = 321\nkd_ori_z_Nms_rad = 2.25\n"
      "[posture]\nki_ori_x_1_s2 = 7.5\n[joint5]\narmature_kgm2 = 0.0121\n";
  ASSERT_EQ(write(fd, text, sizeof text - 1), (ssize_t)(sizeof text - 1));
  close(fd);
  fw_options o;
  std::string err;
  ASSERT_EQ(parse(&o, {"--config", path}, &err), 0) << err;
  unlink(path);
  jc_config c;
  char buf[256];
  ASSERT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), 0) << buf;
  EXPECT_TRUE(c.gains.orient_quat);
  EXPECT_FALSE(c.gains.orient_aa_soft);
  EXPECT_FALSE(c.gains.coriolis);
  EXPECT_DOUBLE_EQ(c.gains.jt_kp_pos_N_m[1], 321.0);
  EXPECT_DOUBLE_EQ(c.gains.jt_kp_pos_N_m[0], 400.0);
  EXPECT_DOUBLE_EQ(c.gains.jt_kd_ori_Nms_rad[2], 2.25);
  EXPECT_DOUBLE_EQ(c.gains.pr_ki_ori_1_s2[0], 7.5);
  EXPECT_DOUBLE_EQ(c.gains.armature_kgm2[4], 0.0121);
  EXPECT_DOUBLE_EQ(c.gains.armature_kgm2[3], 0.0);
}

TEST(FwOptions, TaskOptionsDefaultsAndSwitches)
{
  jc_config d;
  jc_config_default(&d);
  fw_options o;
  ASSERT_EQ(parse(&o, {}), 0);
  jc_config c;
  char buf[256];
  ASSERT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), 0) << buf;
  EXPECT_EQ(c.gains.orient_quat, d.gains.orient_quat);
  EXPECT_EQ(c.gains.orient_aa_soft, d.gains.orient_aa_soft);
  EXPECT_EQ(c.gains.coriolis, d.gains.coriolis);
  EXPECT_TRUE(o.speed_limiter);  // the core's default governor is on (kd > 0)
  for (int j = 0; j < 6; j++) EXPECT_DOUBLE_EQ(c.gains.jt_kd_soft_Nms_rad[j], d.gains.jt_kd_soft_Nms_rad[j]);
  // Flip every switch from its default.
  ASSERT_EQ(parse(&o, {d.gains.orient_quat ? "--control-quaternion-error=false" : "--control-quaternion-error",
                       d.gains.orient_aa_soft ? "--control-soft-deadband=false" : "--control-soft-deadband",
                       d.gains.coriolis ? "--control-coriolis=false" : "--control-coriolis",
                       "--control-speed-limiter=false", "--joint2-kd-soft-Nms-rad", "3"}),
            0);
  ASSERT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), 0) << buf;
  EXPECT_NE(c.gains.orient_quat, d.gains.orient_quat);
  EXPECT_NE(c.gains.orient_aa_soft, d.gains.orient_aa_soft);
  EXPECT_NE(c.gains.coriolis, d.gains.coriolis);
  for (int j = 0; j < 6; j++) EXPECT_EQ(c.gains.jt_kd_soft_Nms_rad[j], 0.0) << j;  // limiter off
  // The control period reaches the integrals.
  ASSERT_EQ(parse(&o, {"--run-period-ms", "4"}), 0);
  ASSERT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), 0) << buf;
  EXPECT_DOUBLE_EQ(c.gains.period_s, 0.004);
}

TEST(FwOptions, GainDesignerSetsTheSelectedControllersGains)
{
  fw_options o;
  jc_config c, d;
  jc_config_default(&d);
  char buf[256];
  const double w = 12.0, zeta = 0.8;
  // Not given: the table gains stay.
  ASSERT_EQ(parse(&o, {"--design-zeta", "0.8"}), 0);
  ASSERT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), 0) << buf;
  for (int j = 0; j < 6; j++) EXPECT_DOUBLE_EQ(c.gains.kp_1_s2[j], d.gains.kp_1_s2[j]);
  // ct_joint_pd: Kp = w^2, Kd = 2 zeta w, overriding [jointN] kp/kd.
  ASSERT_EQ(parse(&o, {"--design-bandwidth-rad-s", "12", "--design-zeta", "0.8", "--joint3-kp", "99"}), 0);
  ASSERT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), 0) << buf;
  for (int j = 0; j < 6; j++) {
    EXPECT_NEAR(c.gains.kp_1_s2[j], w * w, 1e-12) << j;
    EXPECT_NEAR(c.gains.kd_1_s[j], 2.0 * zeta * w, 1e-12) << j;
  }
  // Only the selected controller's gains move: the task gains keep Table 5.2.
  EXPECT_DOUBLE_EQ(c.gains.jt_kp_pos_N_m[0], d.gains.jt_kp_pos_N_m[0]);
  EXPECT_DOUBLE_EQ(c.gains.pr_kv_1_s[5], d.gains.pr_kv_1_s[5]);
  // posture_ref: Kv = w; outer PI Kp = 2 wo, Ki = wo^2, Kd = 0 (wo = w/4 unless given).
  ASSERT_EQ(parse(&o, {"--controller", "posture_ref", "--design-bandwidth-rad-s", "40"}), 0);
  ASSERT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), 0) << buf;
  for (int j = 0; j < 6; j++) EXPECT_DOUBLE_EQ(c.gains.pr_kv_1_s[j], 40.0);
  for (int i = 0; i < 3; i++) {
    EXPECT_DOUBLE_EQ(c.gains.pr_kp_pos_1_s[i], 20.0);
    EXPECT_DOUBLE_EQ(c.gains.pr_ki_ori_1_s2[i], 100.0);
    EXPECT_DOUBLE_EQ(c.gains.pr_kd_pos[i], 0.0);
  }
  for (int j = 0; j < 6; j++) EXPECT_DOUBLE_EQ(c.gains.kp_1_s2[j], d.gains.kp_1_s2[j]);
  ASSERT_EQ(parse(&o, {"--controller", "posture_ref", "--design-bandwidth-rad-s", "40",
                       "--design-outer-bandwidth-rad-s", "8"}), 0);
  ASSERT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), 0) << buf;
  EXPECT_DOUBLE_EQ(c.gains.pr_kp_ori_1_s[2], 16.0);
  EXPECT_DOUBLE_EQ(c.gains.pr_ki_pos_1_s2[1], 64.0);
  // Refusals name the key.
  ASSERT_EQ(parse(&o, {"--controller", "posture_ref", "--design-bandwidth-rad-s", "40",
                       "--design-outer-bandwidth-rad-s", "11"}), 0);
  EXPECT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), FW_EXIT_USAGE);
  EXPECT_NE(std::string(buf).find("outer_bandwidth_rad_s"), std::string::npos) << buf;
  ASSERT_EQ(parse(&o, {"--controller", "jt_pid", "--design-bandwidth-rad-s", "10"}), 0);
  EXPECT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), FW_EXIT_USAGE);
  EXPECT_NE(std::string(buf).find("design.bandwidth_rad_s"), std::string::npos) << buf;
  // w x period above 0.5: 200 rad/s at 4 ms.
  ASSERT_EQ(parse(&o, {"--design-bandwidth-rad-s", "200", "--run-period-ms", "4"}), 0);
  EXPECT_EQ(fw_options_to_core(&o, &c, buf, sizeof buf), FW_EXIT_USAGE);
  EXPECT_NE(std::string(buf).find("design.bandwidth_rad_s"), std::string::npos) << buf;
}

TEST(FwOptions, BadTaskValuesAreNamed)
{
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad = {
      {{"--task-kp-pos-x-N-m", "-1"}, "kp_pos_x_N_m"},
      {{"--task-kd-ori-z-Nms-rad", "nan"}, "kd_ori_z_Nms_rad"},
      {{"--task-ki-pos-y-N-ms", "inf"}, "ki_pos_y_N_ms"},
      {{"--task-f-max-N", "1e9"}, "f_max_N"},
      {{"--posture-kp-ori-y-1-s", "12abc"}, "kp_ori_y_1_s"},
      {{"--posture-kd-pos-z", "-0.5"}, "kd_pos_z"},
      {{"--joint4-armature-kgm2", "11"}, "armature_kgm2"},
      {{"--joint6-posture-qd-max-deg-s", "0"}, "posture_qd_max_deg_s"},
      {{"--joint1-kd-soft-Nms-rad", "-2"}, "kd_soft_Nms_rad"},
      {{"--design-bandwidth-rad-s", "-3"}, "bandwidth_rad_s"},
      {{"--design-zeta", "nan"}, "zeta"},
      {{"--control-quaternion-error=maybe"}, "quaternion_error"},
      {{"--control-speed-limiter=2"}, "speed_limiter"},
  };
  for (const auto &b : bad) {
    fw_options o;
    std::string err;
    EXPECT_EQ(parse(&o, b.first, &err), FW_EXIT_USAGE) << b.first[0];
    EXPECT_NE(err.find(b.second), std::string::npos) << b.first[0] << ": " << err;
  }
  // The same through the file: the message names the section and key.
  char path[] = "/tmp/jaco-fwopt-XXXXXX";
  int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  const char text[] = "[posture]\nki_pos_x_1_s2 = -1\n";
  ASSERT_EQ(write(fd, text, sizeof text - 1), (ssize_t)(sizeof text - 1));
  close(fd);
  fw_options o;
  std::string err;
  EXPECT_EQ(parse(&o, {"--config", path}, &err), FW_EXIT_USAGE);
  EXPECT_NE(err.find("ki_pos_x_1_s2"), std::string::npos) << err;
  unlink(path);
}

// ---------------------------------------------------------------- the table

// The value of k, exact (doubles in hex, not through the formatter under test).
std::string value_of(const port_cfg_key_t &k)
{
  char v[600];
  if (k.type == PORT_CFG_DOUBLE) {
    snprintf(v, sizeof v, "%a", *(const double *)k.dst);
  } else {
    port_cfg_format_value(&k, v, sizeof v);
  }
  return v;
}

std::string option_of(const port_cfg_key_t &k)
{
  char v[128];
  port_cfg_option_name(&k, v, sizeof v);
  return v;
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

// A value of k other than its current one, inside its range; doubles get a
// fraction with no short decimal form, so printing must keep all digits.
std::string other_value(const port_cfg_key_t &k)
{
  char v[600];
  switch (k.type) {
  case PORT_CFG_DOUBLE: {
    double x = k.min + (k.max - k.min) * 0.3183098861837907;
    if (x == *(const double *)k.dst) x = k.max;
    snprintf(v, sizeof v, "%.17g", x);
    break;
  }
  case PORT_CFG_INT:
    snprintf(v, sizeof v, "%.0f", *(const int *)k.dst == (int)k.min ? k.max : k.min);
    break;
  case PORT_CFG_UINT32:
    snprintf(v, sizeof v, "%.0f", *(const uint32_t *)k.dst == (uint32_t)k.min ? k.max : k.min);
    break;
  case PORT_CFG_BOOL: snprintf(v, sizeof v, "%s", *(const bool *)k.dst ? "false" : "true"); break;
  case PORT_CFG_ENUM: {
    int n = 0;
    while (k.names[n]) n++;
    snprintf(v, sizeof v, "%s", k.names[(*(const int *)k.dst + 1) % n]);
    break;
  }
  case PORT_CFG_STRING: {
    std::string s(k.min > 0 ? (size_t)k.min : 1u, 'q');
    if (s == (const char *)k.dst) s += "q";
    snprintf(v, sizeof v, "%s", s.c_str());
    break;
  }
  }
  return v;
}

struct Table {
  fw_options o;
  port_cfg_key_t keys[FW_OPTIONS_N_KEYS];
  size_t n = 0;
  Table()
  {
    fw_options_default(&o);
    n = fw_options_keys(&o, keys, FW_OPTIONS_N_KEYS);
  }
  std::vector<std::string> values() const
  {
    std::vector<std::string> v;
    for (size_t i = 0; i < n; i++) v.push_back(value_of(keys[i]));
    return v;
  }
};

std::string temp_file(const std::string &text)
{
  char path[] = "/tmp/jaco-fwopt-XXXXXX";
  int fd = mkstemp(path);
  EXPECT_GE(fd, 0);
  EXPECT_EQ(write(fd, text.data(), text.size()), (ssize_t)text.size());
  close(fd);
  return path;
}

TEST(FwOptions, TableKeysAreUniqueAndEveryDefaultIsInItsRange)
{
  static Table t;
  ASSERT_EQ(t.n, (size_t)FW_OPTIONS_N_KEYS);
  ASSERT_LE(t.n, (size_t)PORT_CFG_MAX_KEYS);
  std::set<std::string> keys, options;
  for (size_t i = 0; i < t.n; i++) {
    const port_cfg_key_t &k = t.keys[i];
    const std::string name = std::string(k.section) + "." + k.key;
    EXPECT_TRUE(keys.insert(name).second) << name << " twice";
    EXPECT_TRUE(options.insert(option_of(k)).second) << option_of(k) << " twice";
    if (k.alias && option_of(k) != k.alias) {  // [lcm] url: --lcm-url both ways
      EXPECT_TRUE(options.insert(k.alias).second) << k.alias << " twice";
    }
    EXPECT_TRUE(k.help && k.help[0]) << name << " has no help";
    switch (k.type) {
    case PORT_CFG_DOUBLE:
      EXPECT_TRUE(std::isfinite(*(const double *)k.dst)) << name;
      EXPECT_GE(*(const double *)k.dst, k.min) << name;
      EXPECT_LE(*(const double *)k.dst, k.max) << name;
      break;
    case PORT_CFG_INT:
      EXPECT_GE(*(const int *)k.dst, k.min) << name;
      EXPECT_LE(*(const int *)k.dst, k.max) << name;
      break;
    case PORT_CFG_UINT32:
      EXPECT_GE(*(const uint32_t *)k.dst, k.min) << name;
      EXPECT_LE(*(const uint32_t *)k.dst, k.max) << name;
      break;
    case PORT_CFG_BOOL: break;
    case PORT_CFG_ENUM: {
      ASSERT_NE(k.names, nullptr) << name;
      int n = 0;
      while (k.names[n]) n++;
      EXPECT_GE(*(const int *)k.dst, 0) << name;
      EXPECT_LT(*(const int *)k.dst, n) << name;
      break;
    }
    case PORT_CFG_STRING:
      EXPECT_GE(strlen((const char *)k.dst), (size_t)k.min) << name;
      EXPECT_LT(strlen((const char *)k.dst), k.str_cap) << name;
      break;
    }
  }
  // The parser agrees: every default, as printed, is accepted and read back unchanged.
  port_cfg_t cfg;
  ASSERT_EQ(port_cfg_init(&cfg, t.keys, t.n), PORT_OK);
  for (size_t i = 0; i < t.n; i++) {
    const std::string v = value_of(t.keys[i]);
    char printed[600];
    port_cfg_format_value(&t.keys[i], printed, sizeof printed);
    ASSERT_EQ(port_cfg_set(&cfg, t.keys[i].section, t.keys[i].key, printed, "default"), PORT_OK) << cfg.err;
    EXPECT_EQ(value_of(t.keys[i]), v) << t.keys[i].section << "." << t.keys[i].key;
  }
}

TEST(FwOptions, EveryKeyRoundTripsThroughPrintConfigAndTheIniFile)
{
  static Table def, moved;
  const std::vector<std::string> want_def = def.values();
  // Every key away from its default ...
  port_cfg_t cfg;
  ASSERT_EQ(port_cfg_init(&cfg, moved.keys, moved.n), PORT_OK);
  for (size_t i = 0; i < moved.n; i++) {
    const port_cfg_key_t &k = moved.keys[i];
    ASSERT_EQ(port_cfg_set(&cfg, k.section, k.key, other_value(k).c_str(), "test"), PORT_OK) << cfg.err;
    ASSERT_NE(value_of(k), want_def[i]) << k.section << "." << k.key;
  }
  const std::vector<std::string> want_moved = moved.values();
  // ... printed, read into the defaults: every key arrives.
  std::string path = temp_file(print_ini(moved.o));
  {
    static Table t;
    Argv a({"--config", path});
    char err[1024] = "";
    ASSERT_EQ(fw_options_parse(&t.o, a.argc(), a.argv(), err, sizeof err), 0) << err;
    EXPECT_EQ(t.values(), want_moved);
  }
  unlink(path.c_str());
  // The defaults, printed, read into the moved values: every key comes back.
  path = temp_file(print_ini(def.o));
  {
    Argv a({"--config", path});
    char err[1024] = "";
    ASSERT_EQ(fw_options_parse(&moved.o, a.argc(), a.argv(), err, sizeof err), 0) << err;
    EXPECT_EQ(moved.values(), want_def);
  }
  unlink(path.c_str());
}

std::string help_text(const std::function<void(FILE *)> &print)
{
  char *buf = nullptr;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  print(f);
  fclose(f);
  const std::string text(buf, len);
  free(buf);
  return text;
}

TEST(FwOptions, EveryKeyIsAnOptionAndInTheHelp)
{
  static Table t;
  const std::string help = help_text(fw_options_print_help_all);
  for (size_t i = 0; i < t.n; i++) {
    const port_cfg_key_t &k = t.keys[i];
    // An alias spelled as the option (lcm-url) is shown once.
    const bool alias = k.alias && option_of(k) != k.alias;
    const std::string line = "  --" + option_of(k) + (alias ? std::string(", --") + k.alias : "") + "  (" +
                             k.key + " = ..., ";
    EXPECT_NE(help.find(line), std::string::npos) << line;
    EXPECT_NE(help.find(std::string("      ") + k.help + "\n"), std::string::npos) << k.key;
    // The option sets the key, and only that key.
    static Table d;
    const std::vector<std::string> before = d.values();
    const std::string v = other_value(d.keys[i]);
    std::string want;
    {
      static Table e;
      port_cfg_t cfg;
      ASSERT_EQ(port_cfg_init(&cfg, e.keys, e.n), PORT_OK);
      ASSERT_EQ(port_cfg_set(&cfg, k.section, k.key, v.c_str(), "test"), PORT_OK) << cfg.err;
      want = value_of(e.keys[i]);
    }
    for (const std::string &name : {option_of(k), std::string(k.alias ? k.alias : "")}) {
      if (name.empty()) continue;
      static fw_options o;
      std::string err;
      ASSERT_EQ(parse(&o, {"--" + name + "=" + v}, &err), 0) << name << ": " << err;
      port_cfg_key_t keys[FW_OPTIONS_N_KEYS];
      ASSERT_EQ(fw_options_keys(&o, keys, FW_OPTIONS_N_KEYS), t.n);
      for (size_t m = 0; m < t.n; m++) {
        EXPECT_EQ(value_of(keys[m]), m == i ? want : before[m]) << "--" << name << " -> " << keys[m].key;
      }
    }
  }
}

// --help is short (the common options, the forms, the sections, the exit
// status); --help-all names every option once; --help SECTION one section's.
TEST(FwOptions, ShortHelpAndHelpAllAndHelpSection)
{
  static Table t;
  const std::string brief = help_text(fw_options_print_help);
  const std::string all = help_text(fw_options_print_help_all);
  EXPECT_LT(std::count(brief.begin(), brief.end(), '\n'), 60) << brief;
  for (const char *opt : {"--config FILE", "--device", "--controller", "--trajectory", "--clock", "--lcm-url",
                          "--print-config", "--version", "--help-all", "--help SECTION"}) {
    EXPECT_NE(brief.find(opt), std::string::npos) << opt;
  }
  for (const char *code : {"Exit status: 0 ", "; 1 ended in FAULT", "2 bad option", "; 3 device"}) {
    EXPECT_NE(brief.find(code), std::string::npos) << code;
  }
  EXPECT_NE(brief.find("--KEY means true"), std::string::npos) << "the boolean rule";
  // Every option name once in --help-all, as many entries as keys.
  std::multiset<std::string> names;
  size_t entries = 0;
  std::istringstream lines(all);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("  --", 0) != 0 || line.find("  (") == std::string::npos) continue;
    entries++;
    const std::string head = line.substr(2, line.find("  (") - 2);
    for (size_t at = 0; at < head.size();) {
      const size_t end = head.find(", ", at);
      names.insert(head.substr(at, end == std::string::npos ? std::string::npos : end - at));
      at = end == std::string::npos ? head.size() : end + 2;
    }
  }
  EXPECT_EQ(entries, t.n);
  for (const std::string &n : names) EXPECT_EQ(names.count(n), 1u) << n << " repeated in --help-all";
  // Each section's page has its keys, and only those.
  std::set<std::string> sections;
  for (size_t i = 0; i < t.n; i++) sections.insert(t.keys[i].section);
  for (const std::string &sec : sections) {
    char err[256] = "";
    std::string page;
    int rc = 0;
    page = help_text([&](FILE *f) { rc = fw_options_print_help_section(sec.c_str(), f, err, sizeof err); });
    ASSERT_EQ(rc, 0) << sec << ": " << err;
    EXPECT_NE(brief.find(" " + sec), std::string::npos) << sec << " not listed in --help";
    for (size_t i = 0; i < t.n; i++) {
      const bool in = sec == t.keys[i].section;
      const std::string entry = "  --" + option_of(t.keys[i]);
      const bool shown = page.find(entry + "  (") != std::string::npos || page.find(entry + ", --") != std::string::npos;
      EXPECT_EQ(shown, in) << sec << ": " << entry;
    }
  }
  char err[256] = "";
  int rc = 0;
  const std::string none = help_text([&](FILE *f) { rc = fw_options_print_help_section("nosuchsection", f, err, sizeof err); });
  EXPECT_EQ(rc, FW_EXIT_USAGE);
  EXPECT_TRUE(none.empty()) << none;
  EXPECT_NE(std::string(err).find("nosuchsection"), std::string::npos) << err;
}

// Booleans as the INI file takes them, in both option forms; a bare --KEY is
// true and takes the next argument only when that is a boolean word.
TEST(FwOptions, BooleanOptionsTakeBothForms)
{
  fw_options o;
  std::string err;
  for (const char *w : {"false", "0", "no", "off", "FALSE"}) {
    ASSERT_EQ(parse(&o, {"--control-speed-limiter", w}, &err), 0) << w << ": " << err;
    EXPECT_FALSE(o.speed_limiter) << w;
    ASSERT_EQ(parse(&o, {std::string("--control-speed-limiter=") + w}, &err), 0) << w << ": " << err;
    EXPECT_FALSE(o.speed_limiter) << w;
  }
  for (const char *w : {"true", "1", "yes", "on"}) {
    ASSERT_EQ(parse(&o, {"--control-speed-limiter=false", "--control-speed-limiter", w}, &err), 0) << w << ": " << err;
    EXPECT_TRUE(o.speed_limiter) << w;
  }
  // Bare: true, and the next option is read as an option.
  ASSERT_EQ(parse(&o, {"--allow-non-rt", "--duration", "3"}, &err), 0) << err;
  EXPECT_TRUE(o.allow_non_rt);
  EXPECT_DOUBLE_EQ(o.duration_s, 3.0);
  ASSERT_EQ(parse(&o, {"--allow-non-rt"}, &err), 0) << err;
  EXPECT_TRUE(o.allow_non_rt);
  // The value word after a bare boolean, in front of --config (pass 1 steps over it too).
  char path[] = "/tmp/jaco-fwopt-XXXXXX";
  int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  const char text[] = "[rt]\nallow_non_rt = true\n";
  ASSERT_EQ(write(fd, text, sizeof text - 1), (ssize_t)(sizeof text - 1));
  close(fd);
  ASSERT_EQ(parse(&o, {"--allow-non-rt", "off", "--config", path}, &err), 0) << err;
  EXPECT_FALSE(o.allow_non_rt) << "the option overrides the file";
  unlink(path);
  // Not a boolean word: not its value, so an unexpected argument.
  EXPECT_EQ(parse(&o, {"--allow-non-rt", "maybe"}, &err), FW_EXIT_USAGE);
  EXPECT_NE(err.find("'maybe'"), std::string::npos) << err;
  EXPECT_EQ(parse(&o, {"--allow-non-rt=maybe"}, &err), FW_EXIT_USAGE);
  EXPECT_NE(err.find("not a boolean"), std::string::npos) << err;
}

// --config takes a readable regular file only; every error of the file names
// its line, a malformed section header by its own text.
TEST(FwOptions, ConfigFileMustBeARegularFileAndErrorsNameTheLine)
{
  char dir[] = "/tmp/jaco-fwopt-XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  const std::string d = dir;
  fw_options o;
  std::string err;
  EXPECT_EQ(parse(&o, {"--config", d}, &err), FW_EXIT_USAGE);
  EXPECT_NE(err.find(d + ": configuration file is a directory"), std::string::npos) << err;
  const std::string fifo = d + "/fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(parse(&o, {"--config", fifo}, &err), FW_EXIT_USAGE);  // at once: no writer is awaited
  EXPECT_NE(err.find(fifo + ": configuration file is a FIFO"), std::string::npos) << err;
  EXPECT_EQ(parse(&o, {"--config", d + "/missing.ini"}, &err), FW_EXIT_USAGE);
  EXPECT_NE(err.find("missing.ini"), std::string::npos) << err;
  const std::string ini = d + "/x.ini";
  struct Case {
    const char *text, *want;
  };
  for (const Case &c : std::vector<Case>{
           {"[link]\nbaud = 3000000\n[control\ncontroller = hold\n", ":3: malformed section header '[control'"},
           {"[link]\n  [joint1 ; no bracket\nkp = 1\n", ":2: malformed section header '[joint1 ; no bracket'"},
           {"[link]\nbaud 3000000\n", ":2: syntax error (expected [section] or key = value): 'baud 3000000'"},
           {"baud = 3000000\n", ":1: key 'baud' outside any [section]"},
           {"[link]\nbaud = 1\nbuad = 2\n", ":2: [link] baud: 1 is out of range"},
           {"[link]\nbaud = 9600\n[control]\ncontroller = hold\n[link]\nbaud = 9600\n", ":6: [link] baud given twice"},
           {"[link]\nframing = raw\nx y\nbuad = 1\n", ":3: syntax error"},
       }) {
    FILE *f = fopen(ini.c_str(), "w");
    ASSERT_NE(f, nullptr);
    fputs(c.text, f);
    fclose(f);
    EXPECT_EQ(parse(&o, {"--config", ini}, &err), FW_EXIT_USAGE) << c.text;
    EXPECT_NE(err.find(ini + c.want), std::string::npos) << c.text << "\n" << err;
  }
  // A section given twice is allowed (its keys once).
  FILE *f = fopen(ini.c_str(), "w");
  ASSERT_NE(f, nullptr);
  fputs("[link]\nbaud = 9600\n[control]\ncontroller = hold\n[link]\nframing = framed\n", f);
  fclose(f);
  ASSERT_EQ(parse(&o, {"--config", ini}, &err), 0) << err;
  EXPECT_EQ(o.baud, 9600u);
  unlink(ini.c_str());
  unlink(fifo.c_str());
  rmdir(dir);
}

// Every path the run reads or writes is checked before anything is opened.
TEST(FwOptions, PathsAreCheckedBeforeTheRun)
{
  char dir[] = "/tmp/jaco-fwopt-XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  const std::string d = dir;
  fw_options o;
  std::string err;
  char buf[1024];
  auto check = [&](std::vector<std::string> args) {
    EXPECT_EQ(parse(&o, std::move(args), &err), 0) << err;
    buf[0] = '\0';
    const int rc = fw_options_check_paths(&o, buf, sizeof buf);
    err = buf;
    return rc;
  };
  EXPECT_EQ(check({"--lcm-url", "none"}), 0) << err;
  EXPECT_EQ(check({"--fault-dump", d + "/no/x.csv"}), FW_EXIT_USAGE);
  EXPECT_NE(err.find("run.fault_dump (--fault-dump) '" + d + "/no/x.csv': directory '" + d + "/no' does not exist"),
            std::string::npos) << err;
  EXPECT_EQ(check({"--fault-dump", d}), FW_EXIT_USAGE);
  EXPECT_NE(err.find("'" + d + "': is a directory"), std::string::npos) << err;
  // A new fault dump is created and removed (written only on a fault); an LCM log kept.
  EXPECT_EQ(check({"--fault-dump", d + "/f.csv", "--lcm-url", "file://" + d + "/t.log?mode=w"}), 0) << err;
  EXPECT_NE(access((d + "/f.csv").c_str(), F_OK), 0) << "the check left the fault dump behind";
  EXPECT_EQ(access((d + "/t.log").c_str(), F_OK), 0) << "LCM's log is created at start: kept";
  EXPECT_EQ(check({"--lcm-url", "file://" + d + "?mode=w"}), FW_EXIT_USAGE);
  EXPECT_NE(err.find("lcm.url (--lcm-url) '" + d + "': is a directory"), std::string::npos) << err;
  EXPECT_EQ(check({"--lcm-url", "file://" + d + "/no/t.log?mode=w"}), FW_EXIT_USAGE);
  EXPECT_NE(err.find("does not exist"), std::string::npos) << err;
  EXPECT_EQ(check({"--lcm-url", "file://" + d + "/t.log"}), FW_EXIT_USAGE);
  EXPECT_NE(err.find("mode=w"), std::string::npos) << "read mode publishes nothing: " << err;
  EXPECT_EQ(check({"--operator-can-interface", "vcan0", "--operator-log", d + "/no/c.log"}), FW_EXIT_USAGE);
  EXPECT_NE(err.find("operator.log (--operator-log)"), std::string::npos) << err;
  EXPECT_EQ(check({"--trajectory", "teleop", "--teleop-source", "replay", "--teleop-replay", d}), FW_EXIT_USAGE);
  EXPECT_NE(err.find("teleop.replay (--teleop-replay) '" + d + "': is a directory"), std::string::npos) << err;
  unlink((d + "/t.log").c_str());
  rmdir(dir);
}

// Every key but the program's own reaches jc_config: moved from its default,
// the core configuration changes.
TEST(FwOptions, EveryCoreKeyChangesTheCoreConfiguration)
{
  const std::set<std::string> program_only = {
      "link.device", "link.baud", "link.sim_spin_us", "design.zeta", "design.outer_bandwidth_rad_s",  // only with a bandwidth
      "run.duration_s", "run.fault_dump", "lcm.url", "lcm.live_url", "rt.priority", "rt.cpu", "rt.lock_memory",
      "rt.allow_non_rt", "monitor.enabled", "monitor.rate_hz", "monitor.print_every",
      // the operator bus: read by jaco-fw's operator (fw_operator.c), not by the runtime
      "operator.can_interface", "operator.controller_node", "operator.pendant_node",
      "operator.heartbeat_timeout_ms", "operator.safety_timeout_ms", "operator.input_max_age_ms",
      "operator.max_counter_step", "operator.require_enable", "operator.status_rate_hz",
      "operator.enable_timeout_s", "operator.rearm", "operator.log",
      // the teleoperation input: read by jaco-fw's teleop (fw_teleop.c), not by the runtime
      "teleop.source", "teleop.socket", "teleop.record", "teleop.replay"};
  static Table d;
  jc_config base;
  char err[512];
  ASSERT_EQ(fw_options_to_core(&d.o, &base, err, sizeof err), 0) << err;
  size_t checked = 0;
  for (size_t i = 0; i < d.n; i++) {
    const port_cfg_key_t &k = d.keys[i];
    const std::string name = std::string(k.section) + "." + k.key;
    std::string v = other_value(k);
    if (name == "control.controller") v = "jt_pid";
    if (name == "control.trajectory") v = "sinusoid";
    if (std::string(k.key) == "q_min_deg") v = "-100";  // still below q_max
    if (std::string(k.key) == "q_max_deg") v = "100";
    // [teleop]: values the cross-key checks take (the moved value must stay valid).
    if (name == "teleop.map") v = "0,1,2,3,4,5";
    if (name == "teleop.sign") v = "-1,1,1,1,1,-1";
    if (name == "teleop.box_max_z_m") v = "0.5";
    if (name == "teleop.finger_max_deg") v = "90";
    if (name == "teleop.button_mode") v = "2";
    static fw_options o;
    std::string perr;
    ASSERT_EQ(parse(&o, {"--" + option_of(k) + "=" + v}, &perr), 0) << name << ": " << perr;
    jc_config c;
    ASSERT_EQ(fw_options_to_core(&o, &c, err, sizeof err), 0) << name << "=" << v << ": " << err;
    const bool changed = memcmp(&c, &base, sizeof c) != 0;
    EXPECT_EQ(changed, program_only.count(name) == 0) << name << "=" << v;
    checked++;
  }
  EXPECT_EQ(checked, (size_t)FW_OPTIONS_N_KEYS);
}

}  // namespace
