/* Bus master: one exchange at a time, replies matched by source, plan and time
 * (the tagging rules are in jaco/actuator.h). */
#include <string.h>

#include "jaco/actuator.h"

/* A babbling bus must not keep the drain forever: at most this many reads
 * (x 256 bytes) per drain; what is left is still decoded by the next call. */
#define DRAIN_MAX_READS 16

/* One read through the seam; a count above the buffer is a port bug and is
 * treated as an error rather than trusted. */
static int32_t bus_read(jc_bus_master *bm, int64_t deadline_ns) {
  int32_t n = bm->bus.read(bm->bus.ctx, bm->rxbuf, sizeof(bm->rxbuf), deadline_ns);
  if (n > (int32_t)sizeof(bm->rxbuf)) n = -1;
  if (n < 0) bm->io_errors++;
  return n;
}

jc_act_status jc_bm_init(jc_bus_master *bm, const jc_bus *bus, const jc_clock *clock,
                         rs_framing_t framing, const rs_codec_cfg_t *codec,
                         int64_t min_reply_latency_ns) {
  if (bm == NULL || bus == NULL || clock == NULL || bus->write == NULL || bus->read == NULL ||
      clock->now_ns == NULL)
    return JC_ACT_ERR_NULL;
  memset(bm, 0, sizeof(*bm));
  bm->bus = *bus;
  bm->clock = *clock;
  bm->framing = framing;
  if (codec != NULL) {
    bm->codec = *codec;
  } else {
    rs_codec_cfg_default(&bm->codec);
  }
  if (rs_codec_cfg_check(&bm->codec) != RS_OK || min_reply_latency_ns < 0) return JC_ACT_ERR_CONFIG;
  bm->min_reply_latency_ns = min_reply_latency_ns;
  if (rs_stream_init(&bm->rx, framing) != RS_OK) return JC_ACT_ERR_CONFIG;
  rs_plan_init(&bm->plan);
  return JC_ACT_OK;
}

void jc_bm_set_stale_repeats(jc_bus_master *bm, uint32_t n) {
  if (bm != NULL) bm->stale_repeats = n;
}

void jc_bm_clear_events(jc_bus_master *bm) {
  bm->error_mask = 0u;
  bm->mode_report_mask = 0u;
}

bool jc_bm_window_open(const jc_bus_master *bm) { return bm->window_open; }
int64_t jc_bm_write_ns(const jc_bus_master *bm) { return bm->write_ns; }
uint8_t jc_bm_error_mask(const jc_bus_master *bm) { return bm->error_mask; }

bool jc_bm_mode_report(const jc_bus_master *bm, unsigned joint, uint32_t *value) {
  if (joint >= JC_NJ || (bm->mode_report_mask & (1u << joint)) == 0u) return false;
  if (value != NULL) *value = bm->mode_report[joint];
  return true;
}

void jc_bm_reject_reply(jc_bus_master *bm, unsigned joint) {
  if (joint >= JC_NJ) return;
  bm->act[joint].corrupt++;
  bm->act[joint].missing++;
}

void jc_bm_count_io_error(jc_bus_master *bm) { bm->io_errors++; }

static bool expected_in_window(const jc_bus_master *bm, unsigned j, uint16_t cmd) {
  const jc_reply_set *rs = &bm->reply[j];
  for (unsigned i = 0; i < rs->n_expected; ++i) {
    int e = rs_plan_find(&bm->plan, (uint8_t)(RS_ADDR_JOINT_FIRST + j));
    if (e >= 0 && bm->plan.entry[e].reply_cmd[i] == cmd) return true;
  }
  return false;
}

/* Replies the core's exchanges ask for. */
static bool is_reply_type(uint16_t cmd) {
  switch (cmd) {
    case RS_CMD_SEND_ACTUALPOSITION:
    case RS_CMD_SEND_ALL_VALUES_1:
    case RS_CMD_SEND_ALL_VALUES_2:
    case RS_CMD_SEND_ALL_VALUES_3:
    case RS_CMD_ACK:
    case RS_CMD_NACK:
    case RS_CMD_SEND_TORQUE_VALIDATION:
      return true;
    default:
      return false;
  }
}

/* The replies the state estimate reads (rule 3b): a fresh one carries new
 * sensor noise. */
