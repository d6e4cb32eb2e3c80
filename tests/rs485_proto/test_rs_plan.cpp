// rs_plan: the cycle plan and its bus budget, against hand arithmetic.
#include <gtest/gtest.h>

#include "rs_test_util.h"

namespace {
rs_budget_params_t params(uint32_t baud) {
  rs_budget_params_t p;
  rs_budget_params_default(&p);
  p.baud = baud;
  return p;
}
}  // namespace

TEST(RsPlan, TorquePlanThreeReplies) {
  rs_plan_t plan;
  ASSERT_EQ(rs_plan_torque(&plan, 3), RS_OK);
  ASSERT_EQ(plan.n_entries, 6u);
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(plan.entry[i].addr, 0x10 + i);
    EXPECT_EQ(plan.entry[i].cmd, 0x14);
    ASSERT_EQ(plan.entry[i].n_replies, 3);
    EXPECT_EQ(plan.entry[i].reply_cmd[0], 0x15);
    EXPECT_EQ(plan.entry[i].reply_cmd[1], 0x16);
    EXPECT_EQ(plan.entry[i].reply_cmd[2], 0x17);
  }
  EXPECT_EQ(rs_plan_msg_count(&plan), 24u);
  EXPECT_EQ(rs_plan_find(&plan, 0x13), 3);
  EXPECT_EQ(rs_plan_find(&plan, 0x16), -1);
  unsigned slot = 9;
  EXPECT_TRUE(rs_plan_expects(&plan, 0x12, 0x17, &slot));
  EXPECT_EQ(slot, 2u);
  EXPECT_TRUE(rs_plan_expects(&plan, 0x10, 0x15, nullptr));
  EXPECT_FALSE(rs_plan_expects(&plan, 0x12, 0x02, &slot));  // not planned
  EXPECT_FALSE(rs_plan_expects(&plan, 0x16, 0x15, &slot));  // finger not in plan
  ASSERT_EQ(rs_plan_torque(&plan, 2), RS_OK);
  EXPECT_FALSE(rs_plan_expects(&plan, 0x12, 0x17, &slot));
  EXPECT_FALSE(rs_plan_expects(nullptr, 0x12, 0x15, &slot));
}

TEST(RsPlan, BudgetThreeReplies8N1) {
  // 24 messages x 20 bytes = 480 bytes x 10 bits = 4800 bits per cycle.
  // At 3 Mbaud: 4800 / 3e6 = 1.6 ms; period 2 ms, 20 % margin -> 1.6 ms
  // allowed: fits exactly, headroom 0, load 800 permille. 2.4 Mbit/s payload.
  rs_plan_t plan;
  ASSERT_EQ(rs_plan_torque(&plan, 3), RS_OK);
  rs_budget_t b;
  auto p = params(3000000);
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
  EXPECT_EQ(b.msgs_per_cycle, 24u);
  EXPECT_EQ(b.bytes_per_cycle, 480u);
  EXPECT_EQ(b.bits_per_cycle, 4800u);
  EXPECT_EQ(b.bus_time_ns, 1600000u);
  EXPECT_EQ(b.period_ns, 2000000u);
  EXPECT_EQ(b.allowed_ns, 1600000u);
  EXPECT_EQ(b.headroom_ns, 0);
  EXPECT_TRUE(b.fits);
  EXPECT_EQ(b.load_permille, 800u);
  EXPECT_EQ(b.bits_per_s, 2400000u);
  EXPECT_EQ(b.min_baud, 3000000u);  // 4800 bits / 1.6 ms

  // 2 Mbaud: 2.4 ms > 2 ms period; headroom 1.6 - 2.4 = -0.8 ms.
  p = params(2000000);
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
  EXPECT_EQ(b.bus_time_ns, 2400000u);
  EXPECT_FALSE(b.fits);
  EXPECT_EQ(b.headroom_ns, -800000);
  EXPECT_EQ(b.load_permille, 1200u);

  // 4 Mbaud: 1.2 ms, headroom 0.4 ms.
  p = params(4000000);
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
  EXPECT_EQ(b.bus_time_ns, 1200000u);
  EXPECT_EQ(b.headroom_ns, 400000);
  EXPECT_TRUE(b.fits);
}

