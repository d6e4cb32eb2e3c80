/* Bus master, joint map and the seams to the OS (prefix jc_).
 *
 * Freestanding C11: no allocation, no globals, no OS. The port provides the bus
 * (bytes in, bytes out) and a clock; the core owns the protocol (rs485_proto:
 * message codecs and the streaming decoder). Everything here is driven by
 * explicit calls: nothing blocks except jc_bus.read, up to its deadline.
 *
 * Cycle tagging. The protocol has no sequence number, so a reply is tied to the
 * exchange that asked for it by time and by plan:
 *  1. jc_bm_drain() right before every write: every byte already received is
 *     decoded and each message counted as LATE for its source (its exchange's
 *     window has closed), never used as data. 0x30 and 0x204 seen there still
 *     raise their flags: an error report is never dropped.
 *  2. A message counts for the open exchange only if it arrives after
 *     write time + min_reply_latency_ns (a reply cannot be faster than its
 *     request takes on the wire), and only from a source in the plan, with the
 *     next command ID that source's expected reply list allows (in order).
 *     Anything else is counted (late / corrupt) and ignored.
 *  3. Two copies of one reply type from one actuator in a window are an anomaly,
 *     never an overwrite (without sequence numbers nothing says which copy is the
 *     fresher): identical copies (all 20 bytes) are used once and counted
 *     (duplicates); copies that differ are both unusable, the set counts MISSING
 *     for that window and the window counts as a conflict (conflicts,
 *     consecutive_conflicts). Differing copies in several windows in a row mean two
 *     sources on one address (a second actuator answering with this address, or
 *     one answering twice with different data: the wire cannot tell them apart);
 *     the runtime names it (ADDRESS_CONFLICT). One exception: a 0x3E among the
 *     copies of an ACK slot wins (a refusal is never dropped; counted a conflict).
 *     Before the window closes, everything already received is read (without
 *     waiting), so a copy queued behind the first is seen.
 *  3b. Stale repeats: a motion reply (0x02, 0x11, 0x15: the ones the estimate
 *     reads) byte-identical to the same actuator's previous motion reply, the
 *     stale_repeats-th time in a row or later (jc_bm_set_stale_repeats; 0 = off),
 *     is stale: unusable, the set counts MISSING and stale (consecutive_stale when
 *     that is why the set is missing). A real reading carries sensor noise in its
 *     torque and current words, so a fresh measurement repeating all 20 bytes is
 *     rare; the limit is documented with its default (jc_config.stale_repeat_limit).
 *     Not checked: ACKs, 0x202, 0x204 (identical by design) and 0x16 / 0x17 (slow
 *     words: temperature, accelerations at rest, status bits, may legitimately
 *     repeat; a set re-sent whole is caught by its 0x15).
 *  4. jc_bm_collect() closes the window at its deadline: incomplete reply sets
 *     count as MISSING for that actuator.
 *  5. A 0x3E NACK takes the place of an expected 0x3F ACK (it answers the same
 *     request): the set is complete, jc_bm_reply(j, 0x3E) returns it and
 *     jc_bm_reply(j, 0x3F) NULL, so the caller names the refusal at once.
 *  6. The extra slot (jc_bm_set_extra): one actuator outside the joints (a finger
 *     0x16..0x18) rides in the next exchange's write, after the joints' messages,
 *     with one reply expected in the same window. Its reply is kept apart from the
 *     joints' sets and never touches a joint: the joints' completeness, counters and
 *     missing logic are those of an exchange without it. jc_bm_collect waits for it
 *     like for a joint's set (up to the same deadline). From the asked address, a
 *     reply outside the window, too early, of another type or a surplus copy counts
 *     in the slot's own counters (late); a message from a finger that was not asked
 *     stays unattributed, as without the slot. Its 0x30 is counted (errors), never
 *     a joint's error. No stale-repeat check: a finger at rest repeats its reply.
 * Residual ambiguity: a reply more than a whole period late that lands between
 * the drain and the write, AND the fresh reply missing at the next collect:
 * then the stale one (one period old, right actuator, right type) is used.
 * Arrival time is the time of the read, so min_reply_latency_ns only helps
 * where reads follow the write directly (the start-up exchanges).
 */