static bool is_motion_reply(uint16_t cmd) {
  return cmd == RS_CMD_SEND_ACTUALPOSITION || cmd == RS_CMD_SEND_ALL_VALUES_1 ||
         cmd == RS_CMD_SEND_POSITION_CURRENT;
}

/* Remembers m as joint j's last motion reply; true if it is the stale_repeats-th
 * (or later) byte-identical repeat in a row. */
static bool is_stale_repeat(jc_bus_master *bm, unsigned j, const rs_msg_t *m) {
  if (bm->have_last_motion[j] && rs_msg_equal(&bm->last_motion[j], m)) {
    if (bm->repeat_run[j] < UINT32_MAX) bm->repeat_run[j]++;
  } else {
    bm->repeat_run[j] = 0u;
    bm->last_motion[j] = *m;
    bm->have_last_motion[j] = true;
  }
  return bm->stale_repeats > 0u && bm->repeat_run[j] >= bm->stale_repeats;
}

/* The reply slot a message fills: a NACK answers the request an ACK would. */
static uint16_t slot_cmd(uint16_t cmd) { return cmd == RS_CMD_NACK ? (uint16_t)RS_CMD_ACK : cmd; }

/* A message from the address the extra slot asked (tagging rule 6): it fills the slot
 * or is counted there, never in a joint's counters. */
static void on_extra_msg(jc_bus_master *bm, const rs_msg_t *m, bool in_window, int64_t t_ns) {
  jc_bm_extra *x = &bm->extra;
  if (m->cmd == RS_CMD_REPORT_ERROR) {
    x->count.errors++;
    return;
  }
  if (!in_window || t_ns < bm->write_ns + bm->min_reply_latency_ns || m->cmd != x->expect_cmd) {
    x->count.late++;
    return;
  }
  if (x->got) {
    if (rs_msg_equal(&x->reply, m)) {
      x->count.duplicates++;
    } else {
      if (!x->conflict) x->count.conflicts++;
      x->conflict = true;
    }
    return;
  }
  x->reply = *m;
  x->got = true;
}

/* One decoded message. in_window: an exchange is open and the message is not
 * being drained. */
static void on_msg(jc_bus_master *bm, const rs_msg_t *m, bool in_window, int64_t t_ns) {
  if (m->src == RS_ADDR_HOST) return; /* our own frame echoed by a half-duplex dongle */
  if (bm->extra.addr != 0u && m->src == bm->extra.addr && m->dst == RS_ADDR_HOST) {
    on_extra_msg(bm, m, in_window, t_ns);
    return;
  }
  if (!rs_addr_is_joint(m->src) || m->dst != RS_ADDR_HOST) {
    bm->unattributed++;
    return;
  }
  const unsigned j = (unsigned)(m->src - RS_ADDR_JOINT_FIRST);
  jc_act_counters *c = &bm->act[j];

  if (m->cmd == RS_CMD_REPORT_ERROR) {
    rs_error_report_t er;
    c->errors++;
    bm->error_mask |= (uint8_t)(1u << j);
    bm->error_type[j] = rs_dec_error_report(m, &er) == RS_OK ? er.error_type : 0xFFFFFFFFu;
    return;
  }
  const bool expected = in_window && expected_in_window(bm, j, slot_cmd(m->cmd));
  if (m->cmd == RS_CMD_SWITCH_CONTROL_MODE_REPLY && !expected) {
    /* Unsolicited mode report: the actuator changed mode by itself. */
    rs_switch_mode_reply_t mr;
    bm->mode_report_mask |= (uint8_t)(1u << j);
    bm->mode_report[j] = rs_dec_switch_mode_reply(m, &mr) == RS_OK ? mr.value_raw : 0u;
    return;
  }
  if (!in_window || t_ns < bm->write_ns + bm->min_reply_latency_ns) {
    c->late++;
    return;
  }
  jc_reply_set *rs = &bm->reply[j];
  if (rs->n_expected == 0u) { /* not asked in this exchange: a leftover */
    c->late++;
    return;
  }
  if (!expected) {
    /* A reply type some other exchange asks for (0x15 after the window moved on
     * to a 0x204, ...) is a leftover: late. Anything else is corrupt. */
    if (is_reply_type(m->cmd)) {
      c->late++;
    } else {
      c->corrupt++;
    }
    return;
  }
  if (rs_msg_nonfinite_mask(m, 0x0Fu) != 0u && m->cmd != RS_CMD_SEND_ALL_VALUES_3 &&
      m->cmd != RS_CMD_SEND_ALL_VALUES_2)
    c->nonfinite++;
  /* Expected type (the order between an actuator's own replies is not relied
   * upon). A second copy in one window is an anomaly, not an overwrite (rule 3). */
  for (unsigned k = 0; k < rs->n_got; ++k) {
    if (slot_cmd(rs->msg[k].cmd) != slot_cmd(m->cmd)) continue;
    if (rs_msg_equal(&rs->msg[k], m)) {
      c->duplicates++;
      return;
    }
    if (!rs->conflict) c->conflicts++;
    rs->conflict = true;
    if (slot_cmd(m->cmd) == RS_CMD_ACK && (m->cmd == RS_CMD_NACK || rs->msg[k].cmd == RS_CMD_NACK)) {
      /* A refusal is never dropped: the NACK stands for the slot. */
      if (m->cmd == RS_CMD_NACK) rs->msg[k] = *m;
    } else {
      rs->unusable |= (uint8_t)(1u << k);
    }
    rs->complete = rs->n_got == rs->n_expected && rs->unusable == 0u;
    return;
  }
  const unsigned k = rs->n_got++;
  rs->msg[k] = *m;
  if (is_motion_reply(m->cmd) && is_stale_repeat(bm, j, m)) {
    c->stale++;
    rs->stale = true;
    rs->unusable |= (uint8_t)(1u << k);
  }
  rs->complete = rs->n_got == rs->n_expected && rs->unusable == 0u;
}

