// jaco-hostsim: the JACO2 in ODE behind a virtual serial port (docs/hostsim.md).
#include <limits.h>
#include <strings.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "jaco/arm.h"

#include "hostsim/sim.hpp"

#include "hostsim/proto.hpp"

#include "jaco/port/posix/path.h"

namespace {

hostsim::Sim* g_sim = nullptr;

void on_signal(int) {
  if (g_sim) g_sim->stop();
}

const char kUsage[] =
    "usage: jaco-hostsim --link PATH|sim:PATH [options]\n"
    "\n"
    "Simulated Kinova JACO2 (ODE physics, emulated actuators 0x10-0x18) on a pty.\n"
    "PATH becomes a symlink to the pty slave; open it like /dev/ttyUSB0.\n"
    "sim:PATH instead listens on a Unix socket at PATH (the simulation link, no tty:\n"
    "faster lockstep; jaco-fw --device sim:PATH), same bytes and rules.\n"
    "\n"
    "Link and time:\n"
    "  --link PATH              symlink to create (required; removed at exit)\n"
    "  --link sim:PATH          or: the socket to create (PATH must not exist; removed at exit)\n"
    "  --framing raw|framed     raw: bare 20-byte messages (default); framed: A5 5A 14 msg CRC16\n"
    "  --baud N                 line rate for pacing, 8N1 (default 3000000)\n"
    "  --mode realtime|lockstep realtime (default): physics follows the wall clock;\n"
    "                           lockstep: one bus period per completed command cycle\n"
    "  --bus-period-ms MS       physics per lockstep cycle (default 2)\n"
    "  --physics-hz N           ODE step rate (default 2000)\n"
    "  --cycle-set J,J,..       joints (1-6) whose motion command closes a cycle (default 1,2,3,4,5,6)\n"
    "  --lockstep-idle-ms MS    close a partial cycle after the link is idle this long (default 100)\n"
    "  --lockstep-spin-us US    lockstep: poll the pty without sleeping up to US before blocking\n"
    "                           (default 0 = block at once; trades a busy core for wake-up latency)\n"
    "  --ring-spin-us US        lockstep on the simulation link's shared-memory ring: spin up to US\n"
    "                           before sleeping on its futex (default 100; 0 = sleep at once)\n"
    "  --duration S             simulated seconds, then exit (default: until SIGINT/SIGTERM;\n"
    "                           lockstep also exits when the client closes the port)\n"
    "  --reply-latency-us N[,N..] reply latency, one value or 9 (0x10..0x18) (default 100)\n"
    "  --duplex half|full       realtime reply timing (default half): half = replies one latency\n"
    "                           after the master's last byte, back to back in address order;\n"
    "                           full = each one latency after its own command\n"
    "  --reply-flag-word none|1 0x14 word that selects 2 or 3 replies (default none: always 3)\n"
    "  --torque-sign-flip J,..  joints (1-6) that report torque with the opposite sign\n"
    "  --require-validation     0x203 switches to torque only after a valid 0x201/0x202\n"
    "                           (default: 0x203 checks the torques itself, like the 2019 client)\n"
    "  --switch-refusal-answer N  0x204 u32[0] for a refused torque switch, 0..4294967295\n"
    "                           but not 257 (default 0; 1 = \"still in position mode\")\n"
    "\n"
    "Arm:\n"
    "  --model FILE             URDF (default: the shipped jaco2.urdf)\n"
    "  --payload KG             point mass at the flange (default 0)\n"
    "  --initial-angles D1,..,D6  robot angles in deg, Table 3.4 (default HOME\n"
    "                           275,167.5,57.5,240.7,82.7,75.6); values beyond 360 allowed\n"
    "  --perturb PCT            seeded +-PCT % on each link's mass and inertia (default 0)\n"
    "  --no-friction            no Coulomb/viscous joint friction\n"
    "  --friction-scale X       multiply the default Coulomb and viscous friction (default 1)\n"
    "  --no-armature            no reflected rotor inertia\n"
    "  --armature-scale X       multiply the default rotor inertia (default 1)\n"
    "  --torque-lag-ms MS       actuator torque-loop lag (default 1)\n"
    "  --friction-comp F        torque mode: the actuator cancels fraction F (0..1) of the gear\n"
    "                           friction it measured (output-sensor loop; default 0)\n"
    "  --watchdog-ms MS         torque inactivity time (default 200; 0x214 changes it)\n"
    "  --seed N                 seed for noise, faults, perturbation (default 1)\n"
    "\n"
    "Faults (repeatable; joints 1..6; t in simulated seconds):\n"
    "  --fault drop:rate=R[,joint=J][,t=T]       drop each reply message with probability R\n"
    "  --fault corrupt:rate=R[,joint=J][,t=T]    flip one bit of each reply byte with probability R\n"
    "  --fault late:us=U[,joint=J][,t=T]         replies U us later (lockstep: ceil(U/period) cycles)\n"
    "  --fault silent:joint=J[,t=T]              actuator stops answering (and hearing) from T\n"
    "  --fault nan:joint=J[,t=T][,field=F]       F = position|velocity|torque|current reads NaN\n"
    "  --fault overheat:joint=J[,t=T][,temp=C]   frame temperature jumps to C (default 80)\n"
    "  --fault stuck:joint=J[,t=T]               reported encoder position freezes\n"
    "  --fault dup:joint=J[,t=T][,rate=R][,differ=1]  first reply of a burst sent twice (rate R per\n"
    "                                            burst, default 1; differ=1: the copy's position +2 deg)\n"
    "  --fault stale:joint=J[,t=T][,n=N]         the previous burst re-sent byte for byte (N bursts;\n"
    "                                            default every burst from T)\n"
    "  --fault wrongsrc:joint=J,as=K[,t=T]       joint J's replies carry joint K's source address\n"
    "  --fault jump:joint=J,deg=D[,t=T][,field=position]  reported position + D deg from T (stays)\n"
    "  --fault creep:joint=J,deg_per_cycle=R[,t=T]  reported position offset grows R deg a burst\n"
    "  --fault lose204:joint=J[,n=N][,t=T]  the switch to torque mode happens, its 0x204 answer is\n"
    "                           lost, the first N times (default 1; 0: every time)\n"
    "                                            (jump, creep: the velocity word stays true)\n"
    "\n"
    "Outputs:\n"
    "  --lcm-url URL            ground truth on LCM (memq://, file://LOG?mode=w, tcpq://, udpm://)\n"
    "  --lcm-channel NAME       truth channel (default JACO_SIM_TRUTH)\n"
    "  --record FILE            JSON line per received command (time, actuator, cmd, values)\n"
    "  --snapshot FILE.png      picture of the final pose\n"
    "  --frames DIR --fps N     picture sequence DIR/frame_NNNNNN.png at N frames per simulated s\n"
    "  --image WxH              picture size (default 640x480)\n"
    "  --verbose                counters at exit on stderr\n"
    "  --help                   this text\n"
    "\n"
    "Switches (--require-validation, --no-friction, --no-armature, --verbose) take an\n"
    "optional true|false|yes|no|on|off|1|0, as the next argument or after '=': a bare\n"
    "switch is true, and the next argument is its value only if it is such a word.\n"
    "Every path is checked before the link is opened: --model a readable regular file;\n"
    "--record and an --lcm-url file://LOG?mode=w log created and kept (written from the\n"
    "start), --snapshot created and removed again (written at exit), --frames a\n"
    "directory or one that can be made; an existing file is not truncated by the check.\n"
    "\n"
    "Exit status: 0 done, 1 set-up failed (link, model contents, LCM; a sim: PATH that\n"
    "exists or whose directory is missing; a snapshot at exit; --help not written),\n"
    "2 bad arguments (values, and any path above that cannot be read or written).\n"
    "The bus contract (replies, lockstep cycle, faults, outputs) is in docs/hostsim.md.\n";

int bad(const std::string& msg) {
  std::fprintf(stderr, "jaco-hostsim: %s\n(see jaco-hostsim --help)\n", msg.c_str());
  return 2;
}

bool num(const char* s, double* v) {
  if (!s || !*s) return false;
  char* end = nullptr;
  *v = std::strtod(s, &end);
  return end && *end == '\0' && std::isfinite(*v);
}

bool num_list(const std::string& s, std::vector<double>* out) {
  std::stringstream ss(s);
  std::string item;
  out->clear();
  while (std::getline(ss, item, ',')) {
    double v = 0;
    if (!num(item.c_str(), &v)) return false;
    out->push_back(v);
  }
  return !out->empty();
}

// A switch's value word, as jaco-fw's booleans take it.
bool bool_word(const char* s, bool* out) {
  static const char* const t[] = {"1", "true", "yes", "on"};
  static const char* const f[] = {"0", "false", "no", "off"};
  for (int i = 0; i < 4; ++i) {
    if (strcasecmp(s, t[i]) == 0) return *out = true, true;
    if (strcasecmp(s, f[i]) == 0) return *out = false, true;
  }
  return false;
}

// Every path, before anything is opened: "" if fine, else the message (naming the path).
// The outputs written from the start (--record, the LCM log) are created and kept, and
// removed again when a later check refuses the run; --snapshot is created and removed.
std::string check_paths(const hostsim::SimOptions& o) {
  char why[512];
  std::vector<std::string> made;
  auto out = [&](const char* opt, const std::string& path, port_path_new_t keep) -> std::string {
    bool created = false;
    const bool ok = port_path_check_output(path.c_str(), keep, &created, why, sizeof why);
    if (created) made.push_back(path);
    return ok ? "" : std::string(opt) + " '" + path + "': " + why;
  };
  auto refuse = [&](const std::string& msg) {
    for (const std::string& m : made) std::remove(m.c_str());
    return msg;
  };
  std::string e;
  if (!port_path_check_input(o.model_path.c_str(), why, sizeof why))
    return refuse("--model '" + o.model_path + "': " + why);
  if (!o.frames_dir.empty() && !port_path_check_output_dir(o.frames_dir.c_str(), why, sizeof why))
    return refuse("--frames '" + o.frames_dir + "': " + why);
  if (!o.snapshot_png.empty() && !(e = out("--snapshot", o.snapshot_png, PORT_PATH_REMOVE)).empty()) return refuse(e);
  if (!o.record_path.empty() && !(e = out("--record", o.record_path, PORT_PATH_KEEP)).empty()) return refuse(e);
  char log[4096];
  bool writes = false;
  if (port_path_lcm_file(o.lcm_url.c_str(), log, sizeof log, &writes)) {
    if (!writes) return refuse("--lcm-url '" + o.lcm_url + "': LCM's file provider reads unless told to write: add ?mode=w");
    if (!(e = out("--lcm-url", log, PORT_PATH_KEEP)).empty()) return refuse(e);
  }
  return "";
}

std::string default_model(const char* argv0) {
  std::vector<std::string> cands;
  char exe[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  std::string dir;
  if (n > 0) {
    exe[n] = '\0';
    dir = exe;
  } else {
    dir = argv0;
  }
  const size_t slash = dir.rfind('/');
  dir = slash == std::string::npos ? "." : dir.substr(0, slash);
  cands.push_back(dir + "/../share/jaco-hostsim/jaco2.urdf");
  cands.push_back(JACO_HOSTSIM_SOURCE_MODEL);
  for (const std::string& c : cands)
    if (access(c.c_str(), R_OK) == 0) return c;
  return cands.back();
}

}  // namespace

int main(int argc, char** argv) {
  hostsim::SimOptions o;
  double physics_hz = 2000;
  bool have_link = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    // A switch: --NAME, --NAME WORD or --NAME=WORD (WORD a boolean word).
    auto flag = [&](const char* name, bool* out) {
      const size_t n = std::strlen(name);
      if (a.compare(0, n, name) != 0 || (a.size() > n && a[n] != '=')) return 0;
      *out = true;
      if (a.size() > n) return bool_word(a.c_str() + n + 1, out) ? 1 : -1;
      if (i + 1 < argc && bool_word(argv[i + 1], out)) ++i;
      return 1;
    };
    bool sw = false;
    int got = 0;
    if ((got = flag("--require-validation", &sw)) != 0) {
      if (got < 0) return bad("--require-validation=VALUE takes true|false|yes|no|on|off|1|0");
      o.require_validation = sw;
      continue;
    }
    if ((got = flag("--no-friction", &sw)) != 0) {
      if (got < 0) return bad("--no-friction=VALUE takes true|false|yes|no|on|off|1|0");
      o.arm.friction = !sw;
      continue;
    }
    if ((got = flag("--no-armature", &sw)) != 0) {
      if (got < 0) return bad("--no-armature=VALUE takes true|false|yes|no|on|off|1|0");
      o.arm.armature = !sw;
      continue;
    }
    if ((got = flag("--verbose", &sw)) != 0) {
      if (got < 0) return bad("--verbose=VALUE takes true|false|yes|no|on|off|1|0");
      o.verbose = sw;
      continue;
    }
    auto val = [&](const char** out) {
      if (i + 1 >= argc) return false;
      *out = argv[++i];
      return true;
    };
    const char* v = nullptr;
    double d = 0;
    std::vector<double> list;
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      if (std::fflush(stdout) != 0 || std::ferror(stdout) || std::fclose(stdout) != 0) {
        std::fprintf(stderr, "jaco-hostsim: cannot write the help to stdout: %s\n", std::strerror(errno));
        return 1;
      }
      return 0;
    } else if (a == "--link") {
      if (!val(&v) || !*v) return bad("--link needs a path");
      o.link_socket = std::strncmp(v, "sim:", 4) == 0;
      o.link_path = o.link_socket ? v + 4 : v;
      if (o.link_path.empty()) return bad("--link sim: needs a socket path (--link sim:PATH)");
      have_link = true;
    } else if (a == "--framing") {
      if (!val(&v)) return bad("--framing needs raw or framed");
      rs_framing_t f;
      if (rs_framing_from_name(v, &f) != RS_OK) return bad(std::string("unknown framing '") + v + "' (raw, framed)");
      o.framing = static_cast<int>(f);
    } else if (a == "--baud") {
      if (!val(&v) || !num(v, &d) || d < RS_BAUD_MIN || d > RS_BAUD_MAX || d != std::floor(d)) return bad("--baud needs an integer in [" + std::to_string(RS_BAUD_MIN) + ", " + std::to_string(RS_BAUD_MAX) + "]");
      o.baud = static_cast<uint32_t>(d);
    } else if (a == "--mode") {
      if (!val(&v)) return bad("--mode needs realtime or lockstep");
      if (std::strcmp(v, "realtime") == 0) o.mode = hostsim::SimMode::kRealtime;
      else if (std::strcmp(v, "lockstep") == 0) o.mode = hostsim::SimMode::kLockstep;
      else return bad(std::string("unknown mode '") + v + "' (realtime, lockstep)");
    } else if (a == "--bus-period-ms") {
      if (!val(&v) || !num(v, &d) || d <= 0 || d > 100) return bad("--bus-period-ms needs a value in (0, 100]");
      o.bus_period_s = d * 1e-3;
    } else if (a == "--physics-hz") {
      if (!val(&v) || !num(v, &d) || d < 100 || d > 100000) return bad("--physics-hz needs a value in [100, 100000]");
      physics_hz = d;
    } else if (a == "--cycle-set") {
      if (!val(&v) || !num_list(v, &list)) return bad("--cycle-set needs joints like 1,2,3,4,5,6");
      o.cycle_set = 0;
      for (double j : list) {
        if (j != std::floor(j) || j < 1 || j > 6) return bad("--cycle-set joints are 1..6");
        o.cycle_set = static_cast<uint16_t>(o.cycle_set | (1u << (static_cast<int>(j) - 1)));
      }
    } else if (a == "--lockstep-spin-us") {
      if (!val(&v) || !num(v, &d) || d < 0 || d > 100000) return bad("--lockstep-spin-us needs a value in [0, 100000]");
      o.lockstep_spin_us = d;
    } else if (a == "--ring-spin-us") {
      if (!val(&v) || !num(v, &d) || d < 0 || d > 2000) return bad("--ring-spin-us needs a value in [0, 2000]");
      o.ring_spin_us = d;
    } else if (a == "--lockstep-idle-ms") {
      if (!val(&v) || !num(v, &d) || d < 1 || d > 60000) return bad("--lockstep-idle-ms needs a value in [1, 60000]");
      o.lockstep_idle_ms = d;
    } else if (a == "--duration") {
      if (!val(&v) || !num(v, &d) || d < 0) return bad("--duration needs seconds >= 0");
      o.duration_s = d;
    } else if (a == "--reply-latency-us") {
      if (!val(&v) || !num_list(v, &list) || (list.size() != 1 && list.size() != 9)) return bad("--reply-latency-us needs 1 or 9 values");
      for (size_t k = 0; k < 9; ++k) {
        const double u = list.size() == 1 ? list[0] : list[k];
        if (u < 0 || u > 1e6) return bad("--reply-latency-us values must be in [0, 1e6]");
        o.reply_latency_us[k] = u;
      }
    } else if (a == "--duplex") {
      if (!val(&v)) return bad("--duplex needs half or full");
      if (std::strcmp(v, "half") == 0) o.duplex = hostsim::Duplex::kHalf;
      else if (std::strcmp(v, "full") == 0) o.duplex = hostsim::Duplex::kFull;
      else return bad(std::string("unknown duplex '") + v + "' (half, full)");
    } else if (a == "--reply-flag-word") {
      if (!val(&v)) return bad("--reply-flag-word needs none or 1");
      if (std::strcmp(v, "none") == 0) o.reply_flag_word = 0xFF;
      else if (std::strcmp(v, "1") == 0) o.reply_flag_word = 1;
      else return bad("--reply-flag-word is none or 1");
    } else if (a == "--torque-sign-flip") {
      if (!val(&v) || !num_list(v, &list)) return bad("--torque-sign-flip needs joints like 2");
      for (double j : list) {
        if (j != std::floor(j) || j < 1 || j > 6) return bad("--torque-sign-flip joints are 1..6");
        o.torque_sign_flip = static_cast<uint16_t>(o.torque_sign_flip | (1u << (static_cast<int>(j) - 1)));
      }
    } else if (a == "--switch-refusal-answer") {
      if (!val(&v) || !num(v, &d) || d < 0 || d > 4294967295.0 || d != std::floor(d))
        return bad("--switch-refusal-answer needs an integer in [0, 4294967295]");
      if (d == RS_MODE_REPLY_TORQUE) return bad("--switch-refusal-answer 257 would report the refused switch as torque mode");
      o.switch_refusal_answer = static_cast<uint32_t>(d);
    } else if (a == "--model") {
      if (!val(&v) || !*v) return bad("--model needs a file");
      o.model_path = v;
    } else if (a == "--payload") {
      if (!val(&v) || !num(v, &d) || d < 0 || d > 10) return bad("--payload needs kg in [0, 10]");
      o.arm.payload_kg = d;
    } else if (a == "--initial-angles") {
      if (!val(&v)) return bad("--initial-angles needs 6 angles");
      std::string s = v;
      if (s.find(',') == std::string::npos) {  // also accept six separate arguments
        for (int k = 0; k < 5 && i + 1 < argc; ++k) s += std::string(",") + argv[++i];
      }
      if (!num_list(s, &list) || list.size() != 6) return bad("--initial-angles needs 6 numbers (deg)");
      for (size_t k = 0; k < 6; ++k) {
        if (std::fabs(list[k]) > JC_ARM_TURN_LIMIT_DEG) return bad("--initial-angles beyond +-27.7 turns");
        o.initial_robot_deg[k] = list[k];
      }
    } else if (a == "--perturb") {
      if (!val(&v) || !num(v, &d) || d < 0 || d >= 100) return bad("--perturb needs a percentage in [0, 100)");
      o.arm.perturb_pct = d;
    } else if (a == "--friction-scale") {
      if (!val(&v) || !num(v, &d) || d < 0 || d > 100) return bad("--friction-scale needs a value in [0, 100]");
      for (size_t k = 0; k < 6; ++k) {
        o.arm.coulomb_Nm[k] *= d;
        o.arm.viscous_Nms[k] *= d;
      }
    } else if (a == "--armature-scale") {
      if (!val(&v) || !num(v, &d) || d < 0 || d > 100) return bad("--armature-scale needs a value in [0, 100]");
      o.arm.armature_scale = d;
    } else if (a == "--torque-lag-ms") {
      if (!val(&v) || !num(v, &d) || d < 0 || d > 100) return bad("--torque-lag-ms needs a value in [0, 100]");
      o.torque_lag_ms = d;
    } else if (a == "--friction-comp") {
      if (!val(&v) || !num(v, &d) || d < 0 || d > 1) return bad("--friction-comp needs a value in [0, 1]");
      o.friction_comp = d;
    } else if (a == "--watchdog-ms") {
      if (!val(&v) || !num(v, &d) || d < 1 || d > 10000) return bad("--watchdog-ms needs a value in [1, 10000]");
      o.watchdog_ms = d;
    } else if (a == "--seed") {
      if (!val(&v) || !num(v, &d) || d < 0 || d != std::floor(d)) return bad("--seed needs an integer >= 0");
      o.seed = static_cast<uint64_t>(d);
    } else if (a == "--fault") {
      if (!val(&v)) return bad("--fault needs a spec");
      hostsim::FaultSpec f;
      std::string err;
      if (!hostsim::parse_fault(v, &f, &err)) return bad(err);
      o.faults.push_back(f);
    } else if (a == "--lcm-url") {
      if (!val(&v) || !*v) return bad("--lcm-url needs a URL");
      o.lcm_url = v;
    } else if (a == "--lcm-channel") {
      if (!val(&v) || !*v) return bad("--lcm-channel needs a name");
      o.lcm_channel = v;
    } else if (a == "--record") {
      if (!val(&v) || !*v) return bad("--record needs a file");
      o.record_path = v;
    } else if (a == "--snapshot") {
      if (!val(&v) || !*v) return bad("--snapshot needs a file");
      o.snapshot_png = v;
    } else if (a == "--frames") {
      if (!val(&v) || !*v) return bad("--frames needs a directory");
      o.frames_dir = v;
    } else if (a == "--fps") {
      if (!val(&v) || !num(v, &d) || d <= 0 || d > 1000) return bad("--fps needs a value in (0, 1000]");
      o.fps = d;
    } else if (a == "--image") {
      int w = 0, h = 0;
      if (!val(&v) || std::sscanf(v, "%dx%d", &w, &h) != 2 || w < 16 || h < 16 || w > 8192 || h > 8192)
        return bad("--image needs WxH, 16..8192");
      o.image_w = w;
      o.image_h = h;
    } else {
      return bad("unknown argument '" + a + "'");
    }
  }
  if (!have_link) return bad("--link PATH is required");
  o.arm.dt_s = 1.0 / physics_hz;
  if (o.model_path.empty()) o.model_path = default_model(argv[0]);
  const std::string path_err = check_paths(o);
  if (!path_err.empty()) return bad(path_err);

  hostsim::Sim sim;
  std::string err;
  if (!sim.init(o, &err)) {
    std::fprintf(stderr, "jaco-hostsim: %s\n", err.c_str());
    return 1;
  }
  g_sim = &sim;
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
  std::printf("jaco-hostsim: %s%s -> %s (%s, %u baud, %s, model %s)\n", o.link_socket ? "sim:" : "",
              o.link_path.c_str(), o.link_socket ? "Unix socket" : sim.pty_path().c_str(),
              rs_framing_name(static_cast<rs_framing_t>(o.framing)), o.baud,
              o.mode == hostsim::SimMode::kLockstep ? "lockstep" : "realtime", o.model_path.c_str());
  std::fflush(stdout);
  const int rc = sim.run();
  g_sim = nullptr;
  if (o.verbose) {
    const hostsim::SimStats& s = sim.stats();
    std::fprintf(stderr,
                 "jaco-hostsim: t=%.3f s cycles=%llu rx=%llu tx=%llu ignored=%llu dropped=%llu corrupted=%llu "
                 "skipped=%llu idle_closed=%llu frames=%llu collisions=%llu link_clients=%llu link_refused=%llu "
                 "link_ring_clients=%llu\n",
                 sim.time_s(), static_cast<unsigned long long>(s.cycles), static_cast<unsigned long long>(s.msgs_rx),
                 static_cast<unsigned long long>(s.msgs_tx), static_cast<unsigned long long>(s.msgs_ignored),
                 static_cast<unsigned long long>(s.replies_dropped), static_cast<unsigned long long>(s.bytes_corrupted),
                 static_cast<unsigned long long>(s.bytes_skipped), static_cast<unsigned long long>(s.idle_closed_cycles),
                 static_cast<unsigned long long>(s.frames), static_cast<unsigned long long>(s.bus_collisions),
                 static_cast<unsigned long long>(s.link_clients), static_cast<unsigned long long>(s.link_refused),
                 static_cast<unsigned long long>(s.link_ring_clients));
  }
  return rc;
}
