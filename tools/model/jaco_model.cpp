// jaco-model: reads JSON lines {"q":[6],"qd":[6],"qdd":[6]} and answers each with one JSON line
// holding T (base to flange, 4x4 row-major), J (6x6 row-major, rows vx vy vz wx wy wz, angular
// part in the base frame), M (6x6 row-major), g, c (C(q,qd) qd) and tau (inverse dynamics).
// Output line N always answers input line N (a bad line gets an error object), so a script can
// zip the two files.
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "jaco/model.h"

namespace {

using nlohmann::json;

const char* kUsage =
    "usage: jaco-model [--scalar double|float|fixed] [--payload KG] [--payload-com X,Y,Z]\n"
    "                  [--help] < states.jsonl\n"
    "\n"
    "Reads one JSON object per line: {\"q\":[6], \"qd\":[6], \"qdd\":[6]} (qd, qdd default to 0).\n"
    "Angles are DH radians (thesis Table 3.3); with \"angles\":\"robot\" q is in robot degrees\n"
    "(actuator readings, any unwrapped value) and qd/qdd in robot deg/s and deg/s^2, converted\n"
    "with Table 3.4. Writes one JSON object per line:\n"
    "  T   base to flange, 4x4 row-major (m)\n"
    "  J   geometric Jacobian 6x6 row-major, rows vx vy vz wx wy wz, angular part in the base frame\n"
    "  M   mass matrix 6x6 row-major (kg m^2)\n"
    "  g   gravity torque (Nm)     c   Coriolis/centrifugal torque C(q,qd) qd (Nm)\n"
    "  tau inverse dynamics M qdd + c + g (Nm)\n"
    "Options:\n"
    "  --scalar S        model build: double (default), float (float32), fixed (Q11.20)\n"
    "  --payload KG      point-mass payload at the flange, 0 .. 2.6 kg (default 0)\n"
    "  --payload-com X,Y,Z  payload COM in the flange frame, m (default 0,0,0)\n"
    "Every input line gets one output line, in order: a bad line is answered with\n"
    "  {\"line\":N,\"error\":\"...\"}   (N counts input lines from 1; also on stderr)\n"
    "and a blank input line with a blank output line.\n"
    "Exit: 0 every line answered with a result, 1 at least one line answered with an error\n"
    "(or stdin unreadable), 2 bad arguments (nothing read), 3 stdout could not be written\n"
    "(e.g. a full disk).\n";

struct Out {
  double T[16], J[36], M[36], g[6], c[6], tau[6];
};

// One scalar build behind a common face.
struct Backend {
  virtual ~Backend() = default;
  virtual jcm_status_t init(const jcm_payload_t* pl) = 0;
  virtual void robot_to_dh(const double deg[6], double q[6]) = 0;
  // Returns false when the fixed build saturated (input outside its range).
  virtual bool eval(const double q[6], const double qd[6], const double qdd[6], Out* o) = 0;
};

#define JCM_BACKEND(S)                                                                  \
  struct Backend_##S final : Backend {                                                  \
    jcm_##S##_model_t m{};                                                              \
    jcm_##S##_data_t d{};                                                               \
    jcm_status_t init(const jcm_payload_t* pl) override {                               \
      jcm_##S##_data_reset(&d);                                                         \
      return jcm_##S##_dbl_init(&m, pl);                                                \
    }                                                                                   \
    void robot_to_dh(const double deg[6], double q[6]) override {                       \
      jcm_##S##_dbl_robot_deg_to_dh_rad(&d, deg, q);                                    \
    }                                                                                   \
    bool eval(const double q[6], const double qd[6], const double qdd[6], Out* o) override { \
      const uint32_t n0 = d.n_saturations;                                              \
      jcm_##S##_dbl_fk(&m, &d, q, o->T);                                                \
      jcm_##S##_dbl_jacobian(&m, &d, q, JCM_FRAME_BASE, o->J);                          \
      jcm_##S##_dbl_mass_matrix(&m, &d, q, o->M);                                       \
      jcm_##S##_dbl_gravity(&m, &d, q, o->g);                                           \
      jcm_##S##_dbl_coriolis(&m, &d, q, qd, o->c);                                      \
      jcm_##S##_dbl_rnea(&m, &d, q, qd, qdd, o->tau);                                   \
      return d.n_saturations == n0;                                                     \
    }                                                                                   \
  };
JCM_BACKEND(d)
JCM_BACKEND(f)
JCM_BACKEND(x)
#undef JCM_BACKEND

bool parse_double(const char* s, double* v) {
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(s, &end);
  return errno == 0 && end != s && *end == '\0';
}

bool parse_vec3(const char* s, double v[3]) {
  std::string t(s);
  size_t a = t.find(','), b = a == std::string::npos ? a : t.find(',', a + 1);
  if (a == std::string::npos || b == std::string::npos) return false;
  return parse_double(t.substr(0, a).c_str(), &v[0]) && parse_double(t.substr(a + 1, b - a - 1).c_str(), &v[1]) &&
         parse_double(t.substr(b + 1).c_str(), &v[2]);
}

// Reads key as 6 finite numbers; absent -> zeros if optional.
bool read6(const json& j, const char* key, bool required, double v[6], std::string* err) {
  if (!j.contains(key)) {
    if (required) {
      *err = std::string("missing \"") + key + "\"";
      return false;
    }
    for (int i = 0; i < 6; ++i) v[i] = 0.0;
    return true;
  }
  const json& a = j.at(key);
  if (!a.is_array() || a.size() != 6) {
    *err = std::string("\"") + key + "\" must be an array of 6 numbers";
    return false;
  }
  for (int i = 0; i < 6; ++i) {
    if (!a[i].is_number()) {
      *err = std::string("\"") + key + "\"[" + std::to_string(i) + "] is not a number";
      return false;
    }
    v[i] = a[i].get<double>();
    if (!std::isfinite(v[i])) {
      *err = std::string("\"") + key + "\"[" + std::to_string(i) + "] is not finite";
      return false;
    }
  }
  return true;
}