static void feed(jc_bus_master *bm, const uint8_t *buf, size_t n, bool in_window, int64_t t_ns) {
  rs_msg_t out[8];
  size_t off = 0;
  while (off < n) {
    size_t used = 0, n_out = 0;
    if (rs_stream_feed(&bm->rx, buf + off, n - off, out, 8, &used, &n_out) != RS_OK) break;
    for (size_t i = 0; i < n_out; ++i) on_msg(bm, &out[i], in_window, t_ns);
    if (used == 0 && n_out == 0) break;
    off += used;
  }
}

jc_act_status jc_bm_drain(jc_bus_master *bm) {
  for (int i = 0; i < DRAIN_MAX_READS; ++i) {
    int64_t now = bm->clock.now_ns(bm->clock.ctx);
    int32_t n = bus_read(bm, now);
    if (n < 0) return JC_ACT_ERR_IO;
    if (n == 0) return JC_ACT_OK;
    feed(bm, bm->rxbuf, (size_t)n, false, now);
  }
  return JC_ACT_OK;
}

jc_act_status jc_bm_exchange(jc_bus_master *bm, const rs_msg_t msgs[JC_NJ], uint8_t send_mask,
                             const uint16_t *expect_cmd, uint8_t n_expect) {
  if (bm == NULL || msgs == NULL || (n_expect > 0u && expect_cmd == NULL)) return JC_ACT_ERR_NULL;
  if (n_expect > JC_ACT_MAX_REPLIES) return JC_ACT_ERR_CONFIG;
  uint16_t each[JC_NJ][JC_ACT_MAX_REPLIES];
  uint8_t n_each[JC_NJ];
  memset(each, 0, sizeof(each));
  for (unsigned j = 0; j < JC_NJ; ++j) {
    for (unsigned k = 0; k < n_expect; ++k) each[j][k] = expect_cmd[k];
    n_each[j] = n_expect;
  }
  return jc_bm_exchange_each(bm, msgs, send_mask, (const uint16_t(*)[JC_ACT_MAX_REPLIES])each, n_each);
}

