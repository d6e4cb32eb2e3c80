// The MCU's compiled-in configuration (jaco-fw-config-gen, the main job's
// scenario on hostsim) converted by fw_options_to_core and validated by
// jc_runtime_init on the Cortex-M under qemu: every converted jc_config field
// must have the bits the host's conversion gives, and the runtime must accept it.
#include <gtest/gtest.h>

#include "run_lines.hpp"

#include <cstdio>
#include <string>
#include <vector>

namespace {

using cross::Output;
using cross::run;

TEST(CrossConfig, McuConvertsTheBuiltinConfigurationAsTheHostDoes)
{
  const Output host = run(JCC_HOST);
  ASSERT_EQ(host.rc, 0);
  const Output arm = run(std::string("timeout 60 ") + JCC_QEMU + " -M " + JCC_MACHINE +
                         " -nographic -monitor none -serial none"
                         " -semihosting-config enable=on,target=native -kernel " + JCC_ELF);
  ASSERT_EQ(arm.rc, 0) << "qemu run failed, " << arm.lines.size() << " lines";
  ASSERT_GT(host.lines.size(), 200u);
  EXPECT_EQ(host.lines.front(), "runtime OK -");
  EXPECT_EQ(host.lines.back(), "end");
  ASSERT_EQ(arm.lines.size(), host.lines.size());
  int mismatches = 0;
  for (size_t i = 0; i < host.lines.size(); ++i) {
    if (arm.lines[i] == host.lines[i]) continue;
    ++mismatches;
    ADD_FAILURE() << "line " << i + 1 << "\n host: " << host.lines[i] << "\n  arm: " << arm.lines[i];
  }
  std::printf("%zu lines compared (%s), %d differ\n", host.lines.size(), JCC_MACHINE, mismatches);
}

}  // namespace
