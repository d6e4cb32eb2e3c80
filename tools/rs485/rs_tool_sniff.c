/* rs_tool_sniff.c - counting what a listener sees on the bus: messages per
 * ID, commands paired with their documented replies, reply gaps, and the
 * detection score of a framing (rs485-sniff --framing/--baud auto). */
#include "rs_tool.h"

#include <inttypes.h>
#include <string.h>

bool rs_sniff_expected(uint16_t cmd, uint16_t out[RS_PLAN_MAX_REPLIES], size_t *n_out, size_t *n_required) {
  /* Only pairs the public sources state (docs/protocol.md); anything else is
   * counted as "no known reply" so the summary shows what is not known. */
  size_t n = 0, req = 0;
  switch (cmd) {
    case RS_CMD_GET_ACTUALPOSITION: out[n++] = RS_CMD_SEND_ACTUALPOSITION; req = 1; break;
    case RS_CMD_GET_POSITION_COMMAND: out[n++] = RS_CMD_SEND_POSITION_CURRENT; req = 1; break;
    case RS_CMD_GET_POSITION_COMMAND_ALL_VALUES:
      /* 0x17 comes only with the extended answer (a flag whose word is not public). */
      out[n++] = RS_CMD_SEND_ALL_VALUES_1;
      out[n++] = RS_CMD_SEND_ALL_VALUES_2;
      out[n++] = RS_CMD_SEND_ALL_VALUES_3;
      req = 2;
      break;
    case RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND: out[n++] = RS_CMD_SEND_ALL_VALUES_1; req = 1; break;
    case RS_CMD_GET_TORQUE_VALIDATION_REQUEST: out[n++] = RS_CMD_SEND_TORQUE_VALIDATION; req = 1; break;
    case RS_CMD_SWITCH_CONTROL_MODE_REQUEST: out[n++] = RS_CMD_SWITCH_CONTROL_MODE_REPLY; req = 1; break;
    case RS_CMD_SEND_TORQUE_CONFIG_SAFETY: out[n++] = RS_CMD_ACK; req = 1; break;
    default: break;
  }
  *n_out = n;
  *n_required = req;
  return n > 0;
}

void rs_sniff_init(rs_sniff_t *z) { memset(z, 0, sizeof *z); }

static void count_id(rs_sniff_t *z, uint16_t cmd) {
  for (size_t i = 0; i < z->n_ids; ++i) {
    if (z->id[i] == cmd) {
      z->id_count[i]++;
      return;
    }
  }
  if (z->n_ids == RS_SNIFF_MAX_IDS) {
    z->other_ids++;
    return;
  }
  /* Keep the table sorted by ID for the summary. */
  size_t at = z->n_ids;
  while (at > 0 && z->id[at - 1] > cmd) {
    z->id[at] = z->id[at - 1];
    z->id_count[at] = z->id_count[at - 1];
    --at;
  }
  z->id[at] = cmd;
  z->id_count[at] = 1;
  z->n_ids++;
}

/* A pending command is done with: answered or not. */
static void settle(rs_sniff_t *z, rs_sniff_pending_t *p) {
  if (p->active && p->known) {
    if (p->next >= p->n_req) z->answered++;
    else z->unanswered++;
  }
  p->active = false;
}

static void record_gap(rs_sniff_t *z, const rs_sniff_pending_t *p, uint64_t t_us, uint64_t chunk) {
  if (chunk == p->chunk || t_us <= p->t_us) {
    z->gap_same_read++;
    return;
  }
  const uint64_t g = t_us - p->t_us;
  if (z->gap_n == 0 || g < z->gap_min_us) z->gap_min_us = g;
  if (g > z->gap_max_us) z->gap_max_us = g;
  z->gap_sum_us += g;
  z->gap_n++;
  uint64_t bin = g / RS_SNIFF_GAP_BIN_US;
  if (bin >= RS_SNIFF_GAP_BINS) bin = RS_SNIFF_GAP_BINS - 1u;
  z->gap_hist[bin]++;
}

void rs_sniff_msg(rs_sniff_t *z, const rs_msg_t *m, uint64_t t_us, uint64_t chunk) {
  count_id(z, m->cmd);
  if (rs_addr_is_host(m->src) && rs_addr_is_actuator(m->dst)) {
    z->commands++;
    rs_sniff_pending_t *p = &z->pend[m->dst - RS_ADDR_JOINT_FIRST];
    settle(z, p);
    size_t n = 0, req = 0;
    p->known = rs_sniff_expected(m->cmd, p->exp, &n, &req);
    if (!p->known) z->no_known_reply++;
    p->active = true;
    p->cmd = m->cmd;
    p->t_us = t_us;
    p->chunk = chunk;
    p->next = 0;
    p->n_exp = (uint8_t)n;
    p->n_req = (uint8_t)req;
    return;
  }
  if (!rs_addr_is_actuator(m->src) || !rs_addr_is_host(m->dst)) return;
  z->replies++;
  rs_sniff_pending_t *p = &z->pend[m->src - RS_ADDR_JOINT_FIRST];
  if (!p->active || !p->known || p->next >= p->n_exp) {
    z->replies_unmatched++;
    return;
  }
  const bool nack = m->cmd == RS_CMD_NACK;
  if (!nack && m->cmd != p->exp[p->next]) {
    z->replies_unmatched++;
    return;
  }
  if (p->next == 0) record_gap(z, p, t_us, chunk);
  z->replies_matched++;
  if (nack) {
    /* A refusal ends the exchange: no further replies are due. */
    z->nacks++;
    p->next = p->n_req;
    settle(z, p);
    return;
  }
  p->next++;
  if (p->next == p->n_exp) settle(z, p);
}

