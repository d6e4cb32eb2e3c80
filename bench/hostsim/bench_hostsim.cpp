// bench_hostsim: measured speed of the simulator (not a test).
//  1. physics only: Arm::step at 2 kHz, real-time factor
//  2. lockstep in-process (no pty): 6 x 0x14 in, 18 replies out per 2 ms cycle
//  3. lockstep over the pty with a client thread, the way the firmware drives it (target
//     >= 50x real time): blocking poll, then busy poll (--lockstep-spin-us) on both ends
//     for comparison
//  4. side by side, in one run: ROUNDS rounds of [in-process, pty, the simulation link's
//     socket (jaco-fw's simsock:PATH), the socket with both ends busy-polling, the
//     simulation link's shared-memory ring (jaco-fw's sim:PATH, through jaco-fw's own port
//     code) with both ends spinning up to US before their futex sleep, the ring with no
//     spin (a futex wake-up each way)], each with the same client work per cycle (encode
//     6 x 0x14, decode 18 replies), so only the link differs; per-round rates, their
//     medians and the median of the per-round ratios link / in-process (target for the
//     simulation link: >= 0.80)
//  5. OSMesa render time per frame and PNG write time
// Usage: bench_hostsim [simulated_seconds (default 10) [lockstep_spin_us (default 200)
//                      [rounds (default 5)]]]
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "../../tests/hostsim/client.hpp"
#include "hostsim/render.hpp"
#include "jaco/port/posix/simlink.h"

using namespace hstest;
using Clock = std::chrono::steady_clock;

