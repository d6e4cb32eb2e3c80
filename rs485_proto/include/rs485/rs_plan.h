/*
 * rs_plan.h - the bus plan of one control cycle and its time budget.
 *
 * A plan lists, per actuator, the command the host sends and the reply IDs
 * that come back. rs_budget_compute() turns a plan into bytes and bus time at
 * a baud rate and UART format, and says whether it fits the control period
 * with a given margin. Integer arithmetic only (bits, nanoseconds).
 *
 * The standard torque plan (abr_jaco2's loop): 0x14 to each joint 0x10..0x15,
 * replies 0x15, 0x16 (+ 0x17 with three replies). Three replies: 24 messages
 * = 480 bytes = 4,800 bits per cycle at 8N1, i.e. 2.4 Mbit/s at 500 Hz
 * before margin, gaps and framing.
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
/* Commands plus replies per cycle. */
size_t rs_plan_msg_count(const rs_plan_t *plan);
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

typedef struct rs_budget_params {
  uint32_t baud;            /* bit/s, > 0 */
  rs_uart_format_t format;
  rs_framing_t framing;
  uint32_t rate_Hz;         /* control rate, > 0 (500) */
  uint32_t margin_permille; /* required idle share of the period, 0..999
                               (200 = 20 %) */
  uint32_t gap_ns_per_msg;  /* idle time per message (driver turnaround,
                               inter-frame gap); 0 = back to back */
} rs_budget_params_t;

/* 8N1, raw, 500 Hz, 20 % margin, no gap; baud 0 (must be set). */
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
                                0 if gaps alone exceed the allowed time */
} rs_budget_t;

/* RS_ERR_ARG for baud 0, rate 0, margin >= 1000, bad format or framing. */
rs_status_t rs_budget_compute(const rs_plan_t *plan, const rs_budget_params_t *p,
                              rs_budget_t *out);

#ifdef __cplusplus
}
#endif

#endif /* RS485_RS_PLAN_H */
