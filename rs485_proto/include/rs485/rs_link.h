/*
 * rs_link.h - link framing of the actuator bus and the streaming decoder.
 *
 * Two framings, selectable at run time:
 *
 *  RS_FRAMING_RAW (default): bare 20-byte messages back to back, the layout
 *    Kinova's API exposes (RS485_Read/RS485_Write). The byte framing on the
 *    arm's internal bus is NOT public; raw is the documented assumption, to
 *    be checked with a listen-only sniffer on a real arm (docs/protocol.md).
 *    Raw has no integrity check: the decoder accepts any 20 bytes whose
 *    header passes rs_msg_validate(). After garbage it resynchronises by
 *    sliding one byte at a time until a plausible header appears. While not
 *    aligned (at start, after skipped bytes) a SET_ADDRESS candidate
 *    (cmd 0x0000) yields to another plausible header starting at +1..+3:
 *    zero data bytes form "00 00 00 1x" = SET_ADDRESS host -> actuator
 *    easily, 3 bytes before every 0x10..0x17 header that follows
 *    zero-padded data, and right after every reply header (dst 0x00) whose
 *    data starts "00 00 1x". SET_ADDRESS is a commissioning message, not
 *    cyclic traffic, so it loses these ties (a lone SET_ADDRESS whose data
 *    starts "00 00 1x" is therefore only decoded when aligned).
 *    Once aligned (after a yield) messages are taken back to back. Random
 *    bytes can still form a plausible header (false sync, measured in
 *    tests/rs485_proto/test_rs_link.cpp and documented in docs/protocol.md);
 *    rs_stream_idle() realigns at every bus idle gap.
 *
 *  RS_FRAMING_FRAMED: for links that want integrity checking (our own
 *    controller <-> simulator pty, future gateways):
 *      0xA5 0x5A  LEN(=20)  20 message bytes  CRC16 (high byte, low byte)
 *    25 bytes. CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection,
 *    xorout 0; check value 0x29B1 for "123456789") over LEN and the message.
 *    Resync is by sync pattern, length and CRC; a CRC-correct frame whose
 *    message is implausible is dropped whole and counted.
 *
 * The decoder takes chunks of any size (split anywhere, one byte at a time
 * is fine), holds at most one frame of state (no malloc, no reads past any
 * buffer), and yields only messages that pass rs_msg_validate().
 * Counters (modulo 2^32) satisfy at all times:
 *   bytes_in == msgs_ok * rs_frame_size(framing) + bytes_skipped + pending
 * where pending = rs_stream_pending(s) <= rs_frame_size(framing).
 */
#ifndef RS485_RS_LINK_H
#define RS485_RS_LINK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "rs485/rs_msg.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The bus bit rates the whole project accepts, bit/s: jaco-fw's [link] baud,
 * jaco-hostsim --baud, the rs485-* tools, capture files and jaco-uart-bridge
 * (whose USB serial adapters are the same chips).
 *  - RS_BAUD_MIN 1200: the lowest of the standard serial rates (1200 .. 115200)
 *    RS-485 devices and USB dongles offer; one 20-byte message already takes
 *    167 ms there, so a slower rate is of no use, not even for listening.
 *  - RS_BAUD_MAX 12 Mbit/s: the highest rate a USB-RS485 dongle makes (FTDI's
 *    high-speed FT232H / FT2232H / FT4232H; the full-speed FT232R stops at
 *    3 Mbit/s) and the top of rs485-sniff's candidates. The arm's own rate is
 *    not public (docs/bringup.md); the 0x14 torque plan needs 3 Mbit/s
 *    (docs/protocol.md, "Bus budget"), well inside the range. */
#define RS_BAUD_MIN 1200u
#define RS_BAUD_MAX 12000000u

typedef enum rs_framing {
  RS_FRAMING_RAW = 0,
  RS_FRAMING_FRAMED = 1
} rs_framing_t;

#define RS_FRAMED_SYNC0 0xA5u
#define RS_FRAMED_SYNC1 0x5Au
#define RS_FRAMED_OVERHEAD 5u                           /* sync x2, len, crc x2 */
#define RS_FRAMED_SIZE (RS_MSG_SIZE + RS_FRAMED_OVERHEAD) /* 25 */
#define RS_FRAME_MAX RS_FRAMED_SIZE
#define RS_CRC16_CHECK 0x29B1u /* CRC-16/CCITT-FALSE of "123456789" */