jc_act_status jc_bm_exchange_each(jc_bus_master *bm, const rs_msg_t msgs[JC_NJ], uint8_t send_mask,
                                  const uint16_t expect_cmd[JC_NJ][JC_ACT_MAX_REPLIES],
                                  const uint8_t n_expect[JC_NJ]) {
  if (bm == NULL || msgs == NULL || expect_cmd == NULL || n_expect == NULL) return JC_ACT_ERR_NULL;
  for (unsigned j = 0; j < JC_NJ; ++j)
    if ((send_mask & (1u << j)) != 0u && n_expect[j] > JC_ACT_MAX_REPLIES) return JC_ACT_ERR_CONFIG;
  bm->window_open = false;
  /* The slot is taken by this exchange whatever its outcome; the drain still counts the
   * last exchange's extra replies as late (rule 6). */
  jc_bm_extra *x = &bm->extra;
  const bool extra = x->queued;
  x->queued = false;
  jc_act_status st = jc_bm_drain(bm);
  x->addr = 0u;
  x->got = false;
  x->conflict = false;
  if (st != JC_ACT_OK) return st;

  rs_plan_init(&bm->plan);
  size_t len = 0;
  bool any_reply = false;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    jc_reply_set *rs = &bm->reply[j];
    rs->n_got = 0u;
    rs->complete = false;
    rs->n_expected = 0u;
    rs->unusable = 0u;
    rs->conflict = false;
    rs->stale = false;
    if ((send_mask & (1u << j)) == 0u) continue;
    const uint8_t addr = (uint8_t)(RS_ADDR_JOINT_FIRST + j);
    if (msgs[j].dst != addr || rs_msg_validate(&msgs[j]) != RS_OK) return JC_ACT_ERR_ENCODE;
    if (rs_plan_add(&bm->plan, addr, msgs[j].cmd, expect_cmd[j], n_expect[j]) != RS_OK)
      return JC_ACT_ERR_ENCODE;
    size_t fl = 0;
    if (rs_frame_encode(bm->framing, &msgs[j], bm->tx + len, sizeof(bm->tx) - len, &fl) != RS_OK)
      return JC_ACT_ERR_ENCODE;
    len += fl;
    rs->n_expected = n_expect[j];
    rs->complete = n_expect[j] == 0u;
    any_reply = any_reply || n_expect[j] > 0u;
  }
  if (extra) {
    /* After the joints: their messages and replies keep the places they have without it. */
    size_t fl = 0;
    if (rs_plan_add(&bm->plan, x->msg.dst, x->msg.cmd, &x->expect_cmd, 1u) != RS_OK ||
        rs_frame_encode(bm->framing, &x->msg, bm->tx + len, sizeof(bm->tx) - len, &fl) != RS_OK)
      return JC_ACT_ERR_ENCODE;
    len += fl;
    x->addr = x->msg.dst;
    any_reply = true;
  }
  if (len == 0u) return JC_ACT_OK;
  /* The window opens at the start of the write: the earliest a reply can
   * legitimately begin is this plus the wire time of its request. */
  bm->write_ns = bm->clock.now_ns(bm->clock.ctx);
  int32_t w = bm->bus.write(bm->bus.ctx, bm->tx, len);
  bm->writes++;
  if (w < 0 || (size_t)w != len) {
    bm->io_errors++;
    return JC_ACT_ERR_IO;
  }
  bm->window_open = any_reply;
  return JC_ACT_OK;
}

/* done: asked and complete (usable); pending: asked and not every type in yet
 * (a set with an unusable copy is settled: waiting longer cannot mend it). */
static uint8_t complete_mask(const jc_bus_master *bm, uint8_t *pending_mask) {
  uint8_t done = 0u, pending = 0u;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const jc_reply_set *rs = &bm->reply[j];
    if (rs->n_expected == 0u) continue;
    if (rs->complete) {
      done |= (uint8_t)(1u << j);
    } else if (rs->n_got < rs->n_expected) {
      pending |= (uint8_t)(1u << j);
    }
  }
  *pending_mask = pending;
  return done;
}

uint8_t jc_bm_complete(const jc_bus_master *bm) {
  uint8_t pending = 0u;
  return complete_mask(bm, &pending);
}

