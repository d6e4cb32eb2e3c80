// The Cortex-M port under qemu-system-arm: the self-test ELF checks its clock
// (never back, absolute waits) and the refusals of its other services, and
// reports how long its 1 s wait took by QEMU's own clock
// (semihosting); here that must agree with the port's clock, and the whole run
// must take about as long on the host's clock (QEMU's virtual clock follows
// the host's without -icount): a timer rate other than the board's fails.
#include <gtest/gtest.h>

#include "run_lines.hpp"

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using cross::Output;
using cross::run;

TEST(CrossPort, ClockAdvancesAtTheProcessorRate)
{
  const auto t0 = std::chrono::steady_clock::now();
  const Output arm = run(std::string("timeout 60 ") + JCP_QEMU + " -M " + JCP_MACHINE +
                         " -nographic -monitor none -serial none"
                         " -semihosting-config enable=on,target=native -kernel " + JCP_ELF);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string all;
  for (const auto &l : arm.lines) all += l + "\n";
  std::printf("%s(%s, %.3f s wall)\n", all.c_str(), JCP_MACHINE, wall_s);
  ASSERT_EQ(arm.rc, 0) << all;
  ASSERT_FALSE(arm.lines.empty());
  EXPECT_EQ(arm.lines.back().rfind("port ok (0 failures)", 0), 0u) << all;
  long long waited_ns = -1, qemu_ns = -1;
  unsigned long backwards = 1, steps = 0;
  bool found = false;
  for (const auto &l : arm.lines)
    if (std::sscanf(l.c_str(), "port clock waited_ns %lld qemu_ns %lld backwards %lu steps %lu", &waited_ns,
                    &qemu_ns, &backwards, &steps) == 4)
      found = true;
  ASSERT_TRUE(found) << all;
  EXPECT_EQ(backwards, 0u);
  EXPECT_GT(steps, 1000u);
  // The ELF waited 1 s by its own clock (a spin: it ends within a few reads,
  // unless the host stalls QEMU); QEMU's clock saw the same within 1 %.
  EXPECT_GE(waited_ns, 1000000000LL);
  EXPECT_LT(waited_ns, 3000000000LL);
  EXPECT_NEAR((double)qemu_ns, (double)waited_ns, 0.01 * (double)waited_ns);
  // Plus 50 ms of reads and QEMU's start-up; a timer at 1 MHz instead of 25
  // would take 25 s.
  EXPECT_GE(wall_s, 0.9) << "the port's clock runs faster than the host's";
  EXPECT_LT(wall_s, 6.0) << "the port's clock runs slower than the host's";
}

}  // namespace