TEST(RsPlan, BudgetVariants) {
  rs_plan_t plan;
  rs_budget_t b;
  // Two replies: 18 x 20 x 10 = 3600 bits; min baud 3600 / 1.6 ms = 2.25 M.
  ASSERT_EQ(rs_plan_torque(&plan, 2), RS_OK);
  auto p = params(3000000);
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
  EXPECT_EQ(b.bits_per_cycle, 3600u);
  EXPECT_EQ(b.min_baud, 2250000u);
  EXPECT_EQ(b.bus_time_ns, 1200000u);

  // Framed, three replies: 24 x 25 x 10 = 6000 bits; min 3.75 M.
  ASSERT_EQ(rs_plan_torque(&plan, 3), RS_OK);
  p.framing = RS_FRAMING_FRAMED;
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
  EXPECT_EQ(b.bytes_per_cycle, 600u);
  EXPECT_EQ(b.min_baud, 3750000u);
  EXPECT_FALSE(b.fits);  // 2.0 ms at 3 Mbaud

  // 8E1 and 8N2: 11 bits per byte: 480 x 11 = 5280 bits; min 3.3 M.
  for (rs_uart_format_t f : {RS_UART_8E1, RS_UART_8N2}) {
    p = params(3000000);
    p.format = f;
    ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
    EXPECT_EQ(b.bits_per_cycle, 5280u);
    EXPECT_EQ(b.min_baud, 3300000u);
    EXPECT_EQ(b.bus_time_ns, 1760000u);
  }

  // 10 us gap per message: 240 us of gaps; allowed for bits 1.36 ms ->
  // 4800 / 1.36e-3 = 3529411.76 -> 3529412 (rounded up).
  p = params(4000000);
  p.gap_ns_per_msg = 10000;
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
  EXPECT_EQ(b.bus_time_ns, 1200000u + 240000u);
  EXPECT_EQ(b.min_baud, 3529412u);
  // Gaps alone over the allowed time: no baud fits.
  p.gap_ns_per_msg = 100000;
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
  EXPECT_EQ(b.min_baud, 0u);
  EXPECT_FALSE(b.fits);

  // 1 kHz, 0 % margin at 3 Mbaud: 1.6 ms > 1 ms.
  p = params(3000000);
  p.rate_Hz = 1000;
  p.margin_permille = 0;
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
  EXPECT_EQ(b.period_ns, 1000000u);
  EXPECT_EQ(b.min_baud, 4800000u);
  EXPECT_FALSE(b.fits);
}

TEST(RsPlan, BudgetRejectsBadParams) {
  rs_plan_t plan;
  ASSERT_EQ(rs_plan_torque(&plan, 3), RS_OK);
  rs_budget_t b;
  auto p = params(0);
  EXPECT_EQ(rs_budget_compute(&plan, &p, &b), RS_ERR_ARG);
  p = params(1000000);
  p.rate_Hz = 0;
  EXPECT_EQ(rs_budget_compute(&plan, &p, &b), RS_ERR_ARG);
  p = params(1000000);
  p.margin_permille = 1000;
  EXPECT_EQ(rs_budget_compute(&plan, &p, &b), RS_ERR_ARG);
  p = params(1000000);
  p.format = static_cast<rs_uart_format_t>(9);
  EXPECT_EQ(rs_budget_compute(&plan, &p, &b), RS_ERR_ARG);
  p = params(1000000);
  p.framing = static_cast<rs_framing_t>(9);
  EXPECT_EQ(rs_budget_compute(&plan, &p, &b), RS_ERR_ARG);
  EXPECT_EQ(rs_budget_compute(nullptr, &p, &b), RS_ERR_NULL);
}

