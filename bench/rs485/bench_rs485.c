/* bench_rs485: encode and decode throughput of the rs485 protocol library,
 * in messages per second and as a ratio to what the 500 Hz torque plan with
 * 24 messages per cycle needs (12,000 msg/s). Prints measured numbers; not a
 * test. Median of 7 runs of ~0.2 s each. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime under -std=c11 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "rs485/rs485.h"

#define NEED_MSG_PER_S 12000.0
#define NCYC 4096u
#define NMSG (NCYC * 24u)
#define RUNS 7

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static int cmp_d(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

static rs_msg_t g_msgs[NMSG];
static uint8_t g_bytes[NMSG * RS_FRAME_MAX];
static volatile uint32_t g_sink;

static void build_msgs(void) {
  size_t k = 0;
  for (uint32_t c = 0; c < NCYC; ++c) {
    for (unsigned j = 0; j < 6; ++j) {
      rs_pos_torque_cmd_t t;
      memset(&t, 0, sizeof t);
      t.position_deg = 100.0f + (float)c * 0.01f;
      t.torque_Nm = (float)j;
      t.torque_kp = 1750;
      t.control_mode = 1;
      (void)rs_enc_pos_torque_cmd(&g_msgs[k++], 0x14, (uint8_t)(0x10 + j), &t, NULL);
    }
    for (unsigned j = 0; j < 6; ++j) {
      const rs_motion_state_t s = {0.5f, 100.0f + (float)c * 0.01f, 2.0f, (float)j, 0};
      rs_all_values_2_t v2;
      rs_all_values_3_t v3;
      memset(&v2, 0, sizeof v2);
      memset(&v3, 0, sizeof v3);
      v2.temperature_raw = 3500;
      (void)rs_enc_all_values_1(&g_msgs[k++], (uint8_t)(0x10 + j), &s);
      (void)rs_enc_all_values_2(&g_msgs[k++], (uint8_t)(0x10 + j), &v2);
      (void)rs_enc_all_values_3(&g_msgs[k++], (uint8_t)(0x10 + j), &v3);
    }
  }
}

/* Typed encode of the 0x14 command plus its frame: the per-cycle TX work. */
static double bench_encode(rs_framing_t f) {
  double best[RUNS];
  for (int r = 0; r < RUNS; ++r) {
    size_t done = 0;
    const double t0 = now_s();
    double t1;
    do {
      for (uint32_t i = 0; i < NMSG; ++i) {
        rs_pos_torque_cmd_t t;
        memset(&t, 0, sizeof t);
        t.position_deg = (float)i;
        t.torque_Nm = 1.0f;
        t.torque_kp = 1750;
        t.control_mode = 1;
        rs_msg_t m;
        size_t n = 0;
        (void)rs_enc_pos_torque_cmd(&m, 0x14, (uint8_t)(0x10 + i % 6u), &t, NULL);
        (void)rs_frame_encode(f, &m, &g_bytes[(i % 64u) * RS_FRAME_MAX], RS_FRAME_MAX, &n);
        g_sink += (uint32_t)n;
      }
      done += NMSG;
      t1 = now_s();
    } while (t1 - t0 < 0.2);
    best[r] = (double)done / (t1 - t0);
  }
  qsort(best, RUNS, sizeof best[0], cmp_d);
  return best[RUNS / 2];
}

/* Stream decode of a recorded byte stream (chunks of 64 bytes, as a UART
 * DMA ring delivers them) plus the typed decode of each message. */
static double bench_decode(rs_framing_t f, bool typed) {
  size_t len = 0;
  for (uint32_t i = 0; i < NMSG; ++i) {
    size_t n = 0;
    (void)rs_frame_encode(f, &g_msgs[i], g_bytes + len, sizeof g_bytes - len, &n);
    len += n;
  }
  double best[RUNS];
  for (int r = 0; r < RUNS; ++r) {
    size_t done = 0;
    const double t0 = now_s();
    double t1;
    do {
      rs_stream_t s;
      (void)rs_stream_init(&s, f);
      rs_msg_t out[8];
      size_t pos = 0;
      while (pos < len) {
        size_t chunk = len - pos < 64u ? len - pos : 64u;
        size_t off = 0;
        while (off < chunk) {
          size_t used = 0, k = 0;
          (void)rs_stream_feed(&s, g_bytes + pos + off, chunk - off, out, 8, &used, &k);
          if (typed) {
            for (size_t i = 0; i < k; ++i) {
              rs_motion_state_t ms;
              if (rs_dec_all_values_1(&out[i], &ms) == RS_OK) g_sink += rs_f32_to_bits(ms.position_deg);
            }
          }
          off += used;
        }
        pos += chunk;
      }
      if (s.stats.msgs_ok != NMSG) {
        fprintf(stderr, "bench: decoder lost messages (%" PRIu32 " of %u)\n", s.stats.msgs_ok, NMSG);
        exit(1);
      }
      done += NMSG;
      t1 = now_s();
    } while (t1 - t0 < 0.2);
    best[r] = (double)done / (t1 - t0);
  }
  qsort(best, RUNS, sizeof best[0], cmp_d);
  return best[RUNS / 2];
}

static void row(const char *what, double mps) {
  printf("%-44s %12.0f msg/s  %9.1f ns/msg  %8.0fx the 12,000 msg/s needed\n", what, mps, 1e9 / mps,
         mps / NEED_MSG_PER_S);
}

int main(void) {
  build_msgs();
  printf("rs485_proto throughput (median of %d runs; 500 Hz x 24 msg = 12,000 msg/s)\n", RUNS);
  row("encode 0x14 + raw frame", bench_encode(RS_FRAMING_RAW));
  row("encode 0x14 + framed (CRC-16)", bench_encode(RS_FRAMING_FRAMED));
  row("stream decode raw (64-byte chunks)", bench_decode(RS_FRAMING_RAW, false));
  row("stream decode framed (64-byte chunks)", bench_decode(RS_FRAMING_FRAMED, false));
  row("stream decode raw + typed 0x15 decode", bench_decode(RS_FRAMING_RAW, true));
  row("stream decode framed + typed 0x15 decode", bench_decode(RS_FRAMING_FRAMED, true));
  return g_sink == 0xFFFFFFFFu ? 1 : 0;
}
