/* rs485-budget: bytes, bus time, margin and highest control rate of the torque
 * cycle's bus plans (0x200, 0x14, 0x200 with the 0x14 round robin), with or
 * without the finger round robin, for a half- and a full-duplex bus. */
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "rs_tool.h"

static const char *const kProg = "rs485-budget";

enum { PLAN_0X200 = 1, PLAN_0X14 = 2, PLAN_RR = 4, PLAN_ALL = 7 };
enum { DUP_HALF = 1, DUP_FULL = 2, DUP_BOTH = 3 };

static void usage(void) {
  printf("usage: %s --baud N [--plan all|0x200|0x14|round_robin] [--duplex both|half|full]\n"
         "                    [--format 8N1|8E1|8N2] [--replies 2|3] [--framing raw|framed]\n"
         "                    [--rate HZ] [--margin PCT] [--gap-us US] [--latency-us US]\n"
         "                    [--fingers]\n"
         "Prints, per bus plan of the torque cycle and per duplex model, the messages,\n"
         "bytes and bits per cycle, the time on the bus, the headroom and margin against\n"
         "the period, the least baud that fits and the highest control rate the plan\n"
         "allows at this baud:\n"
         "  0x200        0x200 to joints 0x10..0x15, one reply (0x15) each (the default\n"
         "               plan of jaco-fw; 240 bytes)\n"
         "  0x14         0x14 to each joint with 2 or 3 replies (0x15 0x16 [0x17])\n"
         "  round_robin  0x200, one joint a cycle 0x14 with its full reply set (worst\n"
         "               position of that joint)\n"
         "Duplex (the arm's is not public): half = the commands back to back, one\n"
         "latency, then the replies back to back; full = each actuator answers right\n"
         "after its own message while the next one goes out.\n"
         "  --baud N        bit rate, 1200 .. 12000000 (required)\n"
         "  --format F      8N1 (default), 8E1, 8N2\n"
         "  --plan P        all (default)            --duplex   both (default), half, full\n"
         "  --replies R     3 (default) or 2 (0x14)  --framing  raw (default) or framed\n"
         "  --rate HZ       control rate (500)       --margin   idle share of the period, %% (20)\n"
         "  --gap-us US     idle time per message, e.g. driver turnaround (0)\n"
         "  --latency-us US actuator reply latency after the request it answers (0)\n"
         "  --fingers       every plan plus the finger round robin (jaco-fw's fingers): one\n"
         "                  finger 0x16..0x18 a cycle, 0x10 after the joints, reply 0x11\n"
         "                  (+1 message each way, each finger every 3rd cycle)\n"
         "Exit: 0 every plan shown fits, 1 one does not, 2 bad arguments, 3 stdout could\n"
         "not be written.\n",
         kProg);
}

/* The plan's budget; the round robin's worst over the joint given 0x14. */
/* The finger entry goes last, as jaco-fw writes it; every finger costs the same. */
static bool with_finger(rs_plan_t *plan, bool fingers) { return !fingers || rs_plan_add_finger(plan, 0u) == RS_OK; }

static int plan_budget(int which, unsigned replies, bool fingers, const rs_budget_params_t *p, rs_budget_t *b) {
  rs_plan_t plan;
  if (which == PLAN_0X200) {
    if (rs_plan_torque_0x200(&plan) != RS_OK || !with_finger(&plan, fingers)) return -1;
    return rs_budget_compute(&plan, p, b) == RS_OK ? 0 : -1;
  }
  if (which == PLAN_0X14) {
    if (rs_plan_torque(&plan, replies) != RS_OK || !with_finger(&plan, fingers)) return -1;
    return rs_budget_compute(&plan, p, b) == RS_OK ? 0 : -1;
  }
  bool have = false;
  for (unsigned j = 0; j < RS_NUM_JOINTS; ++j) {
    rs_budget_t one;
    if (rs_plan_round_robin(&plan, j, replies) != RS_OK || !with_finger(&plan, fingers) ||
        rs_budget_compute(&plan, p, &one) != RS_OK)
      return -1;
    if (!have || one.bus_time_ns > b->bus_time_ns) *b = one;
    have = true;
  }
  return 0;
}