namespace {

double secs(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// Process CPU time (all threads): meaningful when the machine is shared.
double cpu_s() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::vector<rs_msg_t> round14() {
  std::vector<rs_msg_t> v;
  for (uint8_t a = RS_ADDR_JOINT_FIRST; a <= RS_ADDR_JOINT_LAST; ++a) v.push_back(pos_torque(a, 0.0f, 0.0f));
  return v;
}

// The 1, 5 and 15 minute load averages: the numbers mean little without them on a shared
// machine.
std::string loadavg() {
  double l[3] = {0, 0, 0};
  if (getloadavg(l, 3) != 3) return "?";
  char b[64];
  std::snprintf(b, sizeof b, "%.2f %.2f %.2f", l[0], l[1], l[2]);
  return b;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// One lockstep measurement: real-time factors in wall and process CPU time.
struct Rate {
  bool ok = false;
  double us_per_cycle = 0, rtf_wall = 0, rtf_cpu = 0;
  size_t replies = 0;
};

// A lockstep Sim without a link, driven in-process; false (with the reason on stderr) if it
// cannot be built.
bool init_inproc(hostsim::Sim* sim) {
  hostsim::SimOptions o;
  o.no_link = true;
  o.mode = hostsim::SimMode::kLockstep;
  o.model_path = model_path();
  std::string err;
  if (!sim->init(o, &err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return false;
  }
  return true;
}

// Lockstep in-process with the client's work of a link run: the commands are encoded each
// cycle and every reply byte goes through the client's stream decoder.
Rate inproc_with_client_work(int cycles, double sim_s) {
  Rate r;
  hostsim::Sim sim;
  if (!init_inproc(&sim)) return r;
  rs_stream_t rx;
  rs_stream_init(&rx, RS_FRAMING_RAW);
  size_t replies = 0;
  const auto t0 = Clock::now();
  const double c0 = cpu_s();
  for (int k = 0; k < cycles; ++k) {
    std::vector<uint8_t> bytes;
    for (const rs_msg_t& m : round14()) {
      uint8_t b[RS_FRAME_MAX];
      size_t n = 0;
      rs_frame_encode(RS_FRAMING_RAW, &m, b, sizeof b, &n);
      bytes.insert(bytes.end(), b, b + n);
    }
    sim.feed_rx(bytes.data(), bytes.size());
    std::vector<rs_msg_t> got;
    for (uint8_t b : sim.take_tx()) {
      rs_msg_t m;
      if (rs_stream_push(&rx, b, &m)) got.push_back(m);
    }
    replies += got.size();
  }
  const double w = secs(t0, Clock::now()), cpu = cpu_s() - c0;
  r.ok = replies == static_cast<size_t>(18 * cycles);
  r.rtf_wall = sim_s / w;
  r.rtf_cpu = sim_s / cpu;
  return r;
}

// Lockstep over a link (the pty, or the simulation link with socket = true): the simulator
// in its thread, this thread the client.
Rate over_link(int cycles, double sim_s, bool socket, double sim_spin_us, double client_spin_us) {
  Rate r;
  hostsim::SimOptions o;
  o.mode = hostsim::SimMode::kLockstep;
  o.lockstep_spin_us = sim_spin_us;
  o.link_socket = socket;
  SimRunner run(o);
  std::string err;
  if (!run.start(&err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return r;
  }
  Client c;
  if (!c.open(run.link(), RS_FRAMING_RAW)) {
    std::fprintf(stderr, "cannot open %s\n", run.link().c_str());
    return r;
  }
  c.spin_us = client_spin_us;
  const auto t0 = Clock::now();
  const double c0 = cpu_s();
  for (int k = 0; k < cycles; ++k) {
    c.send_all(round14());
    r.replies += c.recv(18, 1.0).size();
  }
  const double w = secs(t0, Clock::now()), cpu = cpu_s() - c0;
  c.close_port();
  run.stop();
  r.ok = r.replies == static_cast<size_t>(18 * cycles);
  r.us_per_cycle = 1e6 * w / cycles;
  r.rtf_wall = sim_s / w;
  r.rtf_cpu = sim_s / cpu;
  return r;
}

// Lockstep over the simulation link's shared-memory ring, the client being jaco-fw's port
// (port_simlink_open "sim:PATH", its ring read and write); both ends spin up to spin_us
// (0: each sleeps on the futex at once).
Rate over_ring(int cycles, double sim_s, double spin_us) {
  Rate r;
  hostsim::SimOptions o;
  o.mode = hostsim::SimMode::kLockstep;
  o.link_socket = true;
  o.ring_spin_us = spin_us;
  SimRunner run(o);
  std::string err;
  if (!run.start(&err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return r;
  }
  const std::string name = run.link();
  port_serial_t ser;
  port_simring* ring = nullptr;
  port_status_t st = PORT_ERR_OPEN;
  for (int k = 0; k < 500 && st != PORT_OK; ++k) {  // the listener may not be up yet
    st = port_simlink_open(&ser, name.c_str(), &ring);
    if (st != PORT_OK) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (st != PORT_OK || !ring) {
    std::fprintf(stderr, "cannot open %s: %s\n", name.c_str(), port_status_str(st));
    return r;
  }
  const int64_t spin_ns = static_cast<int64_t>(spin_us * 1e3);
  rs_stream_t rx;
  rs_stream_init(&rx, RS_FRAMING_RAW);
  const auto t0 = Clock::now();
  const double c0 = cpu_s();
  for (int k = 0; k < cycles; ++k) {
    uint8_t out[6 * RS_FRAME_MAX];
    size_t len = 0;
    for (const rs_msg_t& m : round14()) {
      size_t n = 0;
      rs_frame_encode(RS_FRAMING_RAW, &m, out + len, sizeof out - len, &n);
      len += n;
    }
    size_t n = 0;
    if (port_simlink_ring_write_until(&ser, ring, out, len, port_simring_now_ns() + 1000000000, &n) != PORT_OK) break;
    uint8_t in[18 * RS_MSG_SIZE];
    size_t got = 0;
    port_simlink_ring_read_until(&ser, ring, in, sizeof in, sizeof in, port_simring_now_ns() + 1000000000, spin_ns,
                                 &got);
    for (size_t b = 0; b < got; ++b) {
      rs_msg_t m;
      if (rs_stream_push(&rx, in[b], &m)) ++r.replies;
    }
  }
  const double w = secs(t0, Clock::now()), cpu = cpu_s() - c0;
  port_simlink_close(&ser, ring);
  run.stop();
  r.ok = r.replies == static_cast<size_t>(18 * cycles);
  r.us_per_cycle = 1e6 * w / cycles;
  r.rtf_wall = sim_s / w;
  r.rtf_cpu = sim_s / cpu;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const double sim_s = argc > 1 ? std::atof(argv[1]) : 10.0;
  const double spin_us = argc > 2 ? std::atof(argv[2]) : 200.0;
  const int rounds = argc > 3 ? std::atoi(argv[3]) : 5;
  if (!(sim_s > 0) || !(spin_us > 0 && spin_us <= 1e6) || rounds < 1 || rounds > 100) {
    std::fprintf(stderr,
                 "usage: bench_hostsim [simulated_seconds > 0 [lockstep_spin_us in (0, 1e6], default 200 "
                 "[rounds in [1, 100], default 5]]]\n");
    return 2;
  }
  const int cycles = static_cast<int>(sim_s / 0.002);
  std::printf("bench_hostsim: %.1f simulated s (%d cycles of 2 ms, 4 ODE steps each)\n", sim_s, cycles);

  {  // 1. physics only
    hostsim::ArmConfig c;
    c.urdf_path = model_path();
    hostsim::Arm arm;
    std::string err;
    if (arm.load(c, &err) != hostsim::ArmStatus::kOk) {
      std::fprintf(stderr, "%s\n", err.c_str());
      return 1;
    }
    arm.set_state({4.8, 1.3, 2.6, 4.2, -1.7, 2.9}, {});
    const hostsim::Vec6 tau = arm.gravity_hold_Nm();
    const int steps = cycles * 4;
    const auto t0 = Clock::now();
    const double c0 = cpu_s();
    for (int k = 0; k < steps; ++k) arm.step(tau);
    const double w = secs(t0, Clock::now()), cpu = cpu_s() - c0;
    std::printf("physics only        : %8.2f us per dWorldStep, real-time factor %7.1fx wall, %7.1fx cpu\n",
                1e6 * w / steps, sim_s / w, sim_s / cpu);
    hostsim::ArmConfig b = c;
    b.friction = false;
    b.armature = false;
    hostsim::Arm bare;
    bare.load(b, &err);
    bare.set_state({4.8, 1.3, 2.6, 4.2, -1.7, 2.9}, {});
    const auto t1 = Clock::now();
    const double c1 = cpu_s();
    for (int k = 0; k < steps; ++k) bare.step(tau);
    const double w1 = secs(t1, Clock::now()), cpu1 = cpu_s() - c1;
    std::printf("physics, rigid only : %8.2f us per dWorldStep, real-time factor %7.1fx wall, %7.1fx cpu"
                " (no friction, no rotor rows)\n", 1e6 * w1 / steps, sim_s / w1, sim_s / cpu1);
  }
  {  // 2. in-process lockstep
    hostsim::Sim sim;
    if (!init_inproc(&sim)) return 1;
    std::vector<uint8_t> bytes;
    for (const rs_msg_t& m : round14()) {
      uint8_t b[RS_FRAME_MAX];
      size_t n = 0;
      rs_frame_encode(RS_FRAMING_RAW, &m, b, sizeof b, &n);
      bytes.insert(bytes.end(), b, b + n);
    }
    size_t rx = 0;
    const auto t0 = Clock::now();
    const double c0 = cpu_s();
    for (int k = 0; k < cycles; ++k) {
      sim.feed_rx(bytes.data(), bytes.size());
      rx += sim.take_tx().size();
    }
    const double w = secs(t0, Clock::now()), cpu = cpu_s() - c0;
    std::printf("lockstep in-process : %8.2f us per cycle,     real-time factor %7.1fx wall, %7.1fx cpu (%zu reply bytes)\n",
                1e6 * w / cycles, sim_s / w, sim_s / cpu, rx);
  }
  {  // 3. lockstep over the pty, blocking and with the opt-in busy poll on both ends
    auto run_pty = [&](double sim_spin, double client_spin) {
      return over_link(cycles, sim_s, false, sim_spin, client_spin);
    };
    const Rate b = run_pty(0.0, 0.0);
    std::printf("lockstep over pty   : %8.2f us per cycle,     real-time factor %7.1fx wall, %7.1fx cpu"
                " (sim + client threads, blocking poll; %zu/%d replies)\n",
                b.us_per_cycle, b.rtf_wall, b.rtf_cpu, b.replies, 18 * cycles);
    const Rate cl = run_pty(0.0, spin_us);
    std::printf("  client spins      : %8.2f us per cycle,     real-time factor %7.1fx wall, %7.1fx cpu"
                " (client busy-polls %.0f us, sim blocks; %zu/%d replies)\n",
                cl.us_per_cycle, cl.rtf_wall, cl.rtf_cpu, spin_us, cl.replies, 18 * cycles);
    const Rate s = run_pty(spin_us, spin_us);
    std::printf("  both spin         : %8.2f us per cycle,     real-time factor %7.1fx wall, %7.1fx cpu"
                " (and --lockstep-spin-us %.0f; %zu/%d replies)\n",
                s.us_per_cycle, s.rtf_wall, s.rtf_cpu, spin_us, s.replies, 18 * cycles);
    if (b.us_per_cycle > 0 && cl.us_per_cycle > 0 && s.us_per_cycle > 0)
      std::printf("  vs blocking       : wall speed x%.2f client spins, x%.2f both spin; cpu-time speed x%.2f, x%.2f\n",
                  b.us_per_cycle / cl.us_per_cycle, b.us_per_cycle / s.us_per_cycle, cl.rtf_cpu / b.rtf_cpu,
                  s.rtf_cpu / b.rtf_cpu);
    if (!b.ok || !cl.ok || !s.ok) {
      std::fprintf(stderr, "lockstep over pty: replies missing\n");
      return 1;
    }
  }
  {  // 4. side by side: the links against in-process, round after round
    struct Case {
      const char* name;
      bool inproc, socket, ring;
      double sim_spin, client_spin;
      std::vector<double> wall, cpu, ratio_wall, ratio_cpu;
    };
    std::vector<Case> cs = {{"in-process", true, false, false, 0, 0, {}, {}, {}, {}},
                            {"pty", false, false, false, 0, 0, {}, {}, {}, {}},
                            {"socket", false, true, false, 0, 0, {}, {}, {}, {}},
                            {"socket, both spin", false, true, false, spin_us, spin_us, {}, {}, {}, {}},
                            {"ring, both spin", false, true, true, spin_us, spin_us, {}, {}, {}, {}},
                            {"ring, no spin", false, true, true, 0, 0, {}, {}, {}, {}}};
    std::printf("side by side        : %d rounds of %.1f simulated s each, in turn: in-process, pty, socket "
                "(simsock:), socket with both ends busy-polling %.0f us, ring (sim:) with both ends spinning "
                "%.0f us, ring without spinning; same client work per cycle; load %s\n",
                rounds, sim_s, spin_us, spin_us, loadavg().c_str());
    bool all_ok = true;
    for (int k = 0; k < rounds; ++k) {
      double base_wall = 0, base_cpu = 0;
      std::printf("  round %d          :", k + 1);
      for (Case& c : cs) {
        const Rate r = c.inproc ? inproc_with_client_work(cycles, sim_s)
                       : c.ring ? over_ring(cycles, sim_s, c.sim_spin)
                                : over_link(cycles, sim_s, c.socket, c.sim_spin, c.client_spin);
        all_ok = all_ok && r.ok;
        if (c.inproc) {
          base_wall = r.rtf_wall;
          base_cpu = r.rtf_cpu;
        }
        c.wall.push_back(r.rtf_wall);
        c.cpu.push_back(r.rtf_cpu);
        c.ratio_wall.push_back(base_wall > 0 ? r.rtf_wall / base_wall : 0);
        c.ratio_cpu.push_back(base_cpu > 0 ? r.rtf_cpu / base_cpu : 0);
        std::printf(" %s %.1fx", c.name, r.rtf_wall);
        std::fflush(stdout);
      }
      std::printf("\n");
    }
    for (const Case& c : cs) {
      std::printf("  %-20s: real-time factor median %6.1fx wall (%.1f-%.1fx), %6.1fx cpu; / in-process: median %.2f wall"
                  " (%.2f-%.2f), %.2f cpu\n",
                  c.name, median(c.wall), *std::min_element(c.wall.begin(), c.wall.end()),
                  *std::max_element(c.wall.begin(), c.wall.end()), median(c.cpu), median(c.ratio_wall),
                  *std::min_element(c.ratio_wall.begin(), c.ratio_wall.end()),
                  *std::max_element(c.ratio_wall.begin(), c.ratio_wall.end()), median(c.ratio_cpu));
    }
    std::printf("  / in-process, median of the rounds: ring %.2f both spinning, %.2f no spin (target for the "
                "simulation link, sim:, >= 0.80: %s); socket %.2f blocking, %.2f both spinning; pty %.2f; load %s\n",
                median(cs[4].ratio_wall), median(cs[5].ratio_wall), median(cs[4].ratio_wall) >= 0.80 ? "met" : "NOT met",
                median(cs[2].ratio_wall), median(cs[3].ratio_wall), median(cs[1].ratio_wall), loadavg().c_str());
    if (!all_ok) {
      std::fprintf(stderr, "side by side: replies missing\n");
      return 1;
    }
  }
  {  // 5. rendering
    hostsim::ArmConfig c;
    c.urdf_path = model_path();
    hostsim::Arm arm;
    std::string err;
    arm.load(c, &err);
    arm.set_state({4.8, 1.3, 2.6, 4.2, -1.7, 2.9}, {});
    hostsim::Renderer r;
    if (!r.init(640, 480, &err)) {
      std::fprintf(stderr, "%s\n", err.c_str());
      return 1;
    }
    const int n = 50;
    double render_ms = 0;
    for (int k = 0; k < n; ++k) render_ms += r.render(arm, {0, 1, 0, 1, 0, 2});
    const std::string png = tmp_path("bench.png");
    const auto t0 = Clock::now();
    for (int k = 0; k < 10; ++k) r.write_png(png, &err);
    const double png_ms = 1e3 * secs(t0, Clock::now()) / 10;
    std::remove(png.c_str());
    std::printf("render 640x480      : %8.2f ms per frame, PNG write %.2f ms\n", render_ms / n, png_ms);
  }
  return 0;
}