// The error object of a bad line: the same JSON-lines stream as the answers.
void put_error(std::string& s, long lineno, const std::string& err) {
  s = "{\"line\":" + std::to_string(lineno) + ",\"error\":" + json(err).dump() + "}\n";
}

// stdout failed (ENOSPC, EIO, a closed pipe with SIGPIPE ignored): the answers are lost.
int write_failed() {
  std::fprintf(stderr, "jaco-model: cannot write stdout: %s\n", errno != 0 ? std::strerror(errno) : "write error");
  return 3;
}

void put(std::string& s, const char* key, const double* v, int n) {
  char buf[40];
  s += '"';
  s += key;
  s += "\":[";
  for (int i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%s%.17g", i ? "," : "", v[i]);
    s += buf;
  }
  s += ']';
}

}  // namespace

int main(int argc, char** argv) {
  std::string scalar = "double";
  jcm_payload_t pl{0.0, {0.0, 0.0, 0.0}};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      if (std::fputs(kUsage, stdout) == EOF || std::fflush(stdout) != 0) return write_failed();
      return 0;
    } else if (a == "--scalar" && i + 1 < argc) {
      scalar = argv[++i];
      if (scalar != "double" && scalar != "float" && scalar != "fixed") {
        std::fprintf(stderr, "jaco-model: unknown scalar '%s' (double, float or fixed)\n", scalar.c_str());
        return 2;
      }
    } else if (a == "--payload" && i + 1 < argc) {
      if (!parse_double(argv[++i], &pl.mass_kg)) {
        std::fprintf(stderr, "jaco-model: --payload needs a number in kg, got '%s'\n", argv[i]);
        return 2;
      }
    } else if (a == "--payload-com" && i + 1 < argc) {
      if (!parse_vec3(argv[++i], pl.com_flange_m)) {
        std::fprintf(stderr, "jaco-model: --payload-com needs X,Y,Z in m, got '%s'\n", argv[i]);
        return 2;
      }
    } else {
      std::fprintf(stderr, "jaco-model: bad argument '%s'\n%s", a.c_str(), kUsage);
      return 2;
    }
  }
  std::unique_ptr<Backend> be;
  if (scalar == "double") be = std::make_unique<Backend_d>();
  else if (scalar == "float") be = std::make_unique<Backend_f>();
  else be = std::make_unique<Backend_x>();
  const jcm_status_t st = be->init(&pl);
  if (st != JCM_OK) {
    std::fprintf(stderr, "jaco-model: payload %.6g kg at (%.6g, %.6g, %.6g) m refused (0..%.1f kg, |COM| <= 0.5 m)\n",
                 pl.mass_kg, pl.com_flange_m[0], pl.com_flange_m[1], pl.com_flange_m[2], JCM_PAYLOAD_MAX_KG);
    return 2;
  }

  int bad = 0;
  long lineno = 0;
  std::string line, out;
  while (std::getline(std::cin, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos) {  // blank: keeps the lines aligned
      if (std::fputs("\n", stdout) == EOF) return write_failed();
      continue;
    }
    std::string err;
    double q[6], qd[6], qdd[6];
    json j = json::parse(line, nullptr, false);
    bool ok = !j.is_discarded() && j.is_object();
    if (!ok) err = "not a JSON object";
    bool robot = false;
    if (ok && j.contains("angles")) {
      const json& an = j.at("angles");
      if (an == "robot") robot = true;
      else if (an != "dh") {
        ok = false;
        err = "\"angles\" must be \"dh\" or \"robot\"";
      }
    }
    ok = ok && read6(j, "q", true, q, &err) && read6(j, "qd", false, qd, &err) && read6(j, "qdd", false, qdd, &err);
    if (ok && robot) {
      // Table 3.4: joint 1 turns the other way; the offsets do not touch rates.
      double deg[6];
      std::memcpy(deg, q, sizeof deg);
      be->robot_to_dh(deg, q);
      for (int i = 0; i < 6; ++i) {
        const double s = (i == 0 ? -1.0 : 1.0) * M_PI / 180.0;
        qd[i] *= s;
        qdd[i] *= s;
      }
    }
    Out o;
    if (ok && !be->eval(q, qd, qdd, &o)) {
      ok = false;
      err = "values outside the fixed-point range (see docs/fixed-point.md)";
    }
    if (!ok) {
      std::fprintf(stderr, "jaco-model: line %ld: %s\n", lineno, err.c_str());
      ++bad;
      put_error(out, lineno, err);
      if (std::fputs(out.c_str(), stdout) == EOF) return write_failed();
      continue;
    }
    out.clear();
    out += '{';
    put(out, "T", o.T, 16);
    out += ',';
    put(out, "J", o.J, 36);
    out += ',';
    put(out, "M", o.M, 36);
    out += ',';
    put(out, "g", o.g, 6);
    out += ',';
    put(out, "c", o.c, 6);
    out += ',';
    put(out, "tau", o.tau, 6);
    out += "}\n";
    if (std::fputs(out.c_str(), stdout) == EOF) return write_failed();
  }
  if (std::cin.bad()) {
    std::fprintf(stderr, "jaco-model: read error on stdin after line %ld\n", lineno);
    return 1;
  }
  // Buffered answers reach the file only here: a full device shows up at the flush or close.
  if (std::fflush(stdout) != 0 || std::ferror(stdout) || std::fclose(stdout) != 0) return write_failed();
  return bad == 0 ? 0 : 1;
}
