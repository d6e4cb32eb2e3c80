/* The fingers 0x16..0x18 in the cycle (jc_config.fingers): one finger a RUN cycle rides in
 * the torque write through the bus master's extra slot (jaco/actuator.h, rule 6). The hand
 * never faults the arm: a finger that stops answering is flagged lost and keeps being
 * asked, a reply that fails the check is counted and not believed. */
#include <string.h>

#include "runtime_internal.h"

/* A reading this far outside the configured range is not a finger position: the fingers'
 * own position loop overshoots a little, a flipped bit or a lying actuator does not stop
 * at a few degrees. */
#define RT_FINGER_RANGE_SLACK_DEG 5.0

static double clamp_range(const jc_runtime *rt, double x) {
  const double lo = rt->cfg.teleop.finger_min_deg, hi = rt->cfg.teleop.finger_max_deg;
  return x < lo ? lo : (x > hi ? hi : x);
}

/* What finger k is told to hold: the teleop reference once the generator knows the finger,
 * else the position it first reported. Whatever the reference says, the command stays in
 * the range and finite: the arm is never commanded outside its limits. */
static double finger_command_deg(const jc_runtime *rt, unsigned k) {
  const jc_rt_finger_data *f = &rt->fing;
  double ref = f->cmd_deg[k];
  if (rt->ctl.teleop_on && (rt->ctl.tp.finger_known & (1u << k)) != 0u) ref = rt->ctl.tp.finger_ref_deg[k];
  if (!jcu_is_finite(ref)) ref = jcu_is_finite(f->cmd_deg[k]) ? f->cmd_deg[k] : f->pos_deg[k];
  return clamp_range(rt, ref);
}

void jc_rt_fingers_queue(jc_runtime *rt) {
  jc_rt_finger_data *f = &rt->fing;
  const unsigned k = f->rr < JC_TP_NFINGERS ? f->rr : 0u;
  f->rr = (uint8_t)((k + 1u) % JC_TP_NFINGERS);
  const uint8_t addr = (uint8_t)(RS_ADDR_FINGER_FIRST + k);
  rs_msg_t m;
  uint16_t expect;
  if ((f->known_mask & (1u << k)) == 0u) {
    /* Until it has said where it is, a finger is only asked (0x01 -> 0x02). */
    if (rs_enc_get_actual_position(&m, addr) != RS_OK) return;
    expect = RS_CMD_SEND_ACTUALPOSITION;
  } else {
    rs_position_cmd_t v;
    memset(&v, 0, sizeof(v));
    const double cmd = finger_command_deg(rt, k);
    v.position_deg = (float)cmd;
    if (rs_enc_position_cmd(&m, addr, &v) != RS_OK) return;
    f->cmd_deg[k] = cmd;
    expect = RS_CMD_SEND_POSITION_CURRENT;
  }
  /* A refusal here would be a bug of this file (the message is ours); the finger then
   * simply misses this cycle. */
  (void)jc_bm_set_extra(&rt->bm, &m, expect);
}

/* The reply's position if it passes the check (all words finite, position within the
 * range + the slack), else false. 0x11 is read exactly like 0x02. */
static bool read_reply(const jc_runtime *rt, const rs_msg_t *m, double *pos_deg) {
  rs_motion_state_t ms;
  const rs_status_t st = m->cmd == RS_CMD_SEND_POSITION_CURRENT ? rs_dec_position_current(m, &ms)
                                                                : rs_dec_actual_position(m, &ms);
  if (st != RS_OK || ms.nonfinite_mask != 0u) return false;
  const double p = (double)ms.position_deg;
  if (p < rt->cfg.teleop.finger_min_deg - RT_FINGER_RANGE_SLACK_DEG ||
      p > rt->cfg.teleop.finger_max_deg + RT_FINGER_RANGE_SLACK_DEG)
    return false;
  *pos_deg = p;
  return true;
}

void jc_rt_fingers_collect(jc_runtime *rt) {
  const uint8_t addr = jc_bm_extra_addr(&rt->bm);
  if (!rs_addr_is_finger(addr)) return;
  jc_rt_finger_data *f = &rt->fing;
  const unsigned k = (unsigned)(addr - RS_ADDR_FINGER_FIRST);
  const uint8_t bit = (uint8_t)(1u << k);
  const rs_msg_t *m = jc_bm_extra_reply(&rt->bm);
  double pos = 0.0;
  bool ok = false;
  if (m != NULL) {
    ok = read_reply(rt, m, &pos);
    /* Not believed, and counted as missing too, as a joint's implausible reply is: a
     * finger that keeps lying ends up lost like one that keeps silent. */
    if (!ok) f->rejected[k]++;
  }
  if (!ok) {
    f->missing[k]++;
    f->consecutive_missing[k]++;
    f->replied_mask = (uint8_t)(f->replied_mask & ~bit);
    if (f->consecutive_missing[k] >= rt->cfg.finger_lost_misses) f->lost_mask = (uint8_t)(f->lost_mask | bit);
    return;
  }
  f->pos_deg[k] = pos;
  f->consecutive_missing[k] = 0u;
  f->replied_mask = (uint8_t)(f->replied_mask | bit);
  f->lost_mask = (uint8_t)(f->lost_mask & ~bit);
  if ((f->known_mask & bit) == 0u) {
    /* First position: it is what the finger holds until the generator says otherwise. */
    f->known_mask = (uint8_t)(f->known_mask | bit);
    f->cmd_deg[k] = clamp_range(rt, pos);
    jc_tp_set_finger_measured(&rt->ctl.tp, k, pos);
  }
}
