/* jaco-fw statistics: fixed-size histograms and per-joint tracking error,
 * updated on the cycle thread (no allocation, O(1) per cycle), printed once
 * at the end. */
#ifndef JACO_FW_STATS_H
#define JACO_FW_STATS_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "jaco/runtime.h"

#ifdef __cplusplus
extern "C" {
#endif

/* 1 us bins up to 20 ms, then 1 ms bins up to 1 s; longer samples go to the
 * overflow count (and max). An MCU build sets fewer (firmware/mcu: RAM). */
#ifndef FW_HIST_FINE_BINS
#define FW_HIST_FINE_BINS 20000u
#endif
#ifndef FW_HIST_COARSE_BINS
#define FW_HIST_COARSE_BINS 980u
#endif
#define FW_HIST_BINS (FW_HIST_FINE_BINS + FW_HIST_COARSE_BINS)

typedef struct fw_hist {
  uint32_t bin[FW_HIST_BINS];
  uint64_t n;
  uint64_t overflow;
  int64_t max_ns;
  int64_t min_ns;
  double sum_ns;
} fw_hist;

void fw_hist_reset(fw_hist *h);
void fw_hist_add(fw_hist *h, int64_t ns);
/* Value in ns at quantile q (0..1): the upper edge of its bin (1 us below 20 ms,
 * 1 ms above), capped by the maximum; max_ns if it falls in the overflow. */
int64_t fw_hist_quantile_ns(const fw_hist *h, double q);

/* Teleoperation (records with tp_active): modes of Fig 6.4 and the generator's flags. */
#define FW_TP_TRANSITION_LOG 16u
#define FW_TP_FLAG_BITS 16u
typedef struct fw_tp_stats {
  uint64_t cycles;                /* cycles with a teleop reference (tp_active) */
  uint64_t mode_cycles[4];        /* per jc_tp_mode */
  uint32_t transitions;
  uint8_t mode;                   /* of the last such cycle */
  struct { uint64_t cycle; uint8_t from, to; } log[FW_TP_TRANSITION_LOG]; /* the first ones */
  uint64_t flag_cycles[FW_TP_FLAG_BITS]; /* cycles with JC_TP_F_* bit b set */
  double v_max_m_s, w_max_rad_s;  /* largest |v_ref|, |w_ref| */
} fw_tp_stats;

typedef struct fw_stats {
  fw_hist period;         /* cycle start to cycle start, RUNNING cycles */
  fw_hist compute;        /* replies collected -> commands written */
  fw_hist wake_late;      /* realtime: wake-up after the slot start */
  fw_hist cycle_busy;     /* realtime: slot start -> end of the cycle's work */
  uint64_t deadline_misses;   /* realtime: the cycle's work ended after the next slot */
  uint64_t cycles_total;
  uint64_t cycles_running;
  double err_sq_sum_deg2[JC_NJ];
  double err_max_deg[JC_NJ];
  double tau_abs_max_Nm[JC_NJ];
  uint32_t limit_flags_seen;  /* OR of the final check's flags */
  fw_tp_stats tp;
} fw_stats;

void fw_stats_reset(fw_stats *s);

/* One cycle's record (RUNNING cycles feed the tracking statistics). */
void fw_stats_add_record(fw_stats *s, const jc_cycle_record *r);

/* The summary block printed at the end of a run. */
void fw_stats_print(const fw_stats *s, bool realtime, FILE *f);

#ifdef __cplusplus
}
#endif
#endif
