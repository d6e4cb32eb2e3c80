/* rs485-roundtrip: one 500 Hz torque cycle (6 x 0x14 + 18 replies) through
 * both framings in odd-sized chunks, checked byte for byte, then the bus
 * budget at a few bauds. */
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "rs_tool.h"

static const char *const kProg = "rs485-roundtrip";
#define NMSG 24u

static void usage(void) {
  printf("usage: %s [--cycles N] [--verbose]\n"
         "Encodes one control cycle of the torque plan (0x14 to joints 0x10..0x15 and\n"
         "their 0x15/0x16/0x17 replies), pushes it N times (default 100) through the\n"
         "streaming decoder in raw and framed framing split into odd-sized chunks,\n"
         "checks that every message comes back identical, and prints the bus budget.\n"
         "Exit: 0 all identical, 1 any mismatch, 2 bad arguments, 3 stdout could not be\n"
         "written.\n",
         kProg);
}

/* Plausible values for one cycle; cycle index c varies them. */
static int build_cycle(uint32_t c, rs_msg_t *msgs) {
  size_t k = 0;
  for (unsigned j = 0; j < RS_NUM_JOINTS; ++j) {
    const uint8_t a = (uint8_t)(RS_ADDR_JOINT_FIRST + j);
    rs_pos_torque_cmd_t t;
    memset(&t, 0, sizeof t);
    t.position_deg = 180.0f + 10.0f * (float)j + 0.001f * (float)c;
    t.torque_Nm = -5.0f + 2.0f * (float)j;
    t.torque_kp = 1750;
    t.control_mode = 1;
    if (rs_enc_pos_torque_cmd(&msgs[k++], RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, a, &t, NULL) != RS_OK) return -1;
  }
  for (unsigned j = 0; j < RS_NUM_JOINTS; ++j) {
    const uint8_t a = (uint8_t)(RS_ADDR_JOINT_FIRST + j);
    const rs_motion_state_t s = {0.1f * (float)j, 180.0f + 10.0f * (float)j, 1.5f, -5.0f + 2.0f * (float)j, 0};
    rs_all_values_2_t v2;
    memset(&v2, 0, sizeof v2);
    v2.pwm_raw = 0.05f * (float)j;
    v2.optical_position_deg = s.position_deg;
    v2.accel_raw[2] = -981;
    v2.temperature_raw = (int16_t)(3500 + (int)j);
    rs_all_values_3_t v3;
    memset(&v3, 0, sizeof v3);
    v3.word_raw[0] = rs_f32_to_bits(s.current_A);
    v3.word_raw[1] = rs_f32_to_bits(s.position_deg);
    if (rs_enc_all_values_1(&msgs[k++], a, &s) != RS_OK) return -1;
    if (rs_enc_all_values_2(&msgs[k++], a, &v2) != RS_OK) return -1;
    if (rs_enc_all_values_3(&msgs[k++], a, &v3) != RS_OK) return -1;
  }
  return (int)k;
}

/* Encode, decode in chunks of 1, 3, 5, 7, 11, 13, 17, 19 ... bytes, compare. */
static bool roundtrip(rs_framing_t f, uint32_t cycles, bool verbose, rs_stream_stats_t *st_out) {
  static const size_t kChunks[] = {1, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37};
  rs_stream_t s;
  (void)rs_stream_init(&s, f);
  size_t chunk_i = 0, mismatches = 0;
  for (uint32_t c = 0; c < cycles; ++c) {
    rs_msg_t want[NMSG];
    if (build_cycle(c, want) != (int)NMSG) {
      fprintf(stderr, "%s: could not encode the cycle\n", kProg);
      return false;
    }
    uint8_t bytes[NMSG * RS_FRAME_MAX];
    size_t len = 0;
    for (size_t i = 0; i < NMSG; ++i) {
      size_t n = 0;
      (void)rs_frame_encode(f, &want[i], bytes + len, sizeof bytes - len, &n);
      len += n;
    }
    rs_msg_t got[NMSG + 4];
    size_t ngot = 0, pos = 0;
    while (pos < len) {
      size_t n = kChunks[chunk_i++ % (sizeof kChunks / sizeof kChunks[0])];
      if (n > len - pos) n = len - pos;
      size_t off = 0;
      while (off < n) {
        size_t used = 0, k = 0;
        const size_t room = sizeof got / sizeof got[0] - ngot;
        if (room == 0 || rs_stream_feed(&s, bytes + pos + off, n - off, got + ngot, room, &used, &k) != RS_OK) {
          fprintf(stderr, "%s: %s: decoder output overflow in cycle %" PRIu32 "\n", kProg, rs_framing_name(f), c);
          return false;
        }
        ngot += k;
        off += used;
      }
      pos += n;
    }
    if (ngot != NMSG) {
      fprintf(stderr, "%s: %s: cycle %" PRIu32 ": %zu messages back, want %u\n", kProg, rs_framing_name(f), c, ngot,
              NMSG);
      ++mismatches;
      continue;
    }
    for (size_t i = 0; i < NMSG; ++i) {
      if (!rs_msg_equal(&want[i], &got[i])) {
        char a[RS_TEXT_LINE_MAX], b[RS_TEXT_LINE_MAX];
        /* RS_TEXT_LINE_MAX holds every line: the status is always RS_OK. */
        (void)rs_text_line(&want[i], NULL, false, a, sizeof a, NULL);
        (void)rs_text_line(&got[i], NULL, false, b, sizeof b, NULL);
        fprintf(stderr, "%s: %s: cycle %" PRIu32 " message %zu differs\n  want %s\n  got  %s\n", kProg,
                rs_framing_name(f), c, i, a, b);
        ++mismatches;
      }
    }
    if (verbose && c == 0) {
      for (size_t i = 0; i < NMSG; ++i) {
        char line[RS_TEXT_LINE_MAX];
        (void)rs_text_line(&got[i], NULL, true, line, sizeof line, NULL);
        printf("  %s\n", line);
      }
    }
  }
  *st_out = s.stats;
  return mismatches == 0 && s.stats.bytes_skipped == 0;
}

