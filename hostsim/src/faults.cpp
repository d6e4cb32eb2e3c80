// hostsim faults: --fault parsing, activation and the effects on readings and reply bytes.
#include "hostsim/faults.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace hostsim {

namespace {

bool parse_double(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(s.c_str(), &end);
  return errno == 0 && end && *end == '\0' && std::isfinite(*v);
}

}  // namespace

bool parse_fault(const std::string& spec, FaultSpec* out, std::string* err) {
  auto bad = [&](const std::string& why) {
    if (err) *err = "bad --fault '" + spec + "': " + why;
    return false;
  };
  FaultSpec f;
  const size_t colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  if (kind == "drop") f.kind = FaultSpec::kDrop;
  else if (kind == "corrupt") f.kind = FaultSpec::kCorrupt;
  else if (kind == "late") f.kind = FaultSpec::kLate;
  else if (kind == "silent") f.kind = FaultSpec::kSilent;
  else if (kind == "nan") f.kind = FaultSpec::kNan;
  else if (kind == "overheat") f.kind = FaultSpec::kOverheat;
  else if (kind == "stuck") f.kind = FaultSpec::kStuck;
  else if (kind == "dup") f.kind = FaultSpec::kDup;
  else if (kind == "stale") f.kind = FaultSpec::kStale;
  else if (kind == "wrongsrc") f.kind = FaultSpec::kWrongSrc;
  else if (kind == "jump") f.kind = FaultSpec::kJump;
  else if (kind == "creep") f.kind = FaultSpec::kCreep;
  else if (kind == "lose204") f.kind = FaultSpec::kLose204;
  else return bad("unknown kind (drop, corrupt, late, silent, nan, overheat, stuck, dup, stale, wrongsrc, jump, creep, lose204)");
  bool have_rate = false, have_us = false, have_joint = false, have_as = false, have_deg = false, have_dpc = false;
  if (colon != std::string::npos) {
    std::stringstream ss(spec.substr(colon + 1));
    std::string kv;
    while (std::getline(ss, kv, ',')) {
      const size_t eq = kv.find('=');
      if (eq == std::string::npos) return bad("expected key=value, got '" + kv + "'");
      const std::string k = kv.substr(0, eq), v = kv.substr(eq + 1);
      double d = 0;
      if (k == "field") {
        if (f.kind == FaultSpec::kJump) {
          if (v != "position") return bad("jump: field is position");
        } else if (v != "position" && v != "velocity" && v != "torque" && v != "current") {
          return bad("field is position, velocity, torque or current");
        }
        f.field = v;
        continue;
      }
      if (!parse_double(v, &d)) return bad("value of " + k + " is not a number");
      if (k == "rate") {
        if (d < 0 || d > 1) return bad("rate must be in [0, 1]");
        f.rate = d;
        have_rate = true;
      } else if (k == "joint") {
        if (d != std::floor(d) || d < 1 || d > 6) return bad("joint must be 1..6");
        f.joint = static_cast<int>(d) - 1;
        have_joint = true;
      } else if (k == "t") {
        if (d < 0) return bad("t must be >= 0");
        f.t_s = d;
      } else if (k == "us") {
        if (d < 0 || d > 1e6) return bad("us must be in [0, 1e6]");
        f.us = d;
        have_us = true;
      } else if (k == "temp") {
        if (d < -40 || d > 200) return bad("temp must be in [-40, 200] C");
        f.temp_C = d;
      } else if (k == "differ" && f.kind == FaultSpec::kDup) {
        if (d != 0 && d != 1) return bad("differ is 0 or 1");
        f.differ = d == 1;
      } else if (k == "n" && f.kind == FaultSpec::kLose204) {
        if (d != std::floor(d) || d < 0 || d > 1e9) return bad("n must be an integer in [0, 1e9]");
        f.n = static_cast<int>(d);
      } else if (k == "n" && f.kind == FaultSpec::kStale) {
        if (d != std::floor(d) || d < 1 || d > 1e9) return bad("n must be an integer in [1, 1e9]");
        f.n = static_cast<int>(d);
      } else if (k == "as" && f.kind == FaultSpec::kWrongSrc) {
        if (d != std::floor(d) || d < 1 || d > 6) return bad("as must be 1..6");
        f.as = static_cast<int>(d) - 1;
        have_as = true;
      } else if (k == "deg" && f.kind == FaultSpec::kJump) {
        if (std::fabs(d) > 1e5) return bad("deg must be within +-1e5");
        f.deg = d;
        have_deg = true;
      } else if (k == "deg_per_cycle" && f.kind == FaultSpec::kCreep) {
        if (std::fabs(d) > 1e3) return bad("deg_per_cycle must be within +-1e3");
        f.deg_per_cycle = d;
        have_dpc = true;
      } else {
        return bad("unknown key '" + k + "'");
      }
    }
  }
  switch (f.kind) {
    case FaultSpec::kDrop:
    case FaultSpec::kCorrupt:
      if (!have_rate) return bad("needs rate=");
      break;
    case FaultSpec::kLate:
      if (!have_us) return bad("needs us=");
      break;
    case FaultSpec::kNan:
      if (!have_joint) return bad("needs joint=");
      if (f.field.empty()) f.field = "torque";
      break;
    case FaultSpec::kSilent:
    case FaultSpec::kOverheat:
    case FaultSpec::kStuck:
    case FaultSpec::kStale:
      if (!have_joint) return bad("needs joint=");
      break;
    case FaultSpec::kDup:
      if (!have_joint) return bad("needs joint=");
      if (!have_rate) f.rate = 1;
      break;
    case FaultSpec::kWrongSrc:
      if (!have_joint || !have_as) return bad("needs joint= and as=");
      if (f.as == f.joint) return bad("as must name another joint");
      break;
    case FaultSpec::kJump:
      if (!have_joint || !have_deg) return bad("needs joint= and deg=");
      f.field = "position";
      break;
    case FaultSpec::kCreep:
      if (!have_joint || !have_dpc) return bad("needs joint= and deg_per_cycle=");
      break;
    case FaultSpec::kLose204:
      if (!have_joint) return bad("needs joint=");
      if (f.n == 0 && spec.find("n=") == std::string::npos) f.n = 1;
      break;
  }
  *out = f;
  return true;
}

