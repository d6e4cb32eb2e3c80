// Small helpers shared by the rs485_proto tests (hex vectors, RNG).
#pragma once

#include <cctype>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "rs485/rs485.h"

namespace rs_test {

// "14 00 00 10 ..." -> bytes. Whitespace anywhere; throws on bad input so a
// typo in a golden vector fails the test instead of passing silently.
inline std::vector<uint8_t> hex(const std::string &s) {
  std::vector<uint8_t> out;
  int hi = -1;
  for (char ch : s) {
    if (std::isspace(static_cast<unsigned char>(ch))) continue;
    int v;
    if (ch >= '0' && ch <= '9') v = ch - '0';
    else if (ch >= 'a' && ch <= 'f') v = ch - 'a' + 10;
    else if (ch >= 'A' && ch <= 'F') v = ch - 'A' + 10;
    else throw std::invalid_argument("bad hex digit in test vector");
    if (hi < 0) {
      hi = v;
    } else {
      out.push_back(static_cast<uint8_t>(hi * 16 + v));
      hi = -1;
    }
  }
  if (hi >= 0) throw std::invalid_argument("odd number of hex digits in test vector");
  return out;
}

inline std::string to_hex(const uint8_t *p, size_t n) {
  std::string s;
  char buf[4];
  for (size_t i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, i ? " %02x" : "%02x", p[i]);
    s += buf;
  }
  return s;
}

inline std::string msg_hex(const rs_msg_t &m) {
  uint8_t b[RS_MSG_SIZE];
  if (rs_msg_encode(&m, b, sizeof b) != RS_OK) return "<encode failed>";
  return to_hex(b, sizeof b);
}

// Canonical lower-case spacing of a hand-written vector, for EXPECT_EQ.
inline std::string norm(const std::string &s) {
  auto v = hex(s);
  return to_hex(v.data(), v.size());
}

inline rs_msg_t msg_from_hex(const std::string &s) {
  auto v = hex(s);
  if (v.size() != RS_MSG_SIZE) throw std::invalid_argument("test vector is not 20 bytes");
  rs_msg_t m;
  if (rs_msg_decode(v.data(), v.size(), &m) != RS_OK) throw std::runtime_error("decode failed");
  return m;
}

// xorshift64*: deterministic, seeded, identical on every platform.
struct Rng {
  uint64_t s;
  explicit Rng(uint64_t seed) : s(seed ? seed : 0x9E3779B97F4A7C15ull) {}
  uint64_t next() {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    return s * 0x2545F4914F6CDD1Dull;
  }
  uint32_t below(uint32_t n) { return static_cast<uint32_t>(next() % n); }
  uint8_t byte() { return static_cast<uint8_t>(next() >> 56); }
};

}  // namespace rs_test