static void budget_row(unsigned replies, rs_framing_t f, uint32_t baud) {
  rs_plan_t plan;
  rs_budget_params_t p;
  rs_budget_t b;
  rs_budget_params_default(&p);
  p.framing = f;
  p.baud = baud;
  if (rs_plan_torque(&plan, replies) != RS_OK || rs_budget_compute(&plan, &p, &b) != RS_OK) return;
  printf("  %u replies %-6s %4" PRIu32 " B %5" PRIu32 " bit  %8.3f Mbaud  bus %7.1f us  headroom %8.1f us  %s\n",
         replies, rs_framing_name(f), b.bytes_per_cycle, b.bits_per_cycle, (double)baud / 1e6,
         (double)b.bus_time_ns / 1e3, (double)b.headroom_ns / 1e3, b.fits ? "fits" : "DOES NOT FIT");
}

int main(int argc, char **argv) {
  uint32_t cycles = 100;
  bool verbose = false;
  for (int i = 1; i < argc; ++i) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      usage();
      return rs_tool_close_stdout(kProg) ? 0 : RS_TOOL_EXIT_WRITE;
    } else if (strcmp(a, "--cycles") == 0) {
      if (!rs_opt_u32(kProg, a, v, 1, 10000000u, &cycles)) return 2;
      ++i;
    } else if (strcmp(a, "--verbose") == 0) {
      verbose = true;
    } else {
      return rs_usage_error(kProg, "unknown option", a);
    }
  }

  bool ok = true;
  const rs_framing_t framings[2] = {RS_FRAMING_RAW, RS_FRAMING_FRAMED};
  for (int fi = 0; fi < 2; ++fi) {
    rs_stream_stats_t st;
    memset(&st, 0, sizeof st);
    const bool r = roundtrip(framings[fi], cycles, verbose, &st);
    printf("roundtrip %-6s: %" PRIu32 " cycles, %" PRIu32 " messages, %" PRIu32 " bytes, skipped %" PRIu32
           ", implausible %" PRIu32 ", crc_failures %" PRIu32 ": %s\n",
           rs_framing_name(framings[fi]), cycles, st.msgs_ok, st.bytes_in, st.bytes_skipped, st.implausible,
           st.crc_failures, r ? "all identical" : "MISMATCH");
    ok = ok && r;
  }

  printf("bus budget at 500 Hz, 8N1, 20 %% margin (period 2000 us, 1600 us usable):\n");
  static const uint32_t kBauds[] = {1000000u, 2000000u, 3000000u, 4000000u, 6000000u, 8000000u};
  for (size_t i = 0; i < sizeof kBauds / sizeof kBauds[0]; ++i) {
    for (unsigned replies = 3; replies >= 2; --replies) {
      budget_row(replies, RS_FRAMING_RAW, kBauds[i]);
      budget_row(replies, RS_FRAMING_FRAMED, kBauds[i]);
    }
  }
  printf("minimum baud for 500 Hz with 20 %% margin (8N1 / 8E1):\n");
  for (unsigned replies = 3; replies >= 2; --replies) {
    for (int fi = 0; fi < 2; ++fi) {
      rs_plan_t plan;
      rs_budget_params_t p;
      rs_budget_t b8n1, b8e1;
      rs_budget_params_default(&p);
      p.baud = 1000000u;
      p.framing = framings[fi];
      if (rs_plan_torque(&plan, replies) != RS_OK || rs_budget_compute(&plan, &p, &b8n1) != RS_OK) return 1;
      p.format = RS_UART_8E1;
      if (rs_budget_compute(&plan, &p, &b8e1) != RS_OK) return 1;
      printf("  %u replies %-6s %4" PRIu32 " B/cycle: %" PRIu32 " baud (8N1), %" PRIu32 " baud (8E1)\n", replies,
             rs_framing_name(framings[fi]), b8n1.bytes_per_cycle, b8n1.min_baud, b8e1.min_baud);
    }
  }
  if (!rs_tool_close_stdout(kProg)) return RS_TOOL_EXIT_WRITE;
  return ok ? 0 : 1;
}
