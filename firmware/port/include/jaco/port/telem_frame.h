/* Port contract: the frame that carries LCM messages over a byte line (an
 * MCU's telemetry UART) and the operator's stop request back, so that a
 * bridge on the PC (jaco-uart-bridge) can republish each message on LCM
 * unchanged. Plain C11, freestanding: no allocation, no OS; written once for
 * both ends (the MCU port encodes messages and decodes stop requests, the
 * bridge the other way round). docs/mcu.md describes the format.
 *
 * One frame, all multi-byte fields little-endian:
 *   off  size  field
 *   0    2     sync 0xA5 0xC3
 *   2    1     kind: TELEM_FRAME_LCM (MCU -> PC), TELEM_FRAME_STOP (PC -> MCU)
 *   3    1     channel length c, 0..TELEM_FRAME_CHANNEL_MAX (0 for a stop)
 *   4    2     payload length p, 0..TELEM_FRAME_PAYLOAD_MAX
 *   6    2     sequence number of the sender, +1 per frame (wraps): the
 *              receiver counts the frames lost on the line from its gaps
 *   8    c     channel name (no terminator)
 *   8+c  p     payload: the LCM message exactly as lcm_publish takes it
 *   8+c+p 4    CRC-32 (IEEE 802.3, reflected, as zlib's crc32) of bytes 2 .. 8+c+p-1
 * A receiver that meets a bad header (unknown kind, lengths over the maxima)
 * or a bad CRC counts it and looks for the next sync from the byte after the
 * failed sync, so one flipped byte costs at most the frames it overlaps. */
#ifndef JACO_PORT_TELEM_FRAME_H
#define JACO_PORT_TELEM_FRAME_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define TELEM_FRAME_SYNC0 0xA5u
#define TELEM_FRAME_SYNC1 0xC3u
#define TELEM_FRAME_HEADER 8u
#define TELEM_FRAME_CRC 4u
#define TELEM_FRAME_CHANNEL_MAX 63u
/* The largest LCM message of jaco-fw (jaco.fw_joint_state_t) is 664 bytes. */
#define TELEM_FRAME_PAYLOAD_MAX 1024u
#define TELEM_FRAME_MAX (TELEM_FRAME_HEADER + TELEM_FRAME_CHANNEL_MAX + TELEM_FRAME_PAYLOAD_MAX + TELEM_FRAME_CRC)

typedef enum {
  TELEM_FRAME_LCM = 1,  /* an LCM message on a channel */
  TELEM_FRAME_STOP = 2  /* the operator asks for a controlled stop (no channel, no payload) */
} telem_frame_kind;

typedef enum {
  TELEM_FRAME_OK = 0,
  TELEM_FRAME_ERR_ARG,      /* NULL, unknown kind, channel or payload over its maximum */
  TELEM_FRAME_ERR_SPACE     /* the output buffer cannot hold the frame */
} telem_frame_status;

/* CRC-32 (IEEE, reflected, init and final xor 0xFFFFFFFF) of n bytes,
 * continuing from crc (start with 0). Bitwise: no table in flash. */
uint32_t telem_frame_crc32(uint32_t crc, const uint8_t *p, size_t n);

/* Bytes of the frame for a channel of channel_len and a payload of payload_len. */
size_t telem_frame_size(size_t channel_len, size_t payload_len);

/* Writes one frame into out[cap]; *n_out is its size. Nothing is written on
 * an error. */
telem_frame_status telem_frame_encode(uint8_t *out, size_t cap, size_t *n_out, telem_frame_kind kind,
                                      uint16_t seq, const char *channel, size_t channel_len,
                                      const uint8_t *payload, size_t payload_len);

/* A decoded frame; channel and payload point into the decoder's buffer and
 * stay valid until the next telem_frame_push. */
typedef struct {
  telem_frame_kind kind;
  uint16_t seq;
  const char *channel;   /* channel_len bytes, not terminated */
  size_t channel_len;
  const uint8_t *payload;
  size_t payload_len;
} telem_frame;

/* Counters of a decoder, never reset but by telem_frame_decoder_init. */
typedef struct {
  uint64_t frames;        /* good frames */
  uint64_t crc_errors;    /* a complete frame whose CRC did not match */
  uint64_t bad_headers;   /* a sync followed by an impossible header */
  uint64_t skipped_bytes; /* bytes that were not part of a good frame */
  uint64_t seq_gaps;      /* frames missing by the sequence numbers (lost on the line) */
} telem_frame_counters;

/* A streaming decoder: bytes in one at a time, at most one frame out per byte. */
typedef struct {
  uint8_t buf[TELEM_FRAME_MAX];
  size_t len;              /* bytes held in buf, from a sync on */
  size_t need;             /* bytes the frame in buf has, once its header is in; 0 before */
  bool have_seq;
  uint16_t next_seq;
  telem_frame_counters c;
} telem_frame_decoder;

void telem_frame_decoder_init(telem_frame_decoder *d);

/* Feeds one byte; true when it completed a good frame, then in *out. A
 * resynchronisation rescans the bytes held (so a frame starting inside a
 * broken one is still found): one push may take O(TELEM_FRAME_MAX) steps. */
bool telem_frame_push(telem_frame_decoder *d, uint8_t byte, telem_frame *out);

/* A frame already complete among the bytes held, without a new byte: after a
 * resynchronisation several may be (the broken frame's length covered them).
 * Call after every push that returned true, until false, so no frame waits
 * for later bytes. */
bool telem_frame_next(telem_frame_decoder *d, telem_frame *out);

/* The stream has ended: the incomplete frame held (if any) is broken. Rescans
 * the bytes after its sync for good frames, one per call; false when none is
 * left, and then every byte that was held is counted in skipped_bytes and the
 * decoder is empty. */
bool telem_frame_flush(telem_frame_decoder *d, telem_frame *out);

/* Bytes held that are not part of a frame handed out (an incomplete frame). */
size_t telem_frame_held(const telem_frame_decoder *d);

#ifdef __cplusplus
}
#endif
#endif