static void print_plan_head(int which, unsigned replies, bool fingers, uint32_t rate_Hz) {
  if (which == PLAN_0X200) {
    printf("plan 0x200: 0x200 to 6 joints, 1 reply each (0x15)\n");
  } else if (which == PLAN_0X14) {
    printf("plan 0x14: 0x14 to 6 joints, %u replies each (0x15 0x16%s)\n", replies, replies == 3 ? " 0x17" : "");
  } else {
    printf("plan round_robin: 0x200 to 5 joints (1 reply), 0x14 to one (%u replies), each joint every 6th cycle\n",
           replies);
  }
  if (fingers)
    printf("  + fingers: 0x10 to one finger a cycle after the joints (1 reply, 0x11), each finger at %.1f Hz\n",
           (double)rate_Hz / (double)RS_NUM_FINGERS);
}

int main(int argc, char **argv) {
  rs_budget_params_t p;
  rs_budget_params_default(&p);
  uint32_t replies = 3, margin_pct = 20, gap_us = 0, latency_us = 0;
  int plans = PLAN_ALL, duplex = DUP_BOTH;
  bool have_baud = false, fingers = false;
  for (int i = 1; i < argc; ++i) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      usage();
      return rs_tool_close_stdout(kProg) ? 0 : RS_TOOL_EXIT_WRITE;
    } else if (strcmp(a, "--baud") == 0) {
      if (!rs_opt_u32(kProg, a, v, RS_BAUD_MIN, RS_BAUD_MAX, &p.baud)) return 2;
      have_baud = true;
      ++i;
    } else if (strcmp(a, "--plan") == 0) {
      if (v != NULL && strcmp(v, "all") == 0) {
        plans = PLAN_ALL;
      } else if (v != NULL && strcmp(v, "0x200") == 0) {
        plans = PLAN_0X200;
      } else if (v != NULL && strcmp(v, "0x14") == 0) {
        plans = PLAN_0X14;
      } else if (v != NULL && strcmp(v, "round_robin") == 0) {
        plans = PLAN_RR;
      } else {
        return rs_usage_error(kProg, "value must be all, 0x200, 0x14 or round_robin", a);
      }
      ++i;
    } else if (strcmp(a, "--duplex") == 0) {
      rs_duplex_t d;
      if (v != NULL && strcmp(v, "both") == 0) {
        duplex = DUP_BOTH;
      } else if (v != NULL && rs_duplex_from_name(v, &d) == RS_OK) {
        duplex = d == RS_DUPLEX_HALF ? DUP_HALF : DUP_FULL;
      } else {
        return rs_usage_error(kProg, "value must be both, half or full", a);
      }
      ++i;
    } else if (strcmp(a, "--format") == 0) {
      if (v == NULL || rs_uart_format_from_name(v, &p.format) != RS_OK)
        return rs_usage_error(kProg, "value must be 8N1, 8E1 or 8N2", a);
      ++i;
    } else if (strcmp(a, "--replies") == 0) {
      if (!rs_opt_u32(kProg, a, v, 2, 3, &replies)) return 2;
      ++i;
    } else if (strcmp(a, "--framing") == 0) {
      if (!rs_opt_framing(kProg, a, v, &p.framing)) return 2;
      ++i;
    } else if (strcmp(a, "--rate") == 0) {
      if (!rs_opt_u32(kProg, a, v, 1, 100000u, &p.rate_Hz)) return 2;
      ++i;
    } else if (strcmp(a, "--margin") == 0) {
      if (!rs_opt_u32(kProg, a, v, 0, 99, &margin_pct)) return 2;
      ++i;
    } else if (strcmp(a, "--gap-us") == 0) {
      if (!rs_opt_u32(kProg, a, v, 0, RS_BUDGET_MAX_DELAY_NS / 1000u, &gap_us)) return 2;
      ++i;
    } else if (strcmp(a, "--fingers") == 0) {
      fingers = true;
    } else if (strcmp(a, "--latency-us") == 0) {
      if (!rs_opt_u32(kProg, a, v, 0, RS_BUDGET_MAX_DELAY_NS / 1000u, &latency_us)) return 2;
      ++i;
    } else {
      return rs_usage_error(kProg, "unknown option", a);
    }
  }
  if (!have_baud) return rs_usage_error(kProg, "is required", "--baud");
  p.margin_permille = margin_pct * 10u;
  p.gap_ns_per_msg = gap_us * 1000u;
  p.latency_ns = latency_us * 1000u;

  printf("%" PRIu32 " baud, %s, %s framing, %" PRIu32 " Hz (period %.1f us), margin %" PRIu32
         " %%, gap %" PRIu32 " us/msg, latency %" PRIu32 " us\n",
         p.baud, rs_uart_format_name(p.format), rs_framing_name(p.framing), p.rate_Hz, 1e6 / (double)p.rate_Hz,
         margin_pct, gap_us, latency_us);
  bool all_fit = true;
  for (int which = PLAN_0X200; which <= PLAN_RR; which <<= 1) {
    if ((plans & which) == 0) continue;
    rs_budget_t b;
    p.duplex = RS_DUPLEX_HALF;
    if (plan_budget(which, replies, fingers, &p, &b) != 0) {
      fprintf(stderr, "%s: internal error computing the budget\n", kProg);
      return 1;
    }
    print_plan_head(which, replies, fingers, p.rate_Hz);
    printf("  messages/cycle: %" PRIu32 "\n", b.msgs_per_cycle);
    printf("  bytes/cycle: %" PRIu32 "\n", b.bytes_per_cycle);
    printf("  bits/cycle: %" PRIu32 "\n", b.bits_per_cycle);
    printf("  line rate needed: %.3f Mbit/s (before margin, gaps and latency)\n", (double)b.bits_per_s / 1e6);
    printf("  wire time: %.1f us out, %.1f us in\n", (double)b.out_ns / 1e3, (double)b.in_ns / 1e3);
    for (int d = DUP_HALF; d <= DUP_FULL; d <<= 1) {
      if ((duplex & d) == 0) continue;
      p.duplex = d == DUP_HALF ? RS_DUPLEX_HALF : RS_DUPLEX_FULL;
      if (plan_budget(which, replies, fingers, &p, &b) != 0) {
        fprintf(stderr, "%s: internal error computing the budget\n", kProg);
        return 1;
      }
      const char *dn = rs_duplex_name(p.duplex);
      printf("  %s duplex: bus time/cycle: %.1f us\n", dn, (double)b.bus_time_ns / 1e3);
      printf("  %s duplex: headroom: %.1f us of %.1f us allowed; margin %.1f %% of the period (bus load %.1f %%)\n",
             dn, (double)b.headroom_ns / 1e3, (double)b.allowed_ns / 1e3,
             100.0 - (double)b.load_permille / 10.0, (double)b.load_permille / 10.0);
      if (b.min_baud != 0u) {
        printf("  %s duplex: min baud for this margin: %" PRIu32 "\n", dn, b.min_baud);
      } else {
        printf("  %s duplex: min baud for this margin: none (gaps and latency alone exceed the allowed time)\n", dn);
      }
      printf("  %s duplex: max control rate at this baud and margin: %" PRIu32 " Hz\n", dn, b.max_rate_Hz);
      printf("  %s duplex: fits: %s\n", dn, b.fits ? "yes" : "no");
      all_fit = all_fit && b.fits;
    }
  }
  if (!rs_tool_close_stdout(kProg)) return RS_TOOL_EXIT_WRITE;
  return all_fit ? 0 : 1;
}
