// Bit-exactness across x86-64 and Cortex-M: the self-test ELF runs under qemu-system-arm with
// semihosting and prints the golden set (fixed, float32 and double builds as hex words); the
// host build prints the same set; every line must be identical. Also prints the ELF's
// .text/.data/.bss sizes.
#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Output {
  std::vector<std::string> lines;
  int rc = -1;
};

Output run(const std::string& cmd) {
  Output r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::string cur;
  char buf[8192];
  while (fgets(buf, sizeof buf, p) != nullptr) {
    cur += buf;
    if (!cur.empty() && cur.back() == '\n') {
      cur.pop_back();
      r.lines.push_back(cur);
      cur.clear();
    }
  }
  if (!cur.empty()) r.lines.push_back(cur);
  r.rc = pclose(p);
  return r;
}

TEST(CrossModelGolden, QemuOutputIsBitIdenticalToHost) {
  const Output size = run(std::string(JCM_SIZE) + " " + JCM_ELF);
  for (const auto& l : size.lines) std::printf("%s\n", l.c_str());
  ASSERT_EQ(size.rc, 0) << "size failed on " << JCM_ELF;
  // The model libraries alone (totals over their objects).
  std::istringstream libs(JCM_LIBS);
  std::string lib;
  while (libs >> lib) {
    const Output sz = run(std::string(JCM_SIZE) + " -t " + lib);
    ASSERT_EQ(sz.rc, 0) << lib;
    for (const auto& l : sz.lines)
      if (l.find("TOTALS") != std::string::npos) std::printf("%s  %s\n", l.c_str(), lib.c_str());
  }

  const Output host = run(JCM_HOST);
  ASSERT_EQ(host.rc, 0);
  const Output arm = run(std::string("timeout 120 ") + JCM_QEMU + " -M " + JCM_MACHINE +
                      " -nographic -monitor none -serial none"
                      " -semihosting-config enable=on,target=native -kernel " + JCM_ELF);
  ASSERT_EQ(arm.rc, 0) << "qemu run failed (exit code or crash), " << arm.lines.size() << " lines";
  ASSERT_GT(host.lines.size(), 100u);
  ASSERT_EQ(host.lines.back().rfind("end ", 0), 0u);
  ASSERT_EQ(arm.lines.size(), host.lines.size());
  int mismatches[3] = {0, 0, 0};
  for (size_t i = 0; i < host.lines.size(); ++i) {
    if (arm.lines[i] == host.lines[i]) continue;
    const char b = host.lines[i][0];
    ++mismatches[b == 'x' ? 0 : b == 'f' ? 1 : 2];
    ADD_FAILURE() << "line " << i + 1 << " differs\n host: " << host.lines[i].substr(0, 200)
                  << "\n  arm: " << arm.lines[i].substr(0, 200);
  }
  std::printf("%zu golden lines compared (%s); mismatches fixed %d, float %d, double %d\n",
              host.lines.size(), JCM_MACHINE, mismatches[0], mismatches[1], mismatches[2]);
}

}  // namespace
