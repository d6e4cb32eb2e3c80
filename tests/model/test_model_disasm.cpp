// The fixed build is integer only: its disassembly holds no FPU/SIMD-float instruction and
// its symbol table references no float helper or libm function. Runs objdump and nm on the
// static library (host build here; the Cortex-M4 library in tests/cross).
#include <gtest/gtest.h>

#include <cstdio>
#include <regex>
#include <string>
#include <vector>

#ifndef JCM_ARCH
#error "JCM_ARCH, JCM_OBJDUMP, JCM_NM and JCM_LIB come from CMake"
#endif

namespace {

std::vector<std::string> run(const std::string& cmd) {
  std::vector<std::string> lines;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return lines;
  char buf[4096];
  while (fgets(buf, sizeof buf, p) != nullptr) lines.emplace_back(buf);
  const int rc = pclose(p);
  if (rc != 0) lines.emplace_back("#command failed: " + cmd);
  return lines;
}

bool is_arm() { return std::string(JCM_ARCH) == "arm"; }

// A disassembly line is "  addr:\tmnemonic\toperands". Flagged:
//   x86-64: x87 (f...), SSE/AVX float ops (...ss/sd/ps/pd), conversions (cvt...), VEX (v...),
//           MXCSR access, or any xmm/ymm/zmm operand;
//   ARM:    any VFP/NEON mnemonic (v...: every access to s/d registers is one; operands are
//           not scanned because branch targets print as bare hex such as "d20").
bool is_float_insn(const std::string& line) {
  static const std::regex x86_mn(R"(^(f[a-z0-9]*|[a-z]+(ss|sd|ps|pd)|cvt[a-z0-9]*|v[a-z0-9]+|ldmxcsr|stmxcsr)$)");
  static const std::regex x86_op(R"(%[xyz]mm)");
  static const std::regex arm_mn(R"(^(v[a-z0-9.]+|fmxr|fmrx)$)");
  const size_t t1 = line.find(":\t");
  if (t1 == std::string::npos) return false;
  std::string rest = line.substr(t1 + 2);
  const size_t t2 = rest.find_first_of(" \t");
  std::string mn = rest.substr(0, t2), ops = t2 == std::string::npos ? "" : rest.substr(t2 + 1);
  while (!mn.empty() && (mn.back() == ' ' || mn.back() == '\n')) mn.pop_back();
  // drop comments and symbol names: "; 0x..." "@ ..." "# ..." "<sym+0x10>"
  for (const char* c : {";", "@", "#", "<"}) {
    const size_t k = ops.find(c);
    if (k != std::string::npos && !(is_arm() && *c == '#')) ops = ops.substr(0, k);
  }
  if (is_arm()) return std::regex_search(mn, arm_mn);
  return std::regex_search(mn, x86_mn) || std::regex_search(ops, x86_op);
}

// Returns (instructions, float instructions) of a library's disassembly.
std::pair<int, int> scan(const char* lib, bool report) {
  const auto lines = run(std::string(JCM_OBJDUMP) + " -d --no-show-raw-insn " + lib);
  EXPECT_GT(lines.size(), 100u) << "objdump gave no disassembly of " << lib;
  if (!lines.empty()) {
    EXPECT_NE(lines.back().rfind("#command failed", 0), 0u) << lines.back();
  }
  int insns = 0, bad = 0;
  for (const auto& l : lines) {
    if (l.size() < 3 || l.find(":\t") == std::string::npos) continue;
    ++insns;
    if (is_float_insn(l)) {
      ++bad;
      if (report && bad <= 20) ADD_FAILURE() << "float instruction: " << l;
    }
  }
  return {insns, bad};
}

TEST(ModelFixedIntegerOnly, NoFloatInstructions) {
  const auto [insns, bad] = scan(JCM_LIB, true);
  EXPECT_EQ(bad, 0);
  EXPECT_GT(insns, 500);
  std::printf("%d instructions checked in %s, %d float\n", insns, JCM_LIB, bad);
}

// The detector itself: the float build of the same source must trip it.
TEST(ModelFixedIntegerOnly, DetectorFindsFloatBuild) {
  const auto [insns, bad] = scan(JCM_LIB_FLOAT, false);
  EXPECT_GT(insns, 500);
  EXPECT_GT(bad, 100);
  std::printf("float library: %d of %d instructions flagged\n", bad, insns);
}

TEST(ModelFixedIntegerOnly, NoFloatOrLibmSymbols) {
  const auto lines = run(std::string(JCM_NM) + " -u " + JCM_LIB);
  ASSERT_NE(!lines.empty() ? lines.back().rfind("#command failed", 0) : 1u, 0u);
  // libgcc soft-float helpers (__aeabi_f*/d*, __addsf3, __floatsidf, ...), libm names, and
  // the heap (the core never allocates).
  const std::regex bad(
      R"(\b(__aeabi_[fd][a-z0-9]*|__aeabi_[ilu]2[fd]|__[a-z]+[sdtx]f[0-9]|__float[a-z]*|__fix[a-z]*|)"
      R"((sin|cos|tan|asin|acos|atan|atan2|sqrt|exp|log|pow|floor|ceil|fabs|fmod|round|lround|hypot)[fl]?|)"
      R"(malloc|calloc|realloc|free)\b)");
  int undefined = 0;
  for (const auto& l : lines) {
    if (l.find(" U ") == std::string::npos) continue;
    ++undefined;
    EXPECT_FALSE(std::regex_search(l, bad)) << "float/libm reference: " << l;
  }
  std::printf("%d undefined references checked\n", undefined);
}

}  // namespace