/* "raw" / "framed". */
const char *rs_framing_name(rs_framing_t framing);
/* Parse "raw" / "framed"; RS_ERR_PARSE otherwise. */
rs_status_t rs_framing_from_name(const char *name, rs_framing_t *out);
/* Bytes per message on the wire: 20 (raw) or 25 (framed); 0 if invalid. */
size_t rs_frame_size(rs_framing_t framing);

/* CRC-16/CCITT-FALSE. Start with 0xFFFF (RS_CRC16_INIT), update over chunks. */
#define RS_CRC16_INIT 0xFFFFu
uint16_t rs_crc16_update(uint16_t crc, const uint8_t *data, size_t len);
uint16_t rs_crc16(const uint8_t *data, size_t len);

/* Encode one message into its wire frame. No validation (tests and tools
 * need to write implausible frames); *out_len gets rs_frame_size(). */
rs_status_t rs_frame_encode(rs_framing_t framing, const rs_msg_t *msg,
                            uint8_t *out, size_t out_cap, size_t *out_len);

/* Decoder counters, all modulo 2^32. */
typedef struct rs_stream_stats {
  uint32_t bytes_in;       /* bytes given to the decoder */
  uint32_t msgs_ok;        /* messages yielded (all valid) */
  uint32_t bytes_skipped;  /* bytes discarded: not part of a yielded message */
  uint32_t resyncs;        /* runs of skipped bytes (each loss of alignment) */
  uint32_t implausible;    /* candidates rejected by rs_msg_validate() */
  uint32_t crc_failures;   /* framed: CRC mismatch */
  uint32_t bad_length;     /* framed: sync seen but LEN != 20 */
  uint32_t truncated;      /* rs_stream_finish() found a partial frame */
} rs_stream_stats_t;

/* Decoder state: one instance per link; bounded (one frame of bytes). */
typedef struct rs_stream {
  rs_framing_t framing;
  size_t len;                /* bytes pending in buf */
  uint8_t buf[RS_FRAME_MAX]; /* candidate frame, buf[0] is its first byte */
  bool skipping;             /* last event was a skip (for resyncs) */
  bool aligned;              /* raw: buf[0] is known to start a message
                                (after a yield or an idle line) */
  bool confirmed;            /* raw: the candidate in buf passed the
                                overlap check */
  rs_stream_stats_t stats;
} rs_stream_t;

/* RS_ERR_ARG for an unknown framing. Zeroes counters. */
rs_status_t rs_stream_init(rs_stream_t *s, rs_framing_t framing);

/* Push one byte. Returns true and fills *out when the byte completes a valid
 * message. s and out must not be NULL (returns false if they are). */
bool rs_stream_push(rs_stream_t *s, uint8_t byte, rs_msg_t *out);

/* Feed a chunk: consumes bytes until the chunk ends or out[] is full.
 * *consumed (bytes used from data) and *n_out (messages written) are always
 * set; call again with data + *consumed when *consumed < len.
 * out may be NULL only if out_cap is 0 (then nothing is consumed). */
rs_status_t rs_stream_feed(rs_stream_t *s, const uint8_t *data, size_t len,
                           rs_msg_t *out, size_t out_cap,
                           size_t *consumed, size_t *n_out);

/* Bytes held for an incomplete candidate. */
size_t rs_stream_pending(const rs_stream_t *s);

/* End of capture: pending bytes are counted as skipped (and truncated++ if
 * any). The decoder stays usable. */
void rs_stream_finish(rs_stream_t *s);

/* The line went idle (UART idle-line event, read timeout longer than a few
 * character times): pending bytes are a cut-off message and are dropped as in
 * rs_stream_finish(); for raw framing the next byte is taken to start a
 * message (idle-gap framing, as Modbus RTU does). */
void rs_stream_idle(rs_stream_t *s);

/* Counters so far. */
const rs_stream_stats_t *rs_stream_get_stats(const rs_stream_t *s);

#ifdef __cplusplus
}
#endif

#endif /* RS485_RS_LINK_H */