TEST(RsPlan, AddChecks) {
  rs_plan_t plan;
  ASSERT_EQ(rs_plan_init(&plan), RS_OK);
  const uint16_t rep[] = {0x15, 0x16};
  const uint16_t bad_rep[] = {0x14};
  const uint16_t ack[] = {0x3F};
  EXPECT_EQ(rs_plan_add(&plan, 0x00, 0x14, rep, 2), RS_ERR_ADDR_DST);
  EXPECT_EQ(rs_plan_add(&plan, 0x10, 0x15, rep, 2), RS_ERR_DIRECTION);  // a reply as command
  EXPECT_EQ(rs_plan_add(&plan, 0x10, 0x14, bad_rep, 1), RS_ERR_DIRECTION);
  EXPECT_EQ(rs_plan_add(&plan, 0x10, 0x12, rep, 2), RS_ERR_CMD_UNKNOWN);
  EXPECT_EQ(rs_plan_add(&plan, 0x10, 0x14, rep, 5), RS_ERR_ARG);
  EXPECT_EQ(rs_plan_add(&plan, 0x10, 0x14, nullptr, 2), RS_ERR_NULL);
  ASSERT_EQ(rs_plan_add(&plan, 0x10, 0x14, rep, 2), RS_OK);
  EXPECT_EQ(rs_plan_add(&plan, 0x10, 0x14, rep, 2), RS_ERR_ARG);  // duplicate address
  for (uint8_t a = 0x11; a <= 0x18; ++a) ASSERT_EQ(rs_plan_add(&plan, a, 0x208, ack, 1), RS_OK);
  EXPECT_EQ(plan.n_entries, 9u);
  EXPECT_EQ(rs_plan_add(&plan, 0x11, 0x14, rep, 2), RS_ERR_FULL);
  EXPECT_EQ(rs_plan_msg_count(&plan), 3u + 8u * 2u);
  EXPECT_EQ(rs_plan_torque(&plan, 4), RS_ERR_ARG);
  EXPECT_EQ(rs_plan_torque(&plan, 1), RS_ERR_ARG);
}

TEST(RsPlan, UartNames) {
  rs_uart_format_t f;
  ASSERT_EQ(rs_uart_format_from_name("8E1", &f), RS_OK);
  EXPECT_EQ(f, RS_UART_8E1);
  EXPECT_EQ(rs_uart_bits_per_byte(f), 11u);
  EXPECT_EQ(rs_uart_bits_per_byte(RS_UART_8N1), 10u);
  EXPECT_EQ(rs_uart_format_from_name("8O1", &f), RS_ERR_PARSE);
  EXPECT_STREQ(rs_uart_format_name(RS_UART_8N2), "8N2");
}

TEST(RsPlan, Plan0x200OneReplyEach) {
  rs_plan_t plan;
  ASSERT_EQ(rs_plan_torque_0x200(&plan), RS_OK);
  ASSERT_EQ(plan.n_entries, 6u);
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(plan.entry[i].addr, 0x10 + i);
    EXPECT_EQ(plan.entry[i].cmd, 0x200);
    ASSERT_EQ(plan.entry[i].n_replies, 1);
    EXPECT_EQ(plan.entry[i].reply_cmd[0], 0x15);
  }
  EXPECT_EQ(rs_plan_msg_count(&plan), 12u);
  EXPECT_EQ(rs_plan_cmd_count(&plan), 6u);
  EXPECT_FALSE(rs_plan_expects(&plan, 0x12, 0x16, nullptr));
  EXPECT_EQ(rs_plan_torque_0x200(nullptr), RS_ERR_NULL);
}

TEST(RsPlan, RoundRobinGivesOneJointTheFullReplySet) {
  rs_plan_t plan;
  for (unsigned rr = 0; rr < 6; ++rr) {
    ASSERT_EQ(rs_plan_round_robin(&plan, rr, 3), RS_OK);
    ASSERT_EQ(plan.n_entries, 6u);
    for (unsigned i = 0; i < 6; ++i) {
      EXPECT_EQ(plan.entry[i].cmd, i == rr ? 0x14 : 0x200) << rr << " " << i;
      EXPECT_EQ(plan.entry[i].n_replies, i == rr ? 3 : 1) << rr << " " << i;
    }
    EXPECT_TRUE(rs_plan_expects(&plan, (uint8_t)(0x10 + rr), 0x17, nullptr));
    EXPECT_EQ(rs_plan_msg_count(&plan), 14u);  // 6 commands + 5 + 3 replies
  }
  ASSERT_EQ(rs_plan_round_robin(&plan, 2, 2), RS_OK);
  EXPECT_EQ(rs_plan_msg_count(&plan), 13u);
  EXPECT_EQ(rs_plan_round_robin(&plan, 6, 3), RS_ERR_ARG);
  EXPECT_EQ(rs_plan_round_robin(&plan, 0, 1), RS_ERR_ARG);
  EXPECT_EQ(rs_plan_round_robin(&plan, 0, 4), RS_ERR_ARG);
}