void Faults::init(const std::vector<FaultSpec>& specs, uint64_t seed) {
  specs_ = specs;
  on_.assign(specs.size(), false);
  bursts_.assign(specs.size(), 0);
  bits_ = {};
  late_us_ = {};
  rng_ = Rng(seed);
}

void Faults::update(double t_s, std::array<Actuator, 6>* act) {
  for (size_t i = 0; i < specs_.size(); ++i) {
    if (on_[i] || t_s < specs_[i].t_s) continue;
    on_[i] = true;
    const FaultSpec& f = specs_[i];
    for (int j = 0; j < 6; ++j) {
      if (f.joint >= 0 && f.joint != j) continue;
      const size_t ju = static_cast<size_t>(j);
      switch (f.kind) {
        case FaultSpec::kSilent: bits_[ju] |= kFaultSilent; break;
        case FaultSpec::kNan:
          bits_[ju] |= kFaultNan;
          nan_field_[ju] = f.field;
          break;
        case FaultSpec::kStuck:
          bits_[ju] |= kFaultStuck;
          (*act)[ju].set_stuck(true);
          break;
        case FaultSpec::kOverheat:
          bits_[ju] |= kFaultOverheat;
          (*act)[ju].force_overheat(f.temp_C);
          break;
        case FaultSpec::kLate:
          bits_[ju] |= kFaultLate;
          late_us_[ju] += f.us;
          break;
        case FaultSpec::kDup: bits_[ju] |= kFaultDup; break;
        case FaultSpec::kStale: bits_[ju] |= kFaultStale; break;
        case FaultSpec::kWrongSrc: bits_[ju] |= kFaultWrongSrc; break;
        case FaultSpec::kJump: bits_[ju] |= kFaultJump; break;
        case FaultSpec::kCreep: bits_[ju] |= kFaultCreep; break;
        default: break;
      }
    }
    // A late fault on every joint delays the fingers too.
    if (f.kind == FaultSpec::kLate && f.joint < 0)
      for (size_t k = 6; k < 9; ++k) late_us_[k] += f.us;
  }
}

void Faults::spoil_reading(size_t joint, ActReading* r) {
  // Jump and creep move the position word only: the velocity word keeps the true speed, as
  // an encoder that slipped or a corrupted offset would.
  for (size_t i = 0; i < specs_.size(); ++i) {
    const FaultSpec& f = specs_[i];
    if (!on_[i] || f.joint != static_cast<int>(joint)) continue;
    if (f.kind == FaultSpec::kJump) r->position_deg += f.deg;
    if (f.kind == FaultSpec::kCreep) r->position_deg += f.deg_per_cycle * static_cast<double>(++bursts_[i]);
  }
  if (!(bits_[joint] & kFaultNan)) return;
  const double nan = std::nan("");
  const std::string& f = nan_field_[joint];
  if (f == "position") r->position_deg = nan;
  if (f == "velocity") r->velocity_degps = nan;
  if (f == "torque") r->torque_Nm = nan;
  if (f == "current") r->current_A = nan;
}

double Faults::reply_rate(FaultSpec::Kind kind, int joint) const {
  double r = 0;
  for (size_t i = 0; i < specs_.size(); ++i)
    if (on_[i] && specs_[i].kind == kind && (specs_[i].joint < 0 || specs_[i].joint == joint))
      r = std::max(r, specs_[i].rate);
  return r;
}

uint64_t Faults::corrupt(double rate, uint8_t* bytes, size_t n) {
  uint64_t hit = 0;
  for (size_t k = 0; k < n; ++k) {
    if (rng_.uniform() < rate) {
      bytes[k] ^= static_cast<uint8_t>(1u << (rng_.next_u64() % 8));
      ++hit;
    }
  }
  return hit;
}

}  // namespace hostsim
