/*
 * rs_plan.h - the bus plan of one control cycle and its time budget.
 *
 * A plan lists, per actuator, the command the host sends and the reply IDs
 * that come back. rs_budget_compute() turns a plan into bytes and bus time at
 * a baud rate and UART format, and says whether it fits the control period
 * with a given margin. Integer arithmetic only (bits, nanoseconds).
 *
 * The plans of the torque cycle (docs/protocol.md, "Bus plans"):
 *  - 0x14 (abr_jaco2 before 2019): 0x14 to each joint 0x10..0x15, replies
 *    0x15, 0x16 (+ 0x17 with three replies). Three replies: 24 messages = 480
 *    bytes = 4,800 bits per cycle at 8N1, i.e. 2.4 Mbit/s at 500 Hz before
 *    margin, gaps and framing.
 *  - 0x200 (abr_jaco2 at its 2019 head, the latest client that ran on real
 *    arms): 0x200 to each joint, one reply 0x15 each: 12 messages = 240 bytes.
 *  - round robin: the 0x200 plan in which one joint per cycle gets 0x14 with
 *    its full reply set instead (that joint's 0x16/0x17 every sixth cycle).
 *  - fingers (rs_plan_add_finger): any of these plus one finger a cycle, after
 *    the joints: 0x10 with one reply 0x11 (0x01 -> 0x02 until its position is
 *    known: the same size), +20 bytes out and +20 in per cycle raw, each finger
 *    every third cycle.
 *
 * Duplex. Whether the arm's bus is half duplex (one talker at a time) or full
 * duplex is not public; the budget models both:
 *  - half: the master's messages back to back, one turnaround latency after
 *    its last byte, then every reply back to back;
 *  - full: each actuator answers (after the latency) as soon as its own
 *    message is in, while the master is still sending to the next one; the
 *    replies queue on the return line. The cycle then takes at most the longer
 *    direction plus one message (plus the latency).
 */
#ifndef RS485_RS_PLAN_H
#define RS485_RS_PLAN_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "rs485/rs_link.h"
#include "rs485/rs_msg.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RS_PLAN_MAX_ENTRIES 9u  /* six joints + three fingers */
#define RS_PLAN_MAX_REPLIES 4u  /* replies per command */

typedef struct rs_plan_entry {
  uint8_t addr;                            /* actuator address */
  uint16_t cmd;                            /* host -> actuator command */
  uint8_t n_replies;                       /* 0..RS_PLAN_MAX_REPLIES */
  uint16_t reply_cmd[RS_PLAN_MAX_REPLIES]; /* expected replies, in order */
} rs_plan_entry_t;

typedef struct rs_plan {
  size_t n_entries;
  rs_plan_entry_t entry[RS_PLAN_MAX_ENTRIES];
} rs_plan_t;

/* Empty plan. */
rs_status_t rs_plan_init(rs_plan_t *plan);
/* Append one actuator's exchange. RS_ERR_FULL when full, RS_ERR_ARG for
 * n_replies > RS_PLAN_MAX_REPLIES or an address already in the plan,
 * RS_ERR_ADDR_DST for a non-actuator address, RS_ERR_CMD_UNKNOWN /
 * RS_ERR_DIRECTION for a command or reply that cannot flow that way. */
rs_status_t rs_plan_add(rs_plan_t *plan, uint8_t addr, uint16_t cmd,
                        const uint16_t *reply_cmd, size_t n_replies);
/* Standard torque plan: 0x14 to joints 0x10..0x15, n_replies 2 (0x15, 0x16)
 * or 3 (0x15, 0x16, 0x17); RS_ERR_ARG otherwise. */
rs_status_t rs_plan_torque(rs_plan_t *plan, unsigned n_replies);
/* 0x200 plan: 0x200 (SEND_POSITION_AND_TORQUE_COMMAND) to joints 0x10..0x15,
 * one reply 0x15 each. */
rs_status_t rs_plan_torque_0x200(rs_plan_t *plan);
/* Round-robin plan: the 0x200 plan, except joint rr_joint (0..5), which gets
 * 0x14 with n_replies (2 or 3) replies; RS_ERR_ARG otherwise. */
rs_status_t rs_plan_round_robin(rs_plan_t *plan, unsigned rr_joint, unsigned n_replies);
/* The finger round robin's entry: 0x10 to finger 0x16 + finger (0..2), one reply
 * 0x11, appended to plan (after the joints). RS_ERR_ARG for finger >= 3, and
 * rs_plan_add's errors (RS_ERR_FULL, an address already in the plan). */
rs_status_t rs_plan_add_finger(rs_plan_t *plan, unsigned finger);
/* Commands plus replies per cycle. */
size_t rs_plan_msg_count(const rs_plan_t *plan);
/* Commands (host -> actuators) per cycle; replies are the difference. */
size_t rs_plan_cmd_count(const rs_plan_t *plan);
/* Index of the entry for addr, or -1 (for matching replies to the plan). */
int rs_plan_find(const rs_plan_t *plan, uint8_t addr);
/* True if the plan expects reply_cmd from addr; *slot_out (may be NULL) gets
 * its position among that entry's replies (0-based). Lets the firmware
 * reject a plausible but unexpected reply (raw framing has no CRC). */
