// hostsim faults: the --fault specifications and their state during a run.
//
// A fault becomes active at its time t and stays active. Joint faults act on the actuator
// (stuck, overheat) or on what the bus carries for it (silent, nan, late); link faults act on
// the reply bytes (drop, corrupt), drawn from one seeded generator so a run repeats exactly.
// Lying-actuator faults change what one joint's reply burst says while the joint itself is
// sound: a repeated reply (dup), the previous burst re-sent byte for byte (stale), another
// joint's source address (wrongsrc), a reported position offset (jump) or an offset that grows
// every burst (creep); their velocity words stay the truth, so only cross-checks can see them.
// The command line and the effects are described in docs/hostsim.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hostsim/actuator.hpp"
#include "hostsim/rng.hpp"

namespace hostsim {

/// One --fault SPEC. Joints are numbered 1..6 (address 0x0F + joint) on the command line and
/// stored 0-based here; -1 = every joint.
struct FaultSpec {
  enum Kind { kDrop, kCorrupt, kLate, kSilent, kNan, kOverheat, kStuck, kDup, kStale, kWrongSrc, kJump, kCreep, kLose204 } kind =
      kDrop;
  int joint = -1;
  double rate = 0;        ///< drop: per reply message; corrupt: per reply byte; dup: per burst
  double t_s = 0;         ///< activation time (simulated seconds)
  double us = 0;          ///< late: extra reply latency
  std::string field;      ///< nan: position | velocity | torque | current
  double temp_C = 80;     ///< overheat: frame temperature forced at t
  bool differ = false;    ///< dup: the second copy reports other values (position + kDupDifferDeg)
  int n = 0;              ///< stale: bursts re-sent (0: every burst from t on); lose204: answers lost (0: all)
  int as = -1;            ///< wrongsrc: the joint (0-based) whose source address the replies carry
  double deg = 0;         ///< jump: reported position offset, deg
  double deg_per_cycle = 0;  ///< creep: growth of the reported position offset per burst, deg
};

/// dup with differ=1: the second copy's position word is this much above the first's (deg).
constexpr float kDupDifferDeg = 2.0f;

/// Parses "kind:key=value,key=value". false and a message on error.
bool parse_fault(const std::string& spec, FaultSpec* out, std::string* err);

/// Bits of Truth::faults (jaco.sim_truth_t), per joint.
enum FaultBit : uint32_t {
  kFaultSilent = 1,
  kFaultNan = 2,
  kFaultStuck = 4,
  kFaultOverheat = 8,
  kFaultLate = 16,
  kFaultDup = 32,
  kFaultStale = 64,
  kFaultWrongSrc = 128,
  kFaultJump = 256,
  kFaultCreep = 512,
};

/// The faults of one run: which are active, what they do to each joint and to the replies.
class Faults {
 public:
  /// The specifications of the run and the seed of the reply-fault generator.
  void init(const std::vector<FaultSpec>& specs, uint64_t seed);
  /// Activates the faults due at t_s (simulated seconds); stuck and overheat act on the
  /// actuators once, when they activate.
  void update(double t_s, std::array<Actuator, 6>* act);

  /// FaultBit set of joint 0..5.
  uint32_t bits(size_t joint) const { return bits_[joint]; }
  /// The joint neither hears nor answers.
  bool silent(size_t joint) const { return (bits_[joint] & kFaultSilent) != 0; }
  /// Extra reply latency (us) of actuator index 0..8 (joints, then fingers).
  double late_us(size_t actuator) const { return late_us_[actuator]; }
  /// Once per reply burst of a joint: a nan fault makes its field of the reading NaN; jump and
  /// creep offset the reported position (creep grows by its rate at every call, i.e. every
  /// burst, which is every cycle of a client that commands each joint once a cycle).
  void spoil_reading(size_t joint, ActReading* r);
  /// The burst faults (stale, wrongsrc, dup) act on encoded messages, so Dispatch applies
  /// them (Dispatch::alter_burst): the run's specifications, whether spec i is active, its
  /// count of bursts acted on, and one draw of the reply-fault generator.
  const std::vector<FaultSpec>& specs() const { return specs_; }
  bool active(size_t i) const { return on_[i]; }
  /// Spec i is active, of this kind and on this one joint (0-based).
  bool acts_on(size_t i, FaultSpec::Kind kind, size_t joint) const {
    return on_[i] && specs_[i].kind == kind && specs_[i].joint == static_cast<int>(joint);
  }
  uint64_t bursts(size_t i) const { return bursts_[i]; }
  void count_burst(size_t i) { ++bursts_[i]; }
  bool draw(double rate) { return rng_.uniform() < rate; }

  /// Largest active rate of a reply fault (kDrop or kCorrupt) for a joint (-1: a finger,
  /// reached only by the all-joint faults). 0 when none is active.
  double reply_rate(FaultSpec::Kind kind, int joint) const;
  /// One draw per reply message: true if it is lost.
  bool drop_reply(double rate) { return rng_.uniform() < rate; }
  /// One draw per byte: flips one random bit with probability rate. Returns the bytes hit.
  uint64_t corrupt(double rate, uint8_t* bytes, size_t n);

 private:
  std::vector<FaultSpec> specs_;
  std::vector<bool> on_;
  std::array<uint32_t, 6> bits_{};
  std::array<std::string, 6> nan_field_;
  std::array<double, 9> late_us_{};
  std::vector<uint64_t> bursts_;  // creep / stale: bursts acted on since activation
  Rng rng_{1};
};

}  // namespace hostsim