TEST(RsPlan, FingerRoundRobinAddsOneExchangeAfterTheJoints) {
  rs_plan_t plan;
  ASSERT_EQ(rs_plan_torque_0x200(&plan), RS_OK);
  ASSERT_EQ(rs_plan_add_finger(&plan, 1), RS_OK);
  ASSERT_EQ(plan.n_entries, 7u);
  EXPECT_EQ(plan.entry[6].addr, 0x17);
  EXPECT_EQ(plan.entry[6].cmd, 0x10);
  ASSERT_EQ(plan.entry[6].n_replies, 1);
  EXPECT_EQ(plan.entry[6].reply_cmd[0], 0x11);
  EXPECT_EQ(rs_plan_msg_count(&plan), 14u);
  EXPECT_EQ(rs_plan_add_finger(&plan, 1), RS_ERR_ARG);  // once per plan
  EXPECT_EQ(rs_plan_add_finger(&plan, 3), RS_ERR_ARG);
  EXPECT_EQ(rs_plan_add_finger(nullptr, 0), RS_ERR_NULL);
  ASSERT_EQ(rs_plan_add_finger(&plan, 0), RS_OK);
  ASSERT_EQ(rs_plan_add_finger(&plan, 2), RS_OK);
  EXPECT_EQ(plan.n_entries, RS_PLAN_MAX_ENTRIES);  // the nine entries the plan holds
  // +20 bytes out, +20 in per cycle (raw, 8N1): 0x200 at 3 Mbaud goes from 800.0 us to
  // 933.3 us half duplex, and from 466.7 us to 533.3 us full duplex.
  ASSERT_EQ(rs_plan_torque_0x200(&plan), RS_OK);
  rs_budget_params_t p;
  rs_budget_params_default(&p);
  p.baud = 3000000;
  rs_budget_t b0, b1;
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b0), RS_OK);
  ASSERT_EQ(rs_plan_add_finger(&plan, 0), RS_OK);
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b1), RS_OK);
  EXPECT_EQ(b1.bytes_per_cycle, b0.bytes_per_cycle + 40u);
  EXPECT_EQ(b1.bytes_per_cycle, 280u);
  EXPECT_EQ(b0.bus_time_ns, 800000u);
  EXPECT_EQ(b1.bus_time_ns, 933334u);
  EXPECT_TRUE(b1.fits);
  EXPECT_EQ(b1.max_rate_Hz, 857u);
  p.duplex = RS_DUPLEX_FULL;
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b1), RS_OK);
  EXPECT_EQ(b1.bus_time_ns, 533334u);
}

TEST(RsPlan, Budget0x200HalfDuplex) {
  // 12 messages x 20 bytes = 240 bytes x 10 bits = 2400 bits; 3 Mbaud: 0.8 ms.
  rs_plan_t plan;
  ASSERT_EQ(rs_plan_torque_0x200(&plan), RS_OK);
  rs_budget_t b;
  auto p = params(3000000);
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
  EXPECT_EQ(b.msgs_per_cycle, 12u);
  EXPECT_EQ(b.bytes_per_cycle, 240u);
  EXPECT_EQ(b.bits_per_cycle, 2400u);
  EXPECT_EQ(b.bus_time_ns, 800000u);
  EXPECT_EQ(b.out_ns, 400000u);
  EXPECT_EQ(b.in_ns, 400000u);
  EXPECT_EQ(b.headroom_ns, 800000);
  EXPECT_EQ(b.load_permille, 400u);
  EXPECT_EQ(b.min_baud, 1500000u);  // 2400 bits / 1.6 ms
  // 1.6 ms allowed needs a period of 1 ms: 1 kHz exactly (1001 Hz: 799.2 us).
  EXPECT_EQ(b.max_rate_Hz, 1000u);
  p.rate_Hz = 1000;
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
  EXPECT_TRUE(b.fits);
  EXPECT_EQ(b.headroom_ns, 0);
  p.rate_Hz = 1001;
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
  EXPECT_FALSE(b.fits);

  // One turnaround latency after the master's last byte: 100 us -> 900 us,
  // 888 Hz (888: 1126126 ns period, 900900 allowed; 889: 899887 < 900000).
  p = params(3000000);
  p.latency_ns = 100000;
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
  EXPECT_EQ(b.bus_time_ns, 900000u);
  EXPECT_EQ(b.max_rate_Hz, 888u);
  // 2400 bits in 1.6 ms - 0.1 ms.
  EXPECT_EQ(b.min_baud, 1600000u);
}

