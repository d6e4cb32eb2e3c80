// The jaco-hostsim executable: --help, bad arguments (exit 2), SIGTERM removes the symlink,
// a lockstep run that ends when the client closes and leaves its outputs (command
// record, LCM truth log, snapshot and frames); the simulation link (--link sim:PATH): bad
// paths, one client at a time, byte-timed realtime replies, the same bytes as the pty.
#include <gtest/gtest.h>

#include <dirent.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include <lcm/eventlog.h>

#include "client.hpp"

extern "C" {
#include "jaco_sim_truth_t.h"
}

extern char** environ;

using namespace hstest;

namespace {

struct Proc {
  pid_t pid = -1;
  std::string out, err;
};

Proc spawn(const std::vector<std::string>& args) {
  Proc p;
  static int n = 0;
  p.out = tmp_path("cli_out" + std::to_string(n));
  p.err = tmp_path("cli_err" + std::to_string(n++));
  std::vector<char*> argv;
  std::vector<std::string> all = {JACO_HOSTSIM_EXE};
  all.insert(all.end(), args.begin(), args.end());
  for (std::string& s : all) argv.push_back(&s[0]);
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, p.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, p.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  EXPECT_EQ(posix_spawn(&p.pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  return p;
}

int wait_exit(const Proc& p, double timeout_s = 10.0) {
  const auto t0 = std::chrono::steady_clock::now();
  int st = 0;
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
    const pid_t r = waitpid(p.pid, &st, WNOHANG);
    if (r == p.pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(p.pid, SIGKILL);
  waitpid(p.pid, &st, 0);
  return -1;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

bool exists(const std::string& path) {
  struct stat st;
  return lstat(path.c_str(), &st) == 0;
}

int run(const std::vector<std::string>& args, std::string* out, std::string* err) {
  Proc p = spawn(args);
  const int rc = wait_exit(p);
  *out = slurp(p.out);
  *err = slurp(p.err);
  std::remove(p.out.c_str());
  std::remove(p.err.c_str());
  return rc;
}

TEST(HostsimCli, HelpListsTheOptionsAndBadArgumentsExitTwo) {
  std::string out, err;
  EXPECT_EQ(run({"--help"}, &out, &err), 0);
  for (const char* opt : {"--link", "--framing", "--baud", "--mode", "--model", "--payload", "--initial-angles",
                          "--duration", "--lcm-url", "--fault drop:rate=", "--snapshot", "--frames", "--record",
                          "--lockstep-spin-us", "--ring-spin-us", "--fault dup:joint=", "--fault stale:joint=", "--fault wrongsrc:joint=",
                          "--fault jump:joint=", "--fault creep:joint="})
    EXPECT_NE(out.find(opt), std::string::npos) << opt;
  const std::vector<std::vector<std::string>> bad = {
      {},
      {"--link"},
      {"--link", "/tmp/x", "--mode", "fast"},
      {"--link", "/tmp/x", "--framing", "hdlc"},
      {"--link", "/tmp/x", "--baud", "12x"},
      {"--link", "/tmp/x", "--fault", "melt:joint=1"},
      {"--link", "/tmp/x", "--fault", "jump:joint=1"},
      {"--link", "/tmp/x", "--fault", "wrongsrc:joint=2,as=2"},
      {"--link", "/tmp/x", "--initial-angles", "1,2,3"},
      {"--link", "/tmp/x", "--payload", "-1"},
      {"--link", "/tmp/x", "--frobnicate"},
      {"--link", "/tmp/x", "--lockstep-spin-us", "-1"},
      {"--link", "sim:/tmp/x", "--ring-spin-us", "-1"},
      {"--link", "sim:/tmp/x", "--ring-spin-us", "5000"},
  };
  for (const auto& args : bad) {
    EXPECT_EQ(run(args, &out, &err), 2) << (args.empty() ? "(none)" : args.back());
    EXPECT_NE(err.find("jaco-hostsim:"), std::string::npos);
  }
  // A model that cannot be read is refused with the arguments, before the link: exit 2.
  EXPECT_EQ(run({"--link", tmp_path("nomodel"), "--model", "/nonexistent.urdf"}, &out, &err), 2);
  EXPECT_NE(err.find("--model '/nonexistent.urdf': cannot be read"), std::string::npos) << err;
  EXPECT_FALSE(exists(tmp_path("nomodel")));
  // Help that cannot be written (stdout on /dev/full) is an error, exit 1, not a silent 0.
  {
    std::string all[] = {JACO_HOSTSIM_EXE, "--help"};
    char* argv[] = {&all[0][0], &all[1][0], nullptr};
    const std::string errf = tmp_path("cli_full_err");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/full", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, errf.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    Proc p;
    ASSERT_EQ(posix_spawn(&p.pid, argv[0], &fa, nullptr, argv, environ), 0);
    posix_spawn_file_actions_destroy(&fa);
    EXPECT_EQ(wait_exit(p), 1);
    EXPECT_NE(slurp(errf).find("cannot write the help to stdout: No space left on device"), std::string::npos)
        << slurp(errf);
    std::remove(errf.c_str());
  }
}

// Every path is checked before the link is opened: refused with exit 2 and the path named,
// no pty made (the client could not have sent a byte), no output left behind.
TEST(HostsimCli, PathsAreCheckedBeforeTheLinkIsOpened) {
  const std::string dir = tmp_path("cli_paths");
  mkdir(dir.c_str(), 0755);
  const std::string fifo = dir + "/fifo", file = dir + "/file";
  mkfifo(fifo.c_str(), 0600);
  std::ofstream(file) << "x";
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{"--snapshot", dir + "/no/x.png"}, "--snapshot '" + dir + "/no/x.png': directory '" + dir + "/no' does not exist"},
      {{"--snapshot", dir}, "--snapshot '" + dir + "': is a directory"},
      {{"--record", dir + "/no/r.jsonl"}, "--record '" + dir + "/no/r.jsonl': directory"},
      {{"--record", dir}, "--record '" + dir + "': is a directory"},
      {{"--record", fifo}, "--record '" + fifo + "': is a FIFO"},
      {{"--lcm-url", "file://" + dir + "?mode=w"}, "--lcm-url '" + dir + "': is a directory"},
      {{"--lcm-url", "file://" + dir + "/no/t.log?mode=w"}, "--lcm-url '" + dir + "/no/t.log': directory"},
      {{"--lcm-url", "file://" + dir + "/t.log"}, "add ?mode=w"},
      {{"--frames", file}, "--frames '" + file + "': is a regular file, not a directory"},
      {{"--frames", dir + "/no/frames"}, "--frames '" + dir + "/no/frames': directory"},
      {{"--model", dir}, "--model '" + dir + "': is a directory"},
      {{"--model", fifo}, "--model '" + fifo + "': is a FIFO"},
      // A bad path after good ones: the outputs those checks made are removed again.
      {{"--record", dir + "/r.jsonl", "--lcm-url", "file://" + dir + "/no/t.log?mode=w"}, "--lcm-url"},
      {{"--snapshot", dir + "/s.png", "--record", dir}, "--record"},
  };
  const std::string link = dir + "/tty";
  std::string out, err;
  for (const Case& c : cases) {
    std::vector<std::string> args = {"--link", link, "--mode", "lockstep"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    EXPECT_EQ(run(args, &out, &err), 2) << c.says;
    EXPECT_NE(err.find(c.says), std::string::npos) << err;
    EXPECT_FALSE(exists(link)) << c.says << ": the link was opened";
  }
  for (const char* left : {"/r.jsonl", "/s.png", "/t.log"}) EXPECT_FALSE(exists(dir + left)) << left << " left behind";
  std::remove(fifo.c_str());
  std::remove(file.c_str());
  rmdir(dir.c_str());
}

// A switch takes a boolean word like jaco-fw's booleans: bare, --NAME WORD, --NAME=WORD.
TEST(HostsimCli, SwitchesTakeABooleanWord) {
  std::string out, err;
  EXPECT_EQ(run({"--help"}, &out, &err), 0);
  EXPECT_NE(out.find("a bare\nswitch is true"), std::string::npos) << out;
  // Realtime for 50 ms with no client: --verbose prints its counters at exit.
  auto verbose = [&](const std::vector<std::string>& forms) {
    std::vector<std::string> args = {"--link", tmp_path("cli_sw"), "--duration", "0.05"};
    args.insert(args.end(), forms.begin(), forms.end());
    EXPECT_EQ(run(args, &out, &err), 0) << err;
    return err.find("cycles=") != std::string::npos;
  };
  for (const std::vector<std::string>& on :
       {std::vector<std::string>{"--verbose"}, {"--verbose", "yes"}, {"--verbose=on"}, {"--verbose", "0", "--verbose"}})
    EXPECT_TRUE(verbose(on)) << on.back();
  for (const std::vector<std::string>& off :
       {std::vector<std::string>{"--verbose", "false"}, {"--verbose=off"}, {"--verbose", "--verbose=no"}, {}})
    EXPECT_FALSE(verbose(off)) << (off.empty() ? "(none)" : off.back());
  // Not a boolean word: the next argument is not taken (an unknown argument), or refused after '='.
  EXPECT_EQ(run({"--link", tmp_path("cli_sw"), "--no-friction", "maybe"}, &out, &err), 2);
  EXPECT_NE(err.find("unknown argument 'maybe'"), std::string::npos) << err;
  EXPECT_EQ(run({"--link", tmp_path("cli_sw"), "--no-armature=maybe"}, &out, &err), 2);
  EXPECT_NE(err.find("--no-armature=VALUE takes"), std::string::npos) << err;
}

TEST(HostsimCli, SwitchOptionsRefuseBadValuesAndReachTheActuators) {
  std::string out, err;
  EXPECT_EQ(run({"--help"}, &out, &err), 0);
  EXPECT_NE(out.find("--require-validation"), std::string::npos);
  EXPECT_NE(out.find("--switch-refusal-answer N"), std::string::npos);
  struct Bad {
    std::vector<std::string> args;
    const char* says;
  };
  const std::vector<Bad> bad = {
      {{"--switch-refusal-answer"}, "--switch-refusal-answer needs an integer in [0, 4294967295]"},
      {{"--switch-refusal-answer", "-1"}, "--switch-refusal-answer needs an integer in [0, 4294967295]"},
      {{"--switch-refusal-answer", "1.5"}, "--switch-refusal-answer needs an integer in [0, 4294967295]"},
      {{"--switch-refusal-answer", "one"}, "--switch-refusal-answer needs an integer in [0, 4294967295]"},
      {{"--switch-refusal-answer", "4294967296"}, "--switch-refusal-answer needs an integer in [0, 4294967295]"},
      {{"--switch-refusal-answer", "257"}, "would report the refused switch as torque mode"},
      {{"--require-validation=maybe"}, "--require-validation=VALUE takes true|false"},
  };
  for (const Bad& b : bad) {
    std::vector<std::string> args = {"--link", tmp_path("cli_bad_switch")};
    args.insert(args.end(), b.args.begin(), b.args.end());
    EXPECT_EQ(run(args, &out, &err), 2) << b.args.back();
    EXPECT_NE(err.find(b.says), std::string::npos) << err;
  }
  // Both options on: 0x203 without 0x201 is refused and answered with the chosen value.
  const std::string link = tmp_path("cli_switch");
  Proc p = spawn({"--link", link, "--mode", "lockstep", "--require-validation", "--switch-refusal-answer", "1"});
  Client c;
  ASSERT_TRUE(c.open(link, RS_FRAMING_RAW, 10.0));
  ASSERT_TRUE(c.send(req(RS_CMD_GET_ACTUALPOSITION, RS_ADDR_JOINT_FIRST)));
  std::vector<rs_msg_t> r = c.recv(1, 3.0);
  ASSERT_EQ(r.size(), 1u);
  ASSERT_TRUE(c.send(torque_cmd_200(RS_ADDR_JOINT_FIRST, f32(r[0], 1), f32(r[0], 3))));
  ASSERT_EQ(c.recv(1, 3.0).size(), 1u);
  rs_msg_t m;
  rs_enc_switch_mode_request(&m, RS_ADDR_JOINT_FIRST, RS_CTRL_MODE_TORQUE);
  ASSERT_TRUE(c.send(m));
  r = c.recv(1, 3.0);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].cmd, RS_CMD_SWITCH_CONTROL_MODE_REPLY);
  EXPECT_EQ(u32(r[0], 0), 1u);
  c.close_port();
  EXPECT_EQ(wait_exit(p), 0) << slurp(p.err);
  std::remove(p.out.c_str());
  std::remove(p.err.c_str());
}

TEST(HostsimCli, SigtermExitsCleanlyAndRemovesTheSymlink) {
  const std::string link = tmp_path("cli_link");
  Proc p = spawn({"--link", link});
  for (int k = 0; k < 2000 && !exists(link); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(exists(link));
  char target[256] = {0};
  ASSERT_GT(readlink(link.c_str(), target, sizeof target - 1), 0);
  EXPECT_EQ(std::strncmp(target, "/dev/pts/", 9), 0) << target;
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  kill(p.pid, SIGTERM);
  EXPECT_EQ(wait_exit(p), 0);
  EXPECT_FALSE(exists(link));
  EXPECT_NE(slurp(p.out).find(target), std::string::npos) << "prints the pty path";
  std::remove(p.out.c_str());
  std::remove(p.err.c_str());
}

TEST(HostsimCli, LockstepRunEndsWithTheClientAndLeavesItsOutputs) {
  const std::string link = tmp_path("cli_ls"), rec = tmp_path("cli_rec.jsonl"), png = tmp_path("cli_snap.png"),
                    log = tmp_path("cli_truth.lcmlog"), frames = tmp_path("cli_frames");
  Proc p = spawn({"--link", link, "--mode", "lockstep", "--record", rec, "--snapshot", png, "--lcm-url",
                  "file://" + log + "?mode=w", "--frames", frames, "--fps", "50", "--image", "160x120"});
  Client c;
  ASSERT_TRUE(c.open(link, RS_FRAMING_RAW, 10.0));
  for (int k = 0; k < 50; ++k) {
    std::vector<rs_msg_t> v;
    for (uint8_t a = RS_ADDR_JOINT_FIRST; a <= RS_ADDR_JOINT_LAST; ++a) v.push_back(pos_torque(a, 0.0f, 0.0f));
    ASSERT_TRUE(c.send_all(v));
    ASSERT_EQ(c.recv(18, 3.0).size(), 18u) << "cycle " << k;
  }
  c.close_port();
  EXPECT_EQ(wait_exit(p), 0) << slurp(p.err);
  EXPECT_FALSE(exists(link));

  // Command record: one JSON line per received command, the envelope of
  // docs/text-format.md around the message as rs_text_json prints it.
  const std::string r = slurp(rec);
  EXPECT_EQ(std::count(r.begin(), r.end(), '\n'), 300);
  {
    std::istringstream in(r);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      const size_t at = line.find(",\"msg\":");
      ASSERT_NE(at, std::string::npos) << line;
      EXPECT_EQ(line.rfind("{\"t\":", 0), 0u) << line;
      // The joints' mode at arrival, then the message part exactly as the library prints it.
      EXPECT_NE(line.find(",\"mode\":\"position\""), std::string::npos) << line;
      const std::string msg = line.substr(at + 7, line.size() - at - 8);
      rs_msg_t m = pos_torque(static_cast<uint8_t>(RS_ADDR_JOINT_FIRST + (n - 1) % 6), 0.0f, 0.0f);
      char want[RS_TEXT_JSON_MAX];
      rs_codec_cfg_t cfg;
      rs_codec_cfg_default(&cfg);
      ASSERT_EQ(rs_text_json(&m, &cfg, want, sizeof want, nullptr), RS_OK);
      EXPECT_EQ(msg, want) << line;
    }
    EXPECT_EQ(n, 300);
  }
  EXPECT_NE(r.find("\"cmd\":20,"), std::string::npos);
  EXPECT_NE(r.find("\"torque_Nm\":0,"), std::string::npos);

  // Truth log: one message per 2 ms cycle, plus one at exit (the state after the last
  // commands, which need not close a cycle); the last at 100 ms.
  lcm_eventlog_t* el = lcm_eventlog_create(log.c_str(), "r");
  ASSERT_NE(el, nullptr);
  int n = 0;
  jaco_sim_truth_t last{};
  for (lcm_eventlog_event_t* ev = lcm_eventlog_read_next_event(el); ev; ev = lcm_eventlog_read_next_event(el)) {
    if (std::string(ev->channel) == "JACO_SIM_TRUTH") {
      ++n;
      jaco_sim_truth_t_decode_cleanup(&last);
      EXPECT_GE(jaco_sim_truth_t_decode(ev->data, 0, static_cast<int>(ev->datalen), &last), 0);
    }
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(el);
  EXPECT_EQ(n, 51);
  EXPECT_EQ(last.utime, 100000);
  EXPECT_EQ(last.cycles, 50);
  EXPECT_EQ(last.msgs_rx, 300);
  EXPECT_EQ(last.mode[0], 0);
  jaco_sim_truth_t_decode_cleanup(&last);

  // Snapshot and frames: PNG files (0.1 s at 50 fps: frames at 0, 20, ..., 80 ms and 100 ms).
  const std::string s = slurp(png);
  ASSERT_GT(s.size(), 8u);
  EXPECT_EQ(s.substr(1, 3), "PNG");
  int nframes = 0;
  if (DIR* d = opendir(frames.c_str())) {
    while (dirent* e = readdir(d))
      if (std::strstr(e->d_name, ".png")) {
        ++nframes;
        std::remove((frames + "/" + e->d_name).c_str());
      }
    closedir(d);
  }
  EXPECT_GE(nframes, 5);
  EXPECT_LE(nframes, 6);
  rmdir(frames.c_str());
  for (const std::string& f : {rec, png, log, p.out, p.err}) std::remove(f.c_str());
}

// Two runs of the executable in lockstep with the same seed, noise and faults: the bytes the
// client receives and the truth payloads are identical (LCM event timestamps are wall time
// and are not compared).
struct ExeRun {
  std::vector<uint8_t> rx;
  std::vector<std::vector<uint8_t>> truth;
};

// spin_us > 0: the simulator and the client busy-poll (--lockstep-spin-us), which must not
// change a byte.
// sim_link: over --link sim:PATH instead of the pty, which must not change a byte either.
ExeRun run_exe(const std::string& tag, const std::string& seed, double spin_us = 0, bool sim_link = false) {
  const std::string link = (sim_link ? "sim:" : "") + tmp_path("det_link_" + tag),
                    log = tmp_path("det_" + tag + ".lcmlog");
  Proc p = spawn({"--link", link, "--mode", "lockstep", "--seed", seed, "--perturb", "5", "--fault", "drop:rate=0.05,joint=2,t=0.01",
                  "--fault", "late:joint=3,us=2500,t=0.05", "--lcm-url", "file://" + log + "?mode=w",
                  "--lockstep-spin-us", std::to_string(spin_us)});
  ExeRun out;
  Client c;
  c.spin_us = spin_us;
  EXPECT_TRUE(c.open(link, RS_FRAMING_RAW, 10.0));
  std::array<float, 6> pos{}, tau{};
  std::vector<rs_msg_t> v;
  for (uint8_t a = RS_ADDR_JOINT_FIRST; a <= RS_ADDR_JOINT_LAST; ++a) v.push_back(req(RS_CMD_GET_ACTUALPOSITION, a));
  c.send_all(v);
  for (const rs_msg_t& m : c.recv(6, 3.0)) {
    pos[m.src - RS_ADDR_JOINT_FIRST] = f32(m, 1);
    tau[m.src - RS_ADDR_JOINT_FIRST] = f32(m, 3);
  }
  for (int k = 0; k < 100; ++k) {
    v.clear();
    for (uint8_t a = RS_ADDR_JOINT_FIRST; a <= RS_ADDR_JOINT_LAST; ++a)
      v.push_back(pos_torque(a, pos[a - RS_ADDR_JOINT_FIRST], tau[a - RS_ADDR_JOINT_FIRST]));
    v.push_back(req(RS_CMD_GET_ACTUALPOSITION, RS_ADDR_FINGER_FIRST));  // marker: end of the cycle
    c.send_all(v);
    for (bool done = false; !done;) {
      const std::vector<rs_msg_t> r = c.recv(1, 3.0);  // everything that has arrived, >= 1
      if (r.empty()) break;
      for (const rs_msg_t& m : r) {
        uint8_t b[RS_FRAME_MAX];
        size_t n = 0;
        rs_frame_encode(RS_FRAMING_RAW, &m, b, sizeof b, &n);
        out.rx.insert(out.rx.end(), b, b + n);
        done = done || m.src == RS_ADDR_FINGER_FIRST;
      }
    }
  }
  c.close_port();
  EXPECT_EQ(wait_exit(p), 0);
  lcm_eventlog_t* el = lcm_eventlog_create(log.c_str(), "r");
  EXPECT_NE(el, nullptr);
  if (el) {
    for (lcm_eventlog_event_t* ev = lcm_eventlog_read_next_event(el); ev; ev = lcm_eventlog_read_next_event(el)) {
      const uint8_t* d = static_cast<const uint8_t*>(ev->data);
      out.truth.emplace_back(d, d + ev->datalen);
      lcm_eventlog_free_event(ev);
    }
    lcm_eventlog_destroy(el);
  }
  for (const std::string& f : {log, p.out, p.err}) std::remove(f.c_str());
  return out;
}

TEST(HostsimCli, LockstepRunsOfTheExecutableAreIdentical) {
  const ExeRun a = run_exe("a", "5"), b = run_exe("b", "5"), c = run_exe("c", "6"), s = run_exe("s", "5", 100),
               k = run_exe("k", "5", 0, true), ks = run_exe("ks", "5", 100, true);
  EXPECT_GT(a.rx.size(), 100u * 18u * 20u * 9u / 10u);
  EXPECT_GE(a.truth.size(), 100u);
  EXPECT_EQ(a.rx, b.rx);
  EXPECT_EQ(a.truth, b.truth);
  EXPECT_EQ(a.rx, s.rx) << "busy polling changes the bytes";
  EXPECT_EQ(a.truth, s.truth) << "busy polling changes the truth";
  EXPECT_NE(a.rx, c.rx) << "another seed differs";
  EXPECT_EQ(a.rx, k.rx) << "the simulation link changes the bytes";
  EXPECT_EQ(a.truth, k.truth) << "the simulation link changes the truth";
  EXPECT_EQ(a.rx, ks.rx) << "busy polling on the simulation link changes the bytes";
  EXPECT_EQ(a.truth, ks.truth);
}

// A socket at path that nobody listens on any more (what a killed simulator leaves).
void make_stale_socket(const std::string& path) {
  sockaddr_un sa{};
  sa.sun_family = AF_UNIX;
  std::memcpy(sa.sun_path, path.c_str(), path.size() + 1);
  const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(bind(fd, reinterpret_cast<const sockaddr*>(&sa), sizeof sa), 0) << std::strerror(errno);
  close(fd);
}

TEST(HostsimCli, SimLinkRefusesBadPathsWithExitCodes) {
  std::string out, err;
  // No path: a usage error.
  EXPECT_EQ(run({"--link", "sim:"}, &out, &err), 2);
  EXPECT_NE(err.find("--link sim: needs a socket path"), std::string::npos) << err;
  // A directory that does not exist: a set-up failure, exit 1, saying so.
  EXPECT_EQ(run({"--link", "sim:/nonexistent-jaco-dir/hs.sock"}, &out, &err), 1);
  EXPECT_NE(err.find("sim:/nonexistent-jaco-dir/hs.sock: bind: No such file or directory (the directory does not exist)"),
            std::string::npos) << err;
  // A path that exists (a file, or a stale socket) is never replaced: exit 1, left as it was.
  const std::string file = tmp_path("sim_exists");
  std::ofstream(file) << "keep me";
  EXPECT_EQ(run({"--link", "sim:" + file, "--mode", "lockstep"}, &out, &err), 1);
  EXPECT_NE(err.find("sim:" + file + " exists; refusing to replace it"), std::string::npos) << err;
  EXPECT_EQ(slurp(file), "keep me");
  std::remove(file.c_str());
  const std::string stale = tmp_path("sim_stale");
  make_stale_socket(stale);
  EXPECT_EQ(run({"--link", "sim:" + stale, "--mode", "lockstep"}, &out, &err), 1);
  EXPECT_NE(err.find("exists; refusing to replace it"), std::string::npos) << err;
  EXPECT_TRUE(exists(stale));
  std::remove(stale.c_str());
  // Longer than a Unix socket address takes.
  EXPECT_EQ(run({"--link", "sim:/tmp/" + std::string(120, 'x')}, &out, &err), 1);
  EXPECT_NE(err.find("socket path too long"), std::string::npos) << err;
}

TEST(HostsimCli, SimLinkServesOneClientAndEndsWithIt) {
  const std::string path = tmp_path("sim_one"), link = "sim:" + path;
  Proc p = spawn({"--link", link, "--mode", "lockstep", "--verbose"});
  Client c;
  ASSERT_TRUE(c.open(link, RS_FRAMING_RAW, 10.0));
  struct stat st;
  ASSERT_EQ(lstat(path.c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  std::vector<rs_msg_t> v;
  for (uint8_t a = RS_ADDR_JOINT_FIRST; a <= RS_ADDR_JOINT_LAST; ++a) v.push_back(pos_torque(a, 0.0f, 0.0f));
  ASSERT_TRUE(c.send_all(v));
  ASSERT_EQ(c.recv(18, 3.0).size(), 18u);
  // A second master while the first is connected: closed at once (it reads the end of
  // the stream), and the first one is still served.
  Client second;
  ASSERT_TRUE(second.open(link, RS_FRAMING_RAW, 2.0));
  second.send_all(v);
  EXPECT_TRUE(second.recv(1, 0.3).empty());
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(c.send_all(v));
    ASSERT_EQ(c.recv(18, 3.0).size(), 18u) << "cycle " << k;
  }
  c.close_port();
  second.close_port();
  EXPECT_EQ(wait_exit(p), 0) << slurp(p.err);
  EXPECT_FALSE(exists(path)) << "the socket is removed at exit";
  const std::string e = slurp(p.err);
  EXPECT_NE(e.find("cycles=11 "), std::string::npos) << e;
  EXPECT_NE(e.find("link_clients=1 link_refused=1"), std::string::npos) << e;
  EXPECT_NE(slurp(p.out).find("sim:" + path + " -> Unix socket"), std::string::npos) << slurp(p.out);
  std::remove(p.out.c_str());
  std::remove(p.err.c_str());
}

// Realtime over the simulation link keeps the byte timing of the modelled bus: at 115200
// baud the 6 commands (120 bytes) take 10.4 ms to arrive and the 18 replies (360 bytes)
// 31.2 ms to leave, so they cannot all be in before 41.7 ms. A client that leaves is
// followed by the next one; SIGTERM removes the socket.
TEST(HostsimCli, SimLinkKeepsTheRealtimeByteTiming) {
  const std::string path = tmp_path("sim_rt"), link = "sim:" + path;
  Proc p = spawn({"--link", link, "--mode", "realtime", "--baud", "115200"});
  std::vector<rs_msg_t> v;
  for (uint8_t a = RS_ADDR_JOINT_FIRST; a <= RS_ADDR_JOINT_LAST; ++a) v.push_back(req(RS_CMD_GET_ACTUALPOSITION, a));
  std::vector<rs_msg_t> v14;
  for (uint8_t a = RS_ADDR_JOINT_FIRST; a <= RS_ADDR_JOINT_LAST; ++a) v14.push_back(pos_torque(a, 0.0f, 0.0f));
  for (int client = 0; client < 2; ++client) {
    Client c;
    ASSERT_TRUE(c.open(link, RS_FRAMING_RAW, 10.0));
    ASSERT_EQ(c.send_all(v), true);
    ASSERT_EQ(c.recv(6, 3.0).size(), 6u) << "client " << client;
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(c.send_all(v14));
    const std::vector<rs_msg_t> r = c.recv(18, 3.0);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.size(), 18u) << "client " << client;
    EXPECT_GE(ms, 41.0) << "replies before their wire time, client " << client;
    c.close_port();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(p.pid, SIGTERM);
  EXPECT_EQ(wait_exit(p), 0) << slurp(p.err);
  EXPECT_FALSE(exists(path));
  std::remove(p.out.c_str());
  std::remove(p.err.c_str());
}

}  // namespace