uint8_t jc_bm_collect(jc_bus_master *bm, int64_t deadline_ns, jc_act_status *st) {
  jc_act_status s = JC_ACT_OK;
  uint8_t pending = 0u;
  if (!bm->window_open) {
    if (st != NULL) *st = JC_ACT_ERR_STATE;
    return 0u;
  }
  for (;;) {
    (void)complete_mask(bm, &pending);
    if (pending == 0u && (bm->extra.addr == 0u || bm->extra.got)) break;
    int32_t n = bus_read(bm, deadline_ns);
    if (n < 0) {
      s = JC_ACT_ERR_IO;
      break;
    }
    if (n == 0) break; /* deadline */
    feed(bm, bm->rxbuf, (size_t)n, true, bm->clock.now_ns(bm->clock.ctx));
  }
  /* Everything already received still belongs to this window: read it
   * without waiting, so a second copy queued behind the first is judged here
   * (rule 3) rather than counted late in the next drain. */
  for (int i = 0; s == JC_ACT_OK && i < DRAIN_MAX_READS; ++i) {
    const int64_t now = bm->clock.now_ns(bm->clock.ctx);
    int32_t n = bus_read(bm, now);
    if (n < 0) {
      s = JC_ACT_ERR_IO;
    } else if (n == 0) {
      break;
    } else {
      feed(bm, bm->rxbuf, (size_t)n, true, now);
    }
  }
  bm->window_open = false;
  uint8_t done = complete_mask(bm, &pending);
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if (bm->reply[j].n_expected == 0u) continue;
    const jc_reply_set *rs = &bm->reply[j];
    jc_act_counters *c = &bm->act[j];
    c->exchanges++;
    if ((done & (1u << j)) != 0u) {
      c->consecutive_missing = 0u;
    } else {
      c->missing++;
      c->consecutive_missing++;
    }
    c->consecutive_conflicts = rs->conflict ? c->consecutive_conflicts + 1u : 0u;
    c->consecutive_stale = rs->stale && (done & (1u << j)) == 0u ? c->consecutive_stale + 1u : 0u;
  }
  if (bm->extra.addr != 0u) {
    jc_bm_extra *x = &bm->extra;
    x->count.exchanges++;
    if (!x->got || x->conflict) x->count.missing++;
  }
  if (st != NULL) *st = s;
  return done;
}

jc_act_status jc_bm_set_extra(jc_bus_master *bm, const rs_msg_t *msg, uint16_t expect_cmd) {
  if (bm == NULL || msg == NULL) return JC_ACT_ERR_NULL;
  const rs_cmd_info_t *r = rs_cmd_find(expect_cmd);
  if (!rs_addr_is_finger(msg->dst) || !rs_addr_is_host(msg->src) || rs_msg_validate(msg) != RS_OK ||
      r == NULL || r->dir == RS_DIR_TO_ACTUATOR)
    return JC_ACT_ERR_ENCODE;
  bm->extra.msg = *msg;
  bm->extra.expect_cmd = expect_cmd;
  bm->extra.queued = true;
  return JC_ACT_OK;
}

const rs_msg_t *jc_bm_extra_reply(const jc_bus_master *bm) {
  const jc_bm_extra *x = &bm->extra;
  return x->addr != 0u && !bm->window_open && x->got && !x->conflict ? &x->reply : NULL;
}

uint8_t jc_bm_extra_addr(const jc_bus_master *bm) { return bm->extra.addr; }

const jc_extra_counters *jc_bm_extra_counters(const jc_bus_master *bm) { return &bm->extra.count; }

const rs_msg_t *jc_bm_reply(const jc_bus_master *bm, unsigned joint, uint16_t cmd) {
  if (joint >= JC_NJ) return NULL;
  const jc_reply_set *rs = &bm->reply[joint];
  for (unsigned k = 0; k < rs->n_got; ++k)
    if (rs->msg[k].cmd == cmd && (rs->unusable & (1u << k)) == 0u) return &rs->msg[k];
  return NULL;
}

const jc_act_counters *jc_bm_counters(const jc_bus_master *bm, unsigned joint) {
  return joint < JC_NJ ? &bm->act[joint] : NULL;
}

void jc_bm_totals(const jc_bus_master *bm, uint32_t *missing, uint32_t *late, uint32_t *corrupt,
                  uint32_t *errors) {
  uint32_t m = 0, l = 0, c = 0, e = 0;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    m += bm->act[j].missing;
    l += bm->act[j].late;
    c += bm->act[j].corrupt;
    e += bm->act[j].errors;
  }
  if (missing) *missing = m;
  if (late) *late = l;
  if (corrupt) *corrupt = c;
  if (errors) *errors = e;
}

void jc_bm_anomaly_totals(const jc_bus_master *bm, uint32_t *duplicates, uint32_t *conflicts,
                          uint32_t *stale) {
  uint32_t d = 0, c = 0, s = 0;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    d += bm->act[j].duplicates;
    c += bm->act[j].conflicts;
    s += bm->act[j].stale;
  }
  if (duplicates) *duplicates = d;
  if (conflicts) *conflicts = c;
  if (stale) *stale = s;
}

uint32_t jc_bm_corrupt_bytes(const jc_bus_master *bm) { return rs_stream_get_stats(&bm->rx)->bytes_skipped; }