bool rs_plan_expects(const rs_plan_t *plan, uint8_t addr, uint16_t reply_cmd, unsigned *slot_out);

/* UART character format. */
typedef enum rs_uart_format {
  RS_UART_8N1 = 0, /* 10 bits per byte */
  RS_UART_8E1 = 1, /* 11 bits per byte */
  RS_UART_8N2 = 2  /* 11 bits per byte */
} rs_uart_format_t;
/* Bits on the wire per byte: 10 or 11; 0 for an invalid format. */
unsigned rs_uart_bits_per_byte(rs_uart_format_t fmt);
const char *rs_uart_format_name(rs_uart_format_t fmt);
/* "8N1" / "8E1" / "8N2"; RS_ERR_PARSE otherwise. */
rs_status_t rs_uart_format_from_name(const char *name, rs_uart_format_t *out);

/* How the replies share the wire with the commands (see the top of this file). */
typedef enum rs_duplex {
  RS_DUPLEX_HALF = 0, /* commands, one latency, then the replies */
  RS_DUPLEX_FULL = 1  /* each actuator answers right after its own message */
} rs_duplex_t;
/* "half" / "full"; "invalid" otherwise. */
const char *rs_duplex_name(rs_duplex_t d);
/* "half" / "full"; RS_ERR_PARSE otherwise. */
rs_status_t rs_duplex_from_name(const char *name, rs_duplex_t *out);

/* Ranges the budget accepts (beyond them its integer arithmetic could overflow;
 * no UART on this bus comes near them). */
#define RS_BUDGET_MAX_BAUD 100000000u       /* bit/s */
#define RS_BUDGET_MAX_DELAY_NS 1000000000u  /* gap per message, latency */

typedef struct rs_budget_params {
  uint32_t baud;            /* bit/s, 1..RS_BUDGET_MAX_BAUD */
  rs_uart_format_t format;
  rs_framing_t framing;
  uint32_t rate_Hz;         /* control rate, > 0 (500) */
  uint32_t margin_permille; /* required idle share of the period, 0..999
                               (200 = 20 %) */
  uint32_t gap_ns_per_msg;  /* idle time per message (driver turnaround,
                               inter-frame gap); 0 = back to back */
  rs_duplex_t duplex;       /* half (default) or full */
  uint32_t latency_ns;      /* actuator reply latency: end of the request it
                               answers -> first reply byte (half: once, after
                               the master's last byte); 0 = none */
} rs_budget_params_t;

/* 8N1, raw, 500 Hz, 20 % margin, no gap, half duplex, no latency; baud 0
 * (must be set). */
void rs_budget_params_default(rs_budget_params_t *p);

typedef struct rs_budget {
  uint32_t msgs_per_cycle;
  uint32_t bytes_per_cycle;  /* including framing overhead */
  uint32_t bits_per_cycle;   /* bytes * bits per byte */
  uint64_t bus_time_ns;      /* wire time + gaps per cycle */
  uint64_t period_ns;        /* 1e9 / rate */
  uint64_t allowed_ns;       /* period * (1 - margin) */
  int64_t headroom_ns;       /* allowed - bus time (negative: does not fit) */
  uint32_t load_permille;    /* bus time / period, rounded up */
  bool fits;                 /* bus_time_ns <= allowed_ns */
  uint64_t bits_per_s;       /* bits_per_cycle * rate: the payload rate */
  uint32_t min_baud;         /* least baud that fits with the margin;
                                0 if none up to RS_BUDGET_MAX_BAUD does
                                (gaps and latency alone take the time) */
  uint64_t out_ns;           /* wire time of the commands alone (+ their gaps) */
  uint64_t in_ns;            /* wire time of the replies alone (+ their gaps) */
  uint32_t max_rate_Hz;      /* highest control rate (whole Hz) at which the
                                plan fits with the margin at this baud
                                (UINT32_MAX for an empty plan) */
} rs_budget_t;

/* Cycle time on the bus of plan under p's baud, format, framing, gaps,
 * latency and duplex model (rate and margin unused), ns rounded up; 0 on
 * invalid arguments. */
uint64_t rs_budget_bus_time_ns(const rs_plan_t *plan, const rs_budget_params_t *p);
/* RS_ERR_ARG for baud 0 or above the maximum, rate 0, margin >= 1000, a gap or
 * latency above RS_BUDGET_MAX_DELAY_NS, bad format, framing or duplex. bus_time_ns follows the duplex model; bytes and bits count both
 * directions. */
rs_status_t rs_budget_compute(const rs_plan_t *plan, const rs_budget_params_t *p,
                              rs_budget_t *out);

#ifdef __cplusplus
}
#endif

#endif /* RS485_RS_PLAN_H */
