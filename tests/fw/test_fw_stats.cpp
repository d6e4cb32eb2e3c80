// jaco-fw statistics: histogram quantiles (fine and coarse bins, overflow)
// and the per-joint tracking error over RUNNING cycles.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

extern "C" {
#include "fw_stats.h"
}

namespace {

TEST(FwStats, QuantilesAreUpperBinEdgesCappedByTheMax)
{
  auto h = std::make_unique<fw_hist>();
  fw_hist_reset(h.get());
  EXPECT_EQ(fw_hist_quantile_ns(h.get(), 0.5), 0);
  for (int i = 0; i < 1000; i++) fw_hist_add(h.get(), 2000000 + i * 10);  // 2000.00 .. 2009.99 us
  EXPECT_EQ(h->n, 1000u);
  EXPECT_EQ(fw_hist_quantile_ns(h.get(), 0.5), 2005000);   // rank 500: 2004.99 us -> bin edge 2005 us
  EXPECT_EQ(fw_hist_quantile_ns(h.get(), 1.0), 2009990);   // capped by the max
  fw_hist_add(h.get(), 55500000);                          // 55.5 ms: a coarse bin
  EXPECT_EQ(fw_hist_quantile_ns(h.get(), 1.0), 55500000);
  for (int i = 0; i < 20; i++) fw_hist_add(h.get(), 30200000);  // 30.2 ms x 20
  // rank ceil(0.99 * 1021) = 1011 lies in the 30-31 ms bin: its upper edge.
  EXPECT_EQ(fw_hist_quantile_ns(h.get(), 0.99), 31000000);
  fw_hist_add(h.get(), 5000000000LL);                      // 5 s: overflow
  EXPECT_EQ(h->overflow, 1u);
  EXPECT_EQ(h->max_ns, 5000000000LL);
  EXPECT_EQ(fw_hist_quantile_ns(h.get(), 1.0), 5000000000LL);
  fw_hist_add(h.get(), -5);  // clock went backwards: counted as 0
  EXPECT_EQ(h->min_ns, 0);
}

TEST(FwStats, TrackingErrorCountsRunningCyclesOnly)
{
  auto s = std::make_unique<fw_stats>();
  fw_stats_reset(s.get());
  jc_cycle_record r{};
  r.state = JC_STATE_TORQUE_ENTRY;
  r.q_ref_rad[0] = 1.0;  // a huge error outside RUNNING must not count
  fw_stats_add_record(s.get(), &r);
  const double deg = M_PI / 180.0;
  for (int k = 0; k < 4; k++) {
    jc_cycle_record x{};
    x.state = JC_STATE_RUNNING;
    x.period_ns = 2000000;
    x.q_ref_rad[2] = (k % 2 ? 1.0 : -1.0) * deg;  // +-1 deg on joint 3
    x.q_ref_rad[5] = (k == 3 ? 2.0 : 0.0) * deg;  // one 2 deg sample on joint 6
    x.tau_cmd_Nm[1] = -3.5;
    fw_stats_add_record(s.get(), &x);
  }
  EXPECT_EQ(s->cycles_total, 5u);
  EXPECT_EQ(s->cycles_running, 4u);
  EXPECT_NEAR(std::sqrt(s->err_sq_sum_deg2[2] / 4), 1.0, 1e-12);
  EXPECT_NEAR(s->err_max_deg[2], 1.0, 1e-12);
  EXPECT_NEAR(std::sqrt(s->err_sq_sum_deg2[5] / 4), 1.0, 1e-12);  // sqrt(4/4)
  EXPECT_NEAR(s->err_max_deg[5], 2.0, 1e-12);
  EXPECT_EQ(s->err_max_deg[0], 0.0);
  EXPECT_DOUBLE_EQ(s->tau_abs_max_Nm[1], 3.5);
  EXPECT_EQ(s->period.n, 4u);
}

}  // namespace
