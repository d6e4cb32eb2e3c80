// The cross tests' way to run a command (qemu, a host program, binutils): its
// standard output as lines, and its status as pclose gives it.
#ifndef JACO_TESTS_CROSS_RUN_LINES_HPP
#define JACO_TESTS_CROSS_RUN_LINES_HPP

#include <cstdio>
#include <string>
#include <vector>

namespace cross {

struct Output {
  std::vector<std::string> lines;
  int rc = -1;
};

inline Output run(const std::string &cmd)
{
  Output r;
  FILE *p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[1024];
  while (fgets(buf, sizeof buf, p) != nullptr) {
    std::string l(buf);
    if (!l.empty() && l.back() == '\n') l.pop_back();
    r.lines.push_back(l);
  }
  r.rc = pclose(p);
  return r;
}

}  // namespace cross
#endif
