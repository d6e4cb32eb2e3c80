/* rs485-budget: bytes, bus time and headroom of the 0x14 torque cycle. */
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "rs_tool.h"

static const char *const kProg = "rs485-budget";

static void usage(void) {
  printf("usage: %s --baud N [--format 8N1|8E1|8N2] [--replies 2|3] [--framing raw|framed]\n"
         "                    [--rate HZ] [--margin PCT] [--gap-us US]\n"
         "Prints the per-cycle messages, bytes, bits, bus time and headroom of the\n"
         "standard torque plan (0x14 to joints 0x10..0x15 with 2 or 3 replies each).\n"
         "  --baud N     bit rate (required)       --format   8N1 (default), 8E1, 8N2\n"
         "  --replies R  3 (default) or 2          --framing  raw (default) or framed\n"
         "  --rate HZ    control rate (500)        --margin   idle share of the period, %% (20)\n"
         "  --gap-us US  idle time per message, e.g. driver turnaround (0)\n"
         "Exit: 0 fits, 1 does not fit, 2 bad arguments.\n",
         kProg);
}

int main(int argc, char **argv) {
  rs_budget_params_t p;
  rs_budget_params_default(&p);
  uint32_t replies = 3, margin_pct = 20, gap_us = 0;
  bool have_baud = false;
  for (int i = 1; i < argc; ++i) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      usage();
      return 0;
    } else if (strcmp(a, "--baud") == 0) {
      if (!rs_opt_u32(kProg, a, v, 1, 100000000u, &p.baud)) return 2;
      have_baud = true;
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
      if (!rs_opt_u32(kProg, a, v, 0, 1000000u, &gap_us)) return 2;
      ++i;
    } else {
      return rs_usage_error(kProg, "unknown option", a);
    }
  }
  if (!have_baud) return rs_usage_error(kProg, "is required", "--baud");
  p.margin_permille = margin_pct * 10u;
  p.gap_ns_per_msg = gap_us * 1000u;

  rs_plan_t plan;
  rs_budget_t b;
  if (rs_plan_torque(&plan, replies) != RS_OK || rs_budget_compute(&plan, &p, &b) != RS_OK) {
    fprintf(stderr, "%s: internal error computing the budget\n", kProg);
    return 1;
  }
  printf("plan: 0x14 to 6 joints, %" PRIu32 " replies each; %s framing, %s, %" PRIu32 " baud, %" PRIu32
         " Hz, margin %" PRIu32 " %%, gap %" PRIu32 " us/msg\n",
         replies, rs_framing_name(p.framing), rs_uart_format_name(p.format), p.baud, p.rate_Hz, margin_pct, gap_us);
  printf("messages/cycle: %" PRIu32 "\n", b.msgs_per_cycle);
  printf("bytes/cycle: %" PRIu32 "\n", b.bytes_per_cycle);
  printf("bits/cycle: %" PRIu32 "\n", b.bits_per_cycle);
  printf("line rate needed: %.3f Mbit/s (before margin and gaps)\n", (double)b.bits_per_s / 1e6);
  printf("bus time/cycle: %.1f us\n", (double)b.bus_time_ns / 1e3);
  printf("period: %.1f us, allowed with margin: %.1f us\n", (double)b.period_ns / 1e3, (double)b.allowed_ns / 1e3);
  printf("headroom: %.1f us\n", (double)b.headroom_ns / 1e3);
  printf("bus load: %.1f %%\n", (double)b.load_permille / 10.0);
  if (b.min_baud != 0u) {
    printf("min baud for this margin: %" PRIu32 "\n", b.min_baud);
  } else {
    printf("min baud for this margin: none (gaps alone exceed the allowed time)\n");
  }
  printf("fits: %s\n", b.fits ? "yes" : "no");
  return b.fits ? 0 : 1;
}