TEST(RsPlan, BudgetFullDuplex) {
  // T = one message = 200 bits = 66.667 us at 3 Mbaud.
  rs_plan_t plan;
  rs_budget_t b;
  auto p = params(3000000);
  p.duplex = RS_DUPLEX_FULL;
  // 0x200: reply i follows command i: the last reply ends at 7 T = 466.667 us.
  ASSERT_EQ(rs_plan_torque_0x200(&plan), RS_OK);
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
  EXPECT_EQ(b.bytes_per_cycle, 240u);
  EXPECT_EQ(b.bus_time_ns, 466667u);
  EXPECT_EQ(b.min_baud, 875000u);      // 7 x 200 bits / 1.6 ms
  EXPECT_EQ(b.max_rate_Hz, 1714u);     // 1714: 466744 ns allowed; 1715: 466472
  p.latency_ns = 100000;               // each reply 100 us later: 7 T + 100 us
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
  EXPECT_EQ(b.bus_time_ns, 566667u);
  EXPECT_EQ(rs_budget_bus_time_ns(&plan, &p), 566667u);

  // 0x14, 3 replies: the replies queue (18 T) behind the first command: 19 T.
  p.latency_ns = 0;
  ASSERT_EQ(rs_plan_torque(&plan, 3), RS_OK);
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
  EXPECT_EQ(b.bus_time_ns, 1266667u);
  EXPECT_EQ(b.max_rate_Hz, 631u);
  EXPECT_TRUE(b.fits);
  p.duplex = RS_DUPLEX_HALF;
  ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
  EXPECT_EQ(b.bus_time_ns, 1600000u);
  EXPECT_EQ(b.max_rate_Hz, 500u);

  // Round robin: 14 messages; half 2800 bits = 933.334 us; full 9 T = 600 us
  // wherever the 0x14 joint sits (longer direction 8 T plus one message).
  for (unsigned rr = 0; rr < 6; ++rr) {
    ASSERT_EQ(rs_plan_round_robin(&plan, rr, 3), RS_OK);
    p.duplex = RS_DUPLEX_HALF;
    ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
    EXPECT_EQ(b.bytes_per_cycle, 280u);
    EXPECT_EQ(b.bus_time_ns, 933334u);
    p.duplex = RS_DUPLEX_FULL;
    ASSERT_EQ(rs_budget_compute(&plan, &p, &b), RS_OK);
    EXPECT_EQ(b.bus_time_ns, 600000u) << rr;
  }
  p.duplex = static_cast<rs_duplex_t>(7);
  EXPECT_EQ(rs_budget_compute(&plan, &p, &b), RS_ERR_ARG);
  EXPECT_EQ(rs_budget_bus_time_ns(&plan, &p), 0u);
  p = params(RS_BUDGET_MAX_BAUD + 1u);
  EXPECT_EQ(rs_budget_compute(&plan, &p, &b), RS_ERR_ARG);
  p = params(3000000);
  p.latency_ns = RS_BUDGET_MAX_DELAY_NS + 1u;
  EXPECT_EQ(rs_budget_compute(&plan, &p, &b), RS_ERR_ARG);
}

TEST(RsPlan, DuplexNames) {
  rs_duplex_t d;
  ASSERT_EQ(rs_duplex_from_name("full", &d), RS_OK);
  EXPECT_EQ(d, RS_DUPLEX_FULL);
  ASSERT_EQ(rs_duplex_from_name("half", &d), RS_OK);
  EXPECT_EQ(d, RS_DUPLEX_HALF);
  EXPECT_EQ(rs_duplex_from_name("both", &d), RS_ERR_PARSE);
  EXPECT_STREQ(rs_duplex_name(RS_DUPLEX_FULL), "full");
  EXPECT_STREQ(rs_duplex_name(static_cast<rs_duplex_t>(5)), "invalid");
}
