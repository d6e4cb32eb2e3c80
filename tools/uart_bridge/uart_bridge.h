/*
 * uart_bridge.h - jaco-uart-bridge's parts (hosted C11, POSIX): the frame side
 * (bytes of the MCU's telemetry UART in, every good LCM frame republished
 * unchanged, the operator's stop request out; jaco/port/telem_frame.h), the
 * line (a tty/pty or a Unix stream socket) and the LCM side (the URL's output
 * checked before anything is read). Prefix ub_. docs/mcu-telemetry.md
 * describes the tool. POSIX (sigset_t): C files define _POSIX_C_SOURCE or
 * _GNU_SOURCE before including it.
 */
#ifndef JACO_TOOLS_UART_BRIDGE_H
#define JACO_TOOLS_UART_BRIDGE_H

#include <signal.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "jaco/port/telem_frame.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------ frames (uart_bridge.c) */

/* Hands one message to LCM: channel is NUL-terminated, payload the bytes
 * exactly as they came; returns 0 when it was published. */
typedef int (*ub_publish_fn)(void *ctx, const char *channel, const uint8_t *payload, size_t n);

typedef struct {
  telem_frame_decoder dec;  /* its counters: good frames, CRC errors, bad headers, skipped bytes, seq gaps */
  ub_publish_fn publish;    /* NULL: count only (--lcm-url none) */
  void *ctx;
  uint64_t bytes_in;        /* bytes read from the line */
  uint64_t published;       /* frames lcm_publish took */
  uint64_t publish_errors;  /* frames it refused, or whose channel holds a NUL byte */
  uint64_t not_lcm;         /* good frames of another kind (a stop frame has no place MCU -> PC) */
  uint64_t stops_sent;      /* stop frames written whole to the line */
  uint64_t held_at_end;     /* bytes held in an incomplete frame when the stream ended */
  uint16_t tx_seq;          /* the bridge's own sequence number, PC -> MCU */
} ub_bridge;

void ub_bridge_init(ub_bridge *b, ub_publish_fn publish, void *ctx);

/* Decodes n bytes read from the line and publishes every good LCM frame. */
void ub_bridge_feed(ub_bridge *b, const uint8_t *p, size_t n);

/* The stream has ended: frames still held are decoded (telem_frame_flush),
 * the rest counted as skipped and in held_at_end. */
void ub_bridge_finish(ub_bridge *b);

/* The next stop request (TELEM_FRAME_STOP with the bridge's own seq) in
 * out[cap]; its size, 0 if cap is too small. The caller counts it sent
 * (stops_sent) once the line took all of it. */
size_t ub_bridge_stop_frame(ub_bridge *b, uint8_t *out, size_t cap);

/* The run summary, one "  name: value" line per counter under the heading
 * "jaco-uart-bridge summary", ending with "ended by: <why>". */
void ub_bridge_summary(const ub_bridge *b, FILE *f, const char *ended_by, double seconds);

/* ------------------------------------------------------ line (uart_bridge_line.c) */

typedef enum {
  UB_LINE_OK = 0,
  UB_LINE_ERR_OPEN,         /* cannot open / connect (message printed) */
  UB_LINE_ERR_INTERRUPTED,  /* a signal came while waiting to connect */
  UB_LINE_END,              /* the other end closed the stream */
  UB_LINE_TIMEOUT,          /* the deadline passed */
  UB_LINE_SIGNAL,           /* a signal arrived while waiting */
  UB_LINE_ERR_IO            /* the line failed (message printed) */
} ub_line_status;

typedef struct {
  int fd;          /* -1 when closed; non-blocking */
  bool is_socket;  /* unix:PATH, else a tty */
} ub_line;

/* Opens "unix:PATH" (connecting, retried every 50 ms while the socket is
 * missing or refuses, up to connect_timeout_s; 0: once) or a tty PATH (raw
 * 8N1 at baud through the Linux port's serial set-up). Waits with
 * wait_mask as the signal mask (the caller blocks SIGINT/SIGTERM otherwise)
 * and gives up with UB_LINE_ERR_INTERRUPTED when *interrupted is set. */
ub_line_status ub_line_open(ub_line *l, const char *spec, uint32_t baud, double connect_timeout_s,
                            const sigset_t *wait_mask, const volatile sig_atomic_t *interrupted);

/* Waits until bytes arrive, deadline_ns passes (CLOCK_MONOTONIC, <= 0: no
 * deadline) or a signal comes (wait_mask as in ub_line_open), then reads up
 * to cap bytes: UB_LINE_OK with *got > 0, or why not. */
ub_line_status ub_line_read(ub_line *l, uint8_t *buf, size_t cap, int64_t deadline_ns, const sigset_t *wait_mask,
                            size_t *got);

/* Writes all n bytes by deadline_ns (signals do not interrupt it):
 * UB_LINE_OK, UB_LINE_END (the other end is gone), UB_LINE_TIMEOUT or
 * UB_LINE_ERR_IO. */
ub_line_status ub_line_write(ub_line *l, const uint8_t *buf, size_t n, int64_t deadline_ns);

void ub_line_close(ub_line *l);

/* CLOCK_MONOTONIC, ns. */
int64_t ub_now_ns(void);

/* ------------------------------------------------------ LCM (uart_bridge_lcm.c) */

/* Checks the output of an LCM URL before anything is read: for file://PATH
 * the mode must be w or a (LCM's file provider reads by default), PATH's
 * directory must exist and be writable and an existing PATH writable.
 * Returns 0, 2 (a bad URL: usage) or 3 (set-up), the message printed. */
int ub_lcm_check_url(const char *url);

/* Creates LCM on url; NULL (message printed) when it cannot. */
void *ub_lcm_open(const char *url);
void ub_lcm_close(void *lcm);

/* ub_publish_fn for the handle of ub_lcm_open. */
int ub_lcm_publish(void *lcm, const char *channel, const uint8_t *payload, size_t n);

#ifdef __cplusplus
}
#endif
#endif
