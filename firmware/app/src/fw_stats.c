#include "fw_stats.h"

#include <math.h>
#include <string.h>

#include "jaco/core_math.h"

void fw_hist_reset(fw_hist *h)
{
  memset(h, 0, sizeof *h);
  h->min_ns = INT64_MAX;
}

void fw_hist_add(fw_hist *h, int64_t ns)
{
  if (ns < 0) {
    ns = 0;
  }
  int64_t us = ns / 1000;
  if (us < (int64_t)FW_HIST_FINE_BINS) {
    h->bin[us]++;
  } else if (us < (int64_t)FW_HIST_FINE_BINS + (int64_t)FW_HIST_COARSE_BINS * 1000) {
    h->bin[FW_HIST_FINE_BINS + (uint32_t)((us - (int64_t)FW_HIST_FINE_BINS) / 1000)]++;
  } else {
    h->overflow++;
  }
  h->n++;
  h->sum_ns += (double)ns;
  if (ns > h->max_ns) {
    h->max_ns = ns;
  }
  if (ns < h->min_ns) {
    h->min_ns = ns;
  }
}

int64_t fw_hist_quantile_ns(const fw_hist *h, double q)
{
  if (h->n == 0) {
    return 0;
  }
  /* Smallest bin whose cumulative count reaches ceil(q n); the bin's upper
   * edge (capped by the observed max), so a quantile never under-reports. */
  uint64_t rank = (uint64_t)ceil(q * (double)h->n);
  if (rank < 1) {
    rank = 1;
  }
  uint64_t acc = 0;
  for (uint32_t i = 0; i < FW_HIST_BINS; i++) {
    acc += h->bin[i];
    if (acc >= rank) {
      int64_t edge = i < FW_HIST_FINE_BINS
                         ? ((int64_t)i + 1) * 1000
                         : ((int64_t)FW_HIST_FINE_BINS + ((int64_t)(i - FW_HIST_FINE_BINS) + 1) * 1000) * 1000;
      return edge < h->max_ns ? edge : h->max_ns;
    }
  }
  return h->max_ns;
}

void fw_stats_reset(fw_stats *s)
{
  memset(s, 0, sizeof *s);
  fw_hist_reset(&s->period);
  fw_hist_reset(&s->compute);
  fw_hist_reset(&s->wake_late);
  fw_hist_reset(&s->cycle_busy);
}

static double norm3f(const float v[3])
{
  return sqrt((double)v[0] * (double)v[0] + (double)v[1] * (double)v[1] + (double)v[2] * (double)v[2]);
}

static void add_teleop(fw_tp_stats *t, const jc_cycle_record *r)
{
  const uint8_t mode = r->tp_mode < 4u ? r->tp_mode : 0u;
  if (t->cycles > 0 && mode != t->mode) {
    if (t->transitions < FW_TP_TRANSITION_LOG) {
      t->log[t->transitions].cycle = r->cycle;
      t->log[t->transitions].from = t->mode;
      t->log[t->transitions].to = mode;
    }
    t->transitions++;
  }
  t->mode = mode;
  t->cycles++;
  t->mode_cycles[mode]++;
  const unsigned f = r->tp_flags;
  for (unsigned b = 0; b < FW_TP_FLAG_BITS; b++) {
    t->flag_cycles[b] += (f >> b) & 1u;
  }
  const double v = norm3f(r->tp_v_m_s), w = norm3f(r->tp_w_rad_s);
  if (v > t->v_max_m_s) t->v_max_m_s = v;
  if (w > t->w_max_rad_s) t->w_max_rad_s = w;
}

void fw_stats_add_record(fw_stats *s, const jc_cycle_record *r)
{
  s->cycles_total++;
  s->limit_flags_seen |= r->limit_flags;
  /* Every cycle with a teleop reference, as published on JACO_FW_TELEOP (the one that
   * begins the stop included). */
  if (r->tp_active) {
    add_teleop(&s->tp, r);
  }
  if (r->state != JC_STATE_RUNNING) {
    return;
  }
  s->cycles_running++;
  if (r->period_ns > 0) {
    fw_hist_add(&s->period, r->period_ns);
  }
  fw_hist_add(&s->compute, r->compute_ns);
  for (unsigned j = 0; j < JC_NJ; j++) {
    double e = (r->q_ref_rad[j] - r->q_rad[j]) * JC_RAD2DEG;
    s->err_sq_sum_deg2[j] += e * e;
    if (fabs(e) > s->err_max_deg[j]) {
      s->err_max_deg[j] = fabs(e);
    }
    if (fabs(r->tau_cmd_Nm[j]) > s->tau_abs_max_Nm[j]) {
      s->tau_abs_max_Nm[j] = fabs(r->tau_cmd_Nm[j]);
    }
  }
}

static void print_hist(FILE *f, const char *name, const fw_hist *h, bool with_999)
{
  if (h->n == 0) {
    fprintf(f, "%-22s no samples\n", name);
    return;
  }
  fprintf(f, "%-22s p50 %8.1f  p99 %8.1f", name, (double)fw_hist_quantile_ns(h, 0.5) / 1e3,
          (double)fw_hist_quantile_ns(h, 0.99) / 1e3);
  if (with_999) {
    fprintf(f, "  p99.9 %8.1f", (double)fw_hist_quantile_ns(h, 0.999) / 1e3);
  }
  fprintf(f, "  max %8.1f  mean %8.1f us  (n=%llu)\n", (double)h->max_ns / 1e3,
          h->sum_ns / (double)h->n / 1e3, (unsigned long long)h->n);
}

void fw_stats_print(const fw_stats *s, bool realtime, FILE *f)
{
  fprintf(f, "tracking error over %llu RUNNING cycles (q_ref - q, deg):\n",
          (unsigned long long)s->cycles_running);
  fprintf(f, "  joint        RMS        max   |tau_cmd|max Nm\n");
  for (unsigned j = 0; j < JC_NJ; j++) {
    double rms = s->cycles_running ? sqrt(s->err_sq_sum_deg2[j] / (double)s->cycles_running) : 0.0;
    fprintf(f, "  %u      %9.4f  %9.4f   %8.3f\n", j + 1, rms, s->err_max_deg[j], s->tau_abs_max_Nm[j]);
  }
  print_hist(f, "cycle period", &s->period, true);
  print_hist(f, "compute", &s->compute, true);
  if (realtime) {
    print_hist(f, "wake-up latency", &s->wake_late, true);
    print_hist(f, "slot start -> done", &s->cycle_busy, true);
    fprintf(f, "deadline misses        %llu of %llu cycles (work ended after the next slot)\n",
            (unsigned long long)s->deadline_misses, (unsigned long long)s->cycles_total);
  } else {
    fprintf(f, "deadline misses        n/a (lockstep: paced by the bus, period is wall time)\n");
  }
}