#ifndef JACO_ACTUATOR_H
#define JACO_ACTUATOR_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "jaco/arm.h"
#include "jaco/model.h"
#include "rs485/rs485.h"

#ifdef __cplusplus
extern "C" {
#endif

#define JC_ACT_MAX_REPLIES 3

typedef enum jc_act_status {
  JC_ACT_OK = 0,
  JC_ACT_ERR_NULL,     /* a required pointer was NULL */
  JC_ACT_ERR_CONFIG,   /* invalid configuration (sign not +-1, NaN offset, ...) */
  JC_ACT_ERR_ENCODE,   /* rs485_proto refused to encode (implausible message) */
  JC_ACT_ERR_IO,       /* the bus seam returned an error or wrote short */
  JC_ACT_ERR_STATE     /* call out of order (collect without an exchange) */
} jc_act_status;

const char *jc_act_status_name(jc_act_status s);

/* ---------------------------------------------------------------- seams */

/* The bus, as the port provides it. Both calls are the only way the core
 * touches the OS. The time base of deadline_ns is jc_clock.now_ns. */
typedef struct jc_bus {
  void *ctx;
  /* Write len bytes. Returns len on success, < 0 on error (short writes are
   * errors: the port finishes or fails). */
  int32_t (*write)(void *ctx, const uint8_t *buf, size_t len);
  /* Wait for input until the absolute deadline_ns; return as soon as at least
   * one byte is available with the bytes read (<= cap), 0 on timeout (also
   * immediately when the deadline has passed and nothing is pending), < 0 on
   * error. */
  int32_t (*read)(void *ctx, uint8_t *buf, size_t cap, int64_t deadline_ns);
} jc_bus;

/* Monotonic clock in ns (CLOCK_MONOTONIC on Linux; any origin). */
typedef struct jc_clock {
  void *ctx;
  int64_t (*now_ns)(void *ctx);
} jc_clock;

/* ---------------------------------------------------------------- bus guard */

/* A jc_bus in front of another that writes only requests on an allow-list: the
 * last check before the bytes reach the port, so a bug anywhere above it (the
 * runtime, the program) cannot put anything else on the bus. A write passes
 * only if it is whole frames of the configured framing, each the exact encoding
 * of a plausible message (rs_msg_validate) from the host to a joint whose
 * command is on the list (and, where the rule says so, whose 16 data bytes are
 * zero). Anything else is refused as a whole: nothing of it is written, the
 * write returns -1 and the refusal is counted. Reads pass through. */
typedef struct jc_guard_rule {
  uint16_t cmd;        /* allowed request */
  bool zero_data;      /* the data bytes must all be 0 */
} jc_guard_rule;

typedef struct jc_bus_guard {
  jc_bus inner;                  /* the port's seam */
  rs_framing_t framing;
  const jc_guard_rule *rules;    /* not copied: constant for the guard's life */
  size_t n_rules;
  uint32_t writes_passed;
  uint32_t msgs_passed;
  uint32_t writes_refused;
  /* The first refused message, for the report (cmd 0xFFFF: not a whole,
   * plausible message at all). */
  bool refused_any;
  uint16_t first_refused_cmd;
  uint8_t first_refused_dst;
} jc_bus_guard;

jc_act_status jc_bus_guard_init(jc_bus_guard *g, const jc_bus *inner, rs_framing_t framing,
                                const jc_guard_rule *rules, size_t n_rules);
/* The seam to hand on (ctx = g; g must outlive it). */
jc_bus jc_bus_guard_seam(jc_bus_guard *g);
/* true if g would write buf (the check of every write, without writing). */
bool jc_bus_guard_allows(const jc_bus_guard *g, const uint8_t *buf, size_t len);

/* ---------------------------------------------------------------- joint map */

/* Explicit per-joint mapping between what an actuator reports and the model:
 *   robot_deg = sign * actuator_deg + zero_offset_deg
 *   q_dh_rad  = Table 3.4 (robot_deg)  (the model's conversion, kept unwrapped:
 *               the actuators do not wrap, e.g. 440.8 deg, and neither do we)
 *   tau_dh    = sign * sigma * torque_meas_sign * actuator_torque   (measured)
 *   actuator_torque_cmd = sign * sigma * tau_dh                    (command)
 * sigma = d q_dh / d robot (+1, or -1 for joint 1 per Table 3.4), derived from
 * the model at init so the two cannot disagree. torque_meas_sign flips the
 * measured torque only (abr_jaco2 found joint 2's reading flipped at one time). */
typedef struct jc_joint_map_cfg {
  int8_t sign[JC_NJ];             /* +1 or -1 */
  double zero_offset_deg[JC_NJ];  /* finite */
  int8_t torque_meas_sign[JC_NJ]; /* +1 or -1 */
} jc_joint_map_cfg;

/* Identity: sign +1, offset 0, torque_meas_sign +1. */
void jc_joint_map_cfg_default(jc_joint_map_cfg *cfg);

typedef struct jc_joint_map {
  double pos_scale_rad_per_deg[JC_NJ]; /* sign * sigma * pi/180 */
  double pos_offset_rad[JC_NJ];        /* q_dh at actuator_deg = 0 */
  double tau_cmd_scale[JC_NJ];         /* DH Nm -> actuator Nm (sign * sigma) */
  double tau_meas_scale[JC_NJ];        /* actuator Nm -> DH Nm */
  double sigma[JC_NJ];                 /* Table 3.4: d q_dh / d robot (+-1) */
  double robot0_rad[JC_NJ];            /* Table 3.4: q_dh at robot angle 0 */
} jc_joint_map;

/* d is scratch for the model's Table 3.4 conversion. */
jc_act_status jc_joint_map_init(jc_joint_map *jm, const jc_joint_map_cfg *cfg,
                                jc_model_data_t *d);
double jc_joint_map_q_rad(const jc_joint_map *jm, unsigned j, double actuator_deg);
double jc_joint_map_actuator_deg(const jc_joint_map *jm, unsigned j, double q_rad);
double jc_joint_map_qd_rad_s(const jc_joint_map *jm, unsigned j, double actuator_deg_s);
double jc_joint_map_tau_meas_Nm(const jc_joint_map *jm, unsigned j, double actuator_Nm);
double jc_joint_map_tau_cmd_actuator_Nm(const jc_joint_map *jm, unsigned j, double tau_dh_Nm);
/* Robot degrees (the user's unit for limits) -> DH rad, unwrapped. */
double jc_joint_map_robot_deg_to_q_rad(const jc_joint_map *jm, unsigned j, double robot_deg);

/* ---------------------------------------------------------------- bus master */

/* Per-actuator counters (never reset after init). */
typedef struct jc_act_counters {
  uint32_t exchanges;        /* exchanges that expected a reply from it */
  uint32_t missing;          /* exchanges whose reply set was incomplete at the deadline */
  uint32_t consecutive_missing;
  uint32_t late;             /* messages from it outside an open window (drain, too early, surplus) */
  uint32_t corrupt;          /* messages from it of a type no exchange of the core asks for
                                (a reply type of another exchange counts as late)
                                (garbage bytes carry no trustworthy source: they are counted
                                by the decoder, jc_bm_corrupt_bytes) */
  uint32_t errors;           /* 0x30 error reports */
  uint32_t nonfinite;        /* replies carrying NaN/inf in a float word */
  /* Reply bookkeeping (tagging rules 3 and 3b above). */
  uint32_t duplicates;       /* second copies of a reply type in a window, identical: used once */
  uint32_t conflicts;        /* windows with differing copies of a reply type (set unusable) */
  uint32_t consecutive_conflicts; /* exchanges in a row that asked it and saw a conflict */
  uint32_t stale;            /* motion replies rejected as stale repeats */
  uint32_t consecutive_stale;/* exchanges in a row whose set was missing for a stale reply */
} jc_act_counters;

/* What one actuator answered in the current exchange. */
typedef struct jc_reply_set {
  uint8_t n_expected;
  uint8_t n_got;                  /* reply types received (usable or not), arrival order */
  bool complete;                  /* every expected type received, and usable */
  uint8_t unusable;               /* bit k: msg[k] had differing copies or is stale */
  bool conflict;                  /* differing copies of a type in this window */
  bool stale;                     /* a stale motion reply in this window */
  rs_msg_t msg[JC_ACT_MAX_REPLIES]; /* the matched replies, arrival order */
} jc_reply_set;

/* The extra slot's counters (tagging rule 6), over every address it asked. */
typedef struct jc_extra_counters {
  uint32_t exchanges;        /* exchanges that carried the slot */
  uint32_t missing;          /* ... whose reply was missing or unusable at the deadline */
  uint32_t late;             /* from the asked address, not usable for its window */
  uint32_t duplicates;       /* identical second copies (used once) */
  uint32_t conflicts;        /* windows with differing copies (reply unusable) */
  uint32_t errors;           /* 0x30 from the asked address */
} jc_extra_counters;

/* The extra slot (jc_bm_set_extra). */
typedef struct jc_bm_extra {
  bool queued;                    /* goes out with the next exchange */
  rs_msg_t msg;
  uint16_t expect_cmd;
  uint8_t addr;                   /* the address the last exchange asked (0: none) */
  bool got;                       /* its reply arrived in the window */
  bool conflict;                  /* differing copies: unusable */
  rs_msg_t reply;
  jc_extra_counters count;
} jc_bm_extra;

typedef struct jc_bus_master {
  jc_bus bus;
  jc_clock clock;
  rs_framing_t framing;
  rs_codec_cfg_t codec;
  int64_t min_reply_latency_ns;   /* 0: off (a pty has no wire time) */
  rs_stream_t rx;                 /* the streaming decoder */
  rs_plan_t plan;                 /* the open exchange: who answers what */
  bool window_open;
  int64_t write_ns;               /* clock when the open exchange was written */
  jc_reply_set reply[JC_NJ];
  jc_act_counters act[JC_NJ];
  /* Stale repeats (rule 3b): the last motion reply of each actuator and how many
   * times in a row it came back byte-identical. */
  uint32_t stale_repeats;         /* 0: off (jc_bm_init's default) */
  bool have_last_motion[JC_NJ];
  rs_msg_t last_motion[JC_NJ];
  uint32_t repeat_run[JC_NJ];
  /* Flags since the last jc_bm_clear_events (bit j = joint j). */
  uint8_t error_mask;             /* 0x30 received */
  uint32_t error_type[JC_NJ]; /* last 0x30 error type */
  uint8_t mode_report_mask;       /* unsolicited 0x204 received */
  uint32_t mode_report[JC_NJ];/* its value (257 torque, 1 position) */
  /* Bus-level counters. */
  uint32_t unattributed;          /* valid messages from a source not in the joints */
  uint32_t io_errors;             /* seam errors */
  uint32_t writes;
  jc_bm_extra extra;
  uint8_t tx[RS_PLAN_MAX_ENTRIES * RS_FRAME_MAX];
  uint8_t rxbuf[256];
} jc_bus_master;

jc_act_status jc_bm_init(jc_bus_master *bm, const jc_bus *bus, const jc_clock *clock,
                         rs_framing_t framing, const rs_codec_cfg_t *codec,
                         int64_t min_reply_latency_ns);

/* Stale repeats (tagging rule 3b): a motion reply identical to the actuator's
 * previous one for the n-th time in a row or later is stale; 0 turns the check
 * off (the default after jc_bm_init). */
void jc_bm_set_stale_repeats(jc_bus_master *bm, uint32_t n);

/* Reads without waiting until nothing is pending: everything is LATE. */
jc_act_status jc_bm_drain(jc_bus_master *bm);

/* Drains, then writes msgs[j] for every joint j in send_mask (one write), opens
 * a window in which joint j is expected to answer with expect_cmd[0..n_expect-1]
 * in order. */
jc_act_status jc_bm_exchange(jc_bus_master *bm, const rs_msg_t msgs[JC_NJ],
                             uint8_t send_mask, const uint16_t *expect_cmd,
                             uint8_t n_expect);
/* The same with a reply list per joint: joint j answers expect_cmd[j][0..
 * n_expect[j]-1] (the round-robin cycle: one joint's 0x14 gets three replies,
 * the others' 0x200 one; or a start-up exchange that sends 0x203 to the joints
 * still in position mode and the torque command to those already switched, in
 * one write). The window opens if any joint expects a reply. */
jc_act_status jc_bm_exchange_each(jc_bus_master *bm, const rs_msg_t msgs[JC_NJ],
                                  uint8_t send_mask,
                                  const uint16_t expect_cmd[JC_NJ][JC_ACT_MAX_REPLIES],
                                  const uint8_t n_expect[JC_NJ]);

/* Tagging rule 6: msg (to a finger 0x16..0x18, a plausible request) goes out with the
 * next exchange, after the joints' messages, and expect_cmd is its one reply. Taken by
 * that exchange whatever its outcome (set it again for the one after). */
jc_act_status jc_bm_set_extra(jc_bus_master *bm, const rs_msg_t *msg, uint16_t expect_cmd);
/* The extra slot's reply in the last exchange (after jc_bm_collect), or NULL: not asked,
 * missing or unusable. */
const rs_msg_t *jc_bm_extra_reply(const jc_bus_master *bm);
/* The address the last exchange's extra slot asked, 0 if it carried none. */
uint8_t jc_bm_extra_addr(const jc_bus_master *bm);
const jc_extra_counters *jc_bm_extra_counters(const jc_bus_master *bm);

/* Reads until every expected reply set is complete or deadline_ns passes,
 * then closes the window and counts the missing. Returns the mask of joints
 * whose reply set is complete. Safe to call with the deadline in the past (one
 * non-blocking pass). */
uint8_t jc_bm_collect(jc_bus_master *bm, int64_t deadline_ns, jc_act_status *st);

/* The matched reply of `cmd` from joint (0..5) in the last exchange, or NULL. */
const rs_msg_t *jc_bm_reply(const jc_bus_master *bm, unsigned joint, uint16_t cmd);

/* ---- queries: what the last exchange and the events say (the caller never reads
 * or writes the struct's fields; they are the bus master's own) */

/* An exchange is open (written, not collected yet). */
bool jc_bm_window_open(const jc_bus_master *bm);
/* Clock (jc_clock.now_ns) at the start of the last write: the base of the
 * caller's collect deadline. */
int64_t jc_bm_write_ns(const jc_bus_master *bm);
/* Mask of joints that were asked in the last exchange and whose reply set is
 * complete. */
uint8_t jc_bm_complete(const jc_bus_master *bm);
/* Joints that sent 0x30 since the last jc_bm_clear_events. */
uint8_t jc_bm_error_mask(const jc_bus_master *bm);
/* true if joint sent an unsolicited 0x204 since the last jc_bm_clear_events;
 * *value gets its word 0 (257 torque, 1 position; 0 if undecodable). */
bool jc_bm_mode_report(const jc_bus_master *bm, unsigned joint, uint32_t *value);

void jc_bm_clear_events(jc_bus_master *bm);

/* ---- verdicts of the caller, counted here so the published counters say it */

/* The caller found joint's matched reply set of the last exchange physically
 * impossible (raw framing has no integrity check): counted corrupt and missing,
 * as the set is not usable. */
void jc_bm_reject_reply(jc_bus_master *bm, unsigned joint);
/* An exchange the caller asked for failed and it does not fault on it (the
 * controlled stop carries on): one more in io_errors. */
void jc_bm_count_io_error(jc_bus_master *bm);

/* Counters of joint (0..5), NULL for another index. */
const jc_act_counters *jc_bm_counters(const jc_bus_master *bm, unsigned joint);
/* Sums over the joints, for telemetry. */
void jc_bm_totals(const jc_bus_master *bm, uint32_t *missing, uint32_t *late,
                  uint32_t *corrupt, uint32_t *errors);
/* Sums of the reply bookkeeping counters over the joints (NULL: not wanted). */
void jc_bm_anomaly_totals(const jc_bus_master *bm, uint32_t *duplicates, uint32_t *conflicts,
                          uint32_t *stale);
/* Bytes the decoder skipped (garbage, CRC failures, implausible candidates). */
uint32_t jc_bm_corrupt_bytes(const jc_bus_master *bm);

#ifdef __cplusplus
}
#endif
#endif /* JACO_ACTUATOR_H */