void rs_sniff_close(rs_sniff_t *z) {
  for (size_t i = 0; i < RS_SNIFF_ADDRS; ++i) settle(z, &z->pend[i]);
}

uint64_t rs_sniff_gap_percentile_us(const rs_sniff_t *z, unsigned pct) {
  if (z->gap_n == 0) return 0;
  const uint64_t want = ((uint64_t)z->gap_n * pct + 99u) / 100u;
  uint64_t acc = 0;
  for (size_t b = 0; b < RS_SNIFF_GAP_BINS; ++b) {
    acc += z->gap_hist[b];
    if (acc >= want && acc > 0) return (uint64_t)(b + 1u) * RS_SNIFF_GAP_BIN_US;
  }
  return (uint64_t)RS_SNIFF_GAP_BINS * RS_SNIFF_GAP_BIN_US;
}

void rs_sniff_summary(FILE *f, const rs_stream_stats_t *st, const rs_sniff_t *z, uint64_t t_us, bool json) {
  const uint64_t mean = z->gap_n ? z->gap_sum_us / z->gap_n : 0;
  const uint64_t p50 = rs_sniff_gap_percentile_us(z, 50), p99 = rs_sniff_gap_percentile_us(z, 99);
  const uint64_t gmin = z->gap_n ? z->gap_min_us : 0;
  if (!json) {
    fprintf(f, "# at %" PRIu64 ".%06" PRIu64 " s\n", t_us / 1000000u, t_us % 1000000u);
    rs_tool_summary(f, st, false);
    fprintf(f, "# ids:");
    for (size_t i = 0; i < z->n_ids; ++i)
      fprintf(f, " %04x %s %" PRIu32 ";", (unsigned)z->id[i], rs_cmd_name(z->id[i]), z->id_count[i]);
    fprintf(f, " other %" PRIu32 "\n", z->other_ids);
    fprintf(f,
            "# pairs: commands %" PRIu32 " answered %" PRIu32 " unanswered %" PRIu32 " no_known_reply %" PRIu32
            " replies %" PRIu32 " matched %" PRIu32 " unmatched %" PRIu32 " nacks %" PRIu32 "\n",
            z->commands, z->answered, z->unanswered, z->no_known_reply, z->replies, z->replies_matched,
            z->replies_unmatched, z->nacks);
    fprintf(f,
            "# reply gaps (command read -> first reply read): resolved %" PRIu32 " min %" PRIu64 " us p50 %" PRIu64
            " us p99 %" PRIu64 " us max %" PRIu64 " us mean %" PRIu64 " us; same read %" PRIu32
            " (below the reads' resolution)\n",
            z->gap_n, gmin, p50, p99, z->gap_max_us, mean, z->gap_same_read);
    return;
  }
  fprintf(f,
          "{\"t_us\":%" PRIu64 ",\"summary\":{\"bytes\":%" PRIu32 ",\"messages\":%" PRIu32 ",\"skipped\":%" PRIu32
          ",\"resyncs\":%" PRIu32 ",\"implausible\":%" PRIu32 ",\"crc_failures\":%" PRIu32 ",\"bad_length\":%" PRIu32
          ",\"truncated\":%" PRIu32 ",\"ids\":[",
          t_us, st->bytes_in, st->msgs_ok, st->bytes_skipped, st->resyncs, st->implausible, st->crc_failures,
          st->bad_length, st->truncated);
  for (size_t i = 0; i < z->n_ids; ++i)
    fprintf(f, "%s{\"cmd\":%u,\"name\":\"%s\",\"n\":%" PRIu32 "}", i ? "," : "", (unsigned)z->id[i],
            rs_cmd_name(z->id[i]), z->id_count[i]);
  fprintf(f,
          "],\"other_ids\":%" PRIu32 ",\"pairs\":{\"commands\":%" PRIu32 ",\"answered\":%" PRIu32
          ",\"unanswered\":%" PRIu32 ",\"no_known_reply\":%" PRIu32 ",\"replies\":%" PRIu32 ",\"matched\":%" PRIu32
          ",\"unmatched\":%" PRIu32 ",\"nacks\":%" PRIu32 "},\"reply_gap_us\":{\"resolved\":%" PRIu32
          ",\"min\":%" PRIu64 ",\"p50\":%" PRIu64 ",\"p99\":%" PRIu64 ",\"max\":%" PRIu64 ",\"mean\":%" PRIu64
          ",\"same_read\":%" PRIu32 "}}}\n",
          z->other_ids, z->commands, z->answered, z->unanswered, z->no_known_reply, z->replies, z->replies_matched,
          z->replies_unmatched, z->nacks, z->gap_n, gmin, p50, p99, z->gap_max_us, mean, z->gap_same_read);
}

void rs_scorer_init(rs_scorer_t *sc, rs_framing_t framing) { (void)rs_stream_init(&sc->s, framing); }

void rs_scorer_feed(rs_scorer_t *sc, const uint8_t *p, size_t n) {
  rs_msg_t m;
  for (size_t i = 0; i < n; ++i) (void)rs_stream_push(&sc->s, p[i], &m);
}

void rs_scorer_idle(rs_scorer_t *sc) { rs_stream_idle(&sc->s); }

uint32_t rs_scorer_bytes(const rs_scorer_t *sc) { return sc->s.stats.bytes_in; }

uint32_t rs_scorer_permille(const rs_scorer_t *sc) {
  const rs_stream_stats_t *st = &sc->s.stats;
  if (st->bytes_in == 0) return 0;
  const uint64_t good = (uint64_t)st->msgs_ok * rs_frame_size(sc->s.framing);
  const uint64_t pm = good * 1000u / st->bytes_in;
  return (uint32_t)(pm > 1000u ? 1000u : pm);
}
