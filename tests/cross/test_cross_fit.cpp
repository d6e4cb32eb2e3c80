// The whole core in one Cortex-M image, in the board's memory map: the link
// itself is the fit check (a region that overflows fails the build); here the
// image runs under qemu-system-arm (jc_runtime_init with the default
// configuration, the start-up against a silent bus to DISCOVERY_TIMEOUT, the
// stop, the three model builds), and its section sizes, sizeof(jc_runtime)
// at the tree's recorder depth and the stack's high-water mark are printed
// and checked against the board's real memory.
#include <gtest/gtest.h>

#include "run_lines.hpp"

#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

using cross::Output;
using cross::run;

TEST(CrossFit, WholeCoreFitsTheBoardAndRuns)
{
  // Section sizes (size -A: name, size, address).
  const Output sz = run(std::string(JCF_SIZE) + " -A " + JCF_ELF);
  ASSERT_EQ(sz.rc, 0) << JCF_ELF;
  std::map<std::string, unsigned long> sec;
  for (const auto &l : sz.lines) {
    std::istringstream in(l);
    std::string name;
    unsigned long size = 0, addr = 0;
    if (in >> name >> size >> addr) sec[name] = size;
  }
  const unsigned long flash = sec[".isr_vector"] + sec[".text"] + sec[".ARM.exidx"] + sec[".init_array"] +
                              sec[".data"];
  const unsigned long sram = sec[".data"] + sec[".bss"];
  const unsigned long ccm = sec[".stack"] + sec[".ccm_bss"];
  std::printf("%s: flash %lu of %lu, RAM %lu of %lu, CCM/stack %lu of %lu (text %lu data %lu bss %lu)\n",
              JCF_MACHINE, flash, (unsigned long)JCF_FLASH, sram, (unsigned long)JCF_RAM, ccm,
              (unsigned long)JCF_CCM, sec[".text"], sec[".data"], sec[".bss"]);
  EXPECT_GT(sec[".text"], 100000u) << "the whole core is linked";
  EXPECT_LE(flash, (unsigned long)JCF_FLASH);
  EXPECT_LE(sram, (unsigned long)JCF_RAM);
  EXPECT_LE(ccm, (unsigned long)JCF_CCM);

  const Output arm = run(std::string("timeout 120 ") + JCF_QEMU + " -M " + JCF_MACHINE +
                         " -nographic -monitor none -serial none"
                         " -semihosting-config enable=on,target=native -kernel " + JCF_ELF);
  std::string all;
  for (const auto &l : arm.lines) all += l + "\n";
  std::printf("%s", all.c_str());
  ASSERT_EQ(arm.rc, 0) << all;
  ASSERT_FALSE(arm.lines.empty());
  EXPECT_EQ(arm.lines.back(), "fit ok (0 failures)") << all;
  unsigned rt = 0, len = 0, rec = 0, s_init = 0, s_rt = 0, s_golden = 0, s_size = 0;
  bool got_size = false, got_stack = false;
  for (const auto &l : arm.lines) {
    if (std::sscanf(l.c_str(), "fit sizeof_jc_runtime %u recorder_len %u sizeof_jc_cycle_record %u", &rt, &len,
                    &rec) == 3)
      got_size = true;
    if (std::sscanf(l.c_str(), "fit stack_high_water runtime_init %u runtime %u golden %u of %u", &s_init, &s_rt,
                    &s_golden, &s_size) == 4)
      got_stack = true;
  }
  ASSERT_TRUE(got_size) << all;
  ASSERT_TRUE(got_stack) << all;
  EXPECT_EQ(len, (unsigned)JCF_RECORDER_LEN) << "the tree's JACO_RECORDER_LEN reached the image";
  // The recorder is most of the runtime: depth x record plus the rest.
  EXPECT_GT(rt, len * rec);
  EXPECT_LT(rt, len * rec + 32768u);
  EXPECT_LE((unsigned long)rt, sec[".bss"]) << "the runtime is in .bss";
  // The stack was painted and the deepest path left room to spare.
  EXPECT_GT(s_rt, 256u);
  EXPECT_LT(s_golden, s_size - 1024u);
}

}  // namespace
