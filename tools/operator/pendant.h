/*
 * pendant.h - jaco-pendant's parts (hosted C11, POSIX): the script parser
 * (pendant_script.c, a pure function over one line), the frames of one period
 * (pendant_tx.c: heartbeat, safety, axes, with the core's encoders and the
 * corruptions a script asks for), the controller's frames decoded
 * (pendant_rx.c), candump -l lines (pendant_log.c) and the SocketCAN socket
 * (pendant_can.c). Prefix pd_. docs/can-profile.md describes the profile and
 * the tool.
 */
#ifndef JACO_TOOLS_PENDANT_H
#define JACO_TOOLS_PENDANT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "jaco/operator.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------- script (pendant_script.c) */

typedef enum pd_kind {
  PD_ENABLE = 0,     /* value: jc_op_switch */
  PD_ESTOP,          /* value: 0 released, 1 pressed */
  PD_BUTTONS,        /* value: mask 0..0xFFFF */
  PD_AXES,           /* axes[6] */
  PD_HEARTBEAT,      /* value: 1 on, 0 off (all periodic frames) */
  PD_NMT,            /* value: the heartbeat's state byte */
  PD_CORRUPT,        /* value: pd_corrupt, count: frames */
  PD_WAIT_STATE,     /* value: jc_state, timeout_s */
  PD_WAIT_OP,        /* value: jc_op_state, timeout_s */
  PD_WAIT_EMCY,      /* value: jc_reason, timeout_s */
  PD_END
} pd_kind;

typedef enum pd_corrupt { PD_CORRUPT_CRC = 0, PD_CORRUPT_COUNTER = 1, PD_CORRUPT_DLC = 2 } pd_corrupt;

#define PD_DELAY_MAX_S 3600.0
#define PD_TIMEOUT_DEFAULT_S 30.0
#define PD_CORRUPT_MAX 100000u

typedef struct pd_action {
  double delay_s;     /* after the previous line finished */
  pd_kind kind;
  int value;
  uint32_t count;
  int16_t axes[6];
  double timeout_s;   /* waits */
} pd_action;

typedef enum pd_parse {
  PD_PARSE_ACTION = 0,  /* *out holds the line's action */
  PD_PARSE_EMPTY = 1,   /* blank or comment */
  PD_PARSE_ERROR = 2    /* why holds what is wrong */
} pd_parse;

/* One script line `DELAY ACTION [ARGS]` (a `#` starts a comment). */
pd_parse pd_parse_line(const char *line, pd_action *out, char *why, size_t why_len);

/* The action as printed: "enable=enabled", "axes=10,0,0,0,0,-5", "wait state=RUNNING". */
void pd_action_text(const pd_action *a, char *buf, size_t n);

/* Names of the core's enums, case-insensitive; -1 if unknown. */
int pd_state_from_name(const char *s);
int pd_op_state_from_name(const char *s);
int pd_reason_from_name(const char *s);

/* ------------------------------------------------ one period (pendant_tx.c) */

typedef struct pd_tx {
  uint8_t node;
  uint8_t nmt;                  /* heartbeat state byte */
  bool silent;                  /* heartbeat off: nothing at all is sent */
  jc_op_pendant_safety safety;
  int16_t axes[6];
  uint8_t next_counter[3];      /* safety, x y z, rx ry rz */
  uint32_t bad_crc, bad_counter, bad_dlc;  /* safety frames still to corrupt */
} pd_tx;

/* NMT OPERATIONAL, released, e-stop clear, axes zero, counters from 0. */
void pd_tx_init(pd_tx *t, uint8_t node);

/* The frames of one period into out[4] (heartbeat, safety, x y z, rx ry rz);
 * how many (0 while silent). Counters advance and wrap 255 -> 0. */
size_t pd_tx_period(pd_tx *t, jc_can_frame out[4]);

/* ----------------------------------------- the controller's frames (pendant_rx.c) */

typedef enum pd_rx_kind {
  PD_RX_OTHER = 0,   /* not one of the controller's frames this tool reads */
  PD_RX_STATUS,
  PD_RX_EMCY,
  PD_RX_HEARTBEAT,
  PD_RX_BAD          /* one of them, but the wrong length or CRC */
} pd_rx_kind;

typedef struct pd_rx_msg {
  jc_op_ctrl_status status;
  uint8_t counter;
  uint16_t emcy_code;
  uint8_t emcy_reason, emcy_joint, emcy_state;
  uint8_t nmt;
} pd_rx_msg;

pd_rx_kind pd_rx_decode(uint8_t controller_node, const jc_can_frame *f, pd_rx_msg *out);

/* "state=RUNNING op=ENABLED reason=NONE fault=NONE flags=0x03" (fault_joint when set). */
void pd_status_text(const jc_op_ctrl_status *s, char *buf, size_t n);

/* ------------------------------------------------ candump -l (pendant_log.c) */

/* "(1702877000.123456) vcan0 180#0100...\n" (ids 3 hex digits, data upper-case hex);
 * the length written, 0 if n is too small. */
size_t pd_candump_line(char *buf, size_t n, int64_t realtime_ns, const char *ifname, const jc_can_frame *f);

/* ------------------------------------------------ SocketCAN (pendant_can.c) */

/* A raw CAN socket bound to ifname, receiving ids[0..n_ids-1] only (non-blocking).
 * -1 on failure, with why naming it (no AF_CAN in this kernel, no such interface). */
int pd_can_open(const char *ifname, const uint32_t *ids, size_t n_ids, char *why, size_t why_len);
/* 0 sent, else an errno value. */
int pd_can_send(int fd, const jc_can_frame *f);
/* 1 a frame read, 0 none waiting, -1 error (errno). */
int pd_can_recv(int fd, jc_can_frame *f);

#ifdef __cplusplus
}
#endif
#endif /* JACO_TOOLS_PENDANT_H */
