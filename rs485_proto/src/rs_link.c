/* rs_link.c - raw / framed link framing, CRC-16, streaming decoder. */
#include "rs485/rs_link.h"

#include <string.h>

const char *rs_framing_name(rs_framing_t framing) {
  switch (framing) {
    case RS_FRAMING_RAW: return "raw";
    case RS_FRAMING_FRAMED: return "framed";
  }
  return "invalid";
}

rs_status_t rs_framing_from_name(const char *name, rs_framing_t *out) {
  if (name == NULL || out == NULL) return RS_ERR_NULL;
  if (strcmp(name, "raw") == 0) {
    *out = RS_FRAMING_RAW;
    return RS_OK;
  }
  if (strcmp(name, "framed") == 0) {
    *out = RS_FRAMING_FRAMED;
    return RS_OK;
  }
  return RS_ERR_PARSE;
}

size_t rs_frame_size(rs_framing_t framing) {
  switch (framing) {
    case RS_FRAMING_RAW: return RS_MSG_SIZE;
    case RS_FRAMING_FRAMED: return RS_FRAMED_SIZE;
  }
  return 0;
}

/* CRC-16/CCITT-FALSE, MSB first, a nibble (4 bits) per step: a 32-byte
 * table instead of 512 bytes, about 4x faster than bit by bit (bench_rs485). */
static const uint16_t k_crc16_nibble[16] = {0x0000u, 0x1021u, 0x2042u, 0x3063u, 0x4084u, 0x50A5u,
                                            0x60C6u, 0x70E7u, 0x8108u, 0x9129u, 0xA14Au, 0xB16Bu,
                                            0xC18Cu, 0xD1ADu, 0xE1CEu, 0xF1EFu};

uint16_t rs_crc16_update(uint16_t crc, const uint8_t *data, size_t len) {
  if (data == NULL) return crc;
  for (size_t i = 0; i < len; ++i) {
    const unsigned b = data[i];
    crc = (uint16_t)((unsigned)(crc << 4) ^ k_crc16_nibble[((unsigned)crc >> 12) ^ (b >> 4)]);
    crc = (uint16_t)((unsigned)(crc << 4) ^ k_crc16_nibble[((unsigned)crc >> 12) ^ (b & 0x0Fu)]);
  }
  return crc;
}

uint16_t rs_crc16(const uint8_t *data, size_t len) { return rs_crc16_update(RS_CRC16_INIT, data, len); }

rs_status_t rs_frame_encode(rs_framing_t framing, const rs_msg_t *msg, uint8_t *out, size_t out_cap,
                            size_t *out_len) {
  if (msg == NULL || out == NULL || out_len == NULL) return RS_ERR_NULL;
  const size_t need = rs_frame_size(framing);
  if (need == 0u) return RS_ERR_ARG;
  if (out_cap < need) return RS_ERR_BUF_TOO_SMALL;
  if (framing == RS_FRAMING_RAW) {
    (void)rs_msg_encode(msg, out, out_cap);
  } else {
    out[0] = RS_FRAMED_SYNC0;
    out[1] = RS_FRAMED_SYNC1;
    out[2] = (uint8_t)RS_MSG_SIZE;
    (void)rs_msg_encode(msg, &out[3], out_cap - 3u);
    /* CRC covers LEN and the message, not the sync pattern. */
    const uint16_t crc = rs_crc16(&out[2], 1u + RS_MSG_SIZE);
    out[3u + RS_MSG_SIZE] = (uint8_t)(crc >> 8);
    out[4u + RS_MSG_SIZE] = (uint8_t)(crc & 0xFFu);
  }
  *out_len = need;
  return RS_OK;
}

/* ------------------------------------------------------------- decoder */
rs_status_t rs_stream_init(rs_stream_t *s, rs_framing_t framing) {
  if (s == NULL) return RS_ERR_NULL;
  if (rs_frame_size(framing) == 0u) return RS_ERR_ARG;
  memset(s, 0, sizeof *s);
  s->framing = framing;
  return RS_OK;
}

/* Discard n bytes from the front of the candidate buffer. */
static void skip(rs_stream_t *s, size_t n) {
  if (n > s->len) n = s->len;
  s->stats.bytes_skipped += (uint32_t)n;
  if (!s->skipping) {
    s->stats.resyncs++;
    s->skipping = true;
  }
  s->aligned = false;
  s->confirmed = false;
  s->len -= n;
  memmove(s->buf, &s->buf[n], s->len);
}

/* Header-only plausibility of buf[at..at+3] (validation inspects no data). */
static bool raw_header_ok(const rs_stream_t *s, size_t at) {
  rs_msg_t m;
  m.cmd = (uint16_t)((unsigned)s->buf[at] | ((unsigned)s->buf[at + 1u] << 8));
  m.src = s->buf[at + 2u];
  m.dst = s->buf[at + 3u];
  return rs_msg_validate(&m) == RS_OK;
}

/* "00 00 .." is SET_ADDRESS from the host: a commissioning message that a
 * run of zero data bytes forms easily ("00 00 00 1x" before every header
 * whose command byte is 0x10..0x18, or after a reply header's dst 0x00).
 * While hunting it never wins against a stronger candidate nearby. */
static bool raw_header_weak(const rs_stream_t *s, size_t at) {
  return s->buf[at] == 0u && s->buf[at + 1u] == 0u;
}

static bool yield(rs_stream_t *s, const uint8_t *bytes, rs_msg_t *out) {
  (void)rs_msg_decode(bytes, RS_MSG_SIZE, out);
  s->stats.msgs_ok++;
  s->len = 0;
  s->skipping = false;
  s->aligned = true;
  s->confirmed = false;
  return true;
}

/* Bytes needed before an unaligned SET_ADDRESS candidate can be checked for
 * a stronger overlapping header at +1..+3. Only SET_ADDRESS yields: a general
 * "prefer the later header" rule would misfire on clean traffic, because
 * every 0x2xx request "cc 02 00 1x" with data starting 00 reads as
 * SEND_ACTUALPOSITION 1x -> 00 one byte later. */
#define RAW_OVERLAP 3u

/* Raw: slide one byte at a time until a plausible header starts buf, then
 * take the next 16 bytes as its data. */
static bool push_raw(rs_stream_t *s, rs_msg_t *out) {
  for (;;) {
    while (s->len >= 4u && !s->confirmed && !raw_header_ok(s, 0)) {
      s->stats.implausible++;
      skip(s, 1u);
    }
    if (s->len < 4u) return false;
    if (!s->confirmed) {
      if (!s->aligned && raw_header_weak(s, 0)) {
        if (s->len < 4u + RAW_OVERLAP) return false;
        size_t later = 0;
        for (size_t k = 1; k <= RAW_OVERLAP; ++k) {
          if (!raw_header_weak(s, k) && raw_header_ok(s, k)) {
            later = k;
            break;
          }
        }
        if (later != 0u) {
          /* The earlier candidate is rejected in favour of the later one. */
          s->stats.implausible++;
          skip(s, later);
          continue;
        }
      }
      s->confirmed = true;
    }
    if (s->len == RS_MSG_SIZE) return yield(s, s->buf, out);
    return false;
  }
}

/* Framed: sync, sync, LEN, message, CRC. Any mismatch drops one byte and
 * rescans the rest, so a real frame that starts inside a corrupt one is found. */
static bool push_framed(rs_stream_t *s, rs_msg_t *out) {
  while (s->len > 0u) {
    if (s->buf[0] != RS_FRAMED_SYNC0) {
      skip(s, 1u);
      continue;
    }
    if (s->len < 2u) return false;
    if (s->buf[1] != RS_FRAMED_SYNC1) {
      skip(s, 1u);
      continue;
    }
    if (s->len < 3u) return false;
    if (s->buf[2] != RS_MSG_SIZE) {
      s->stats.bad_length++;
      skip(s, 1u);
      continue;
    }
    if (s->len < RS_FRAMED_SIZE) return false;
    const uint16_t crc = rs_crc16(&s->buf[2], 1u + RS_MSG_SIZE);
    const uint16_t got =
        (uint16_t)(((unsigned)s->buf[3u + RS_MSG_SIZE] << 8) | (unsigned)s->buf[4u + RS_MSG_SIZE]);
    if (crc != got) {
      s->stats.crc_failures++;
      skip(s, 1u);
      continue;
    }
    rs_msg_t m;
    (void)rs_msg_decode(&s->buf[3], RS_MSG_SIZE, &m);
    if (rs_msg_validate(&m) != RS_OK) {
      /* Intact frame with an implausible message: a sender bug, not noise;
       * drop it whole rather than hunting for sync inside it. */
      s->stats.implausible++;
      skip(s, RS_FRAMED_SIZE);
      continue;
    }
    return yield(s, &s->buf[3], out);
  }
  return false;
}

bool rs_stream_push(rs_stream_t *s, uint8_t byte, rs_msg_t *out) {
  if (s == NULL || out == NULL) return false;
  /* Invariant: len < frame size on entry (a full candidate is always
   * resolved by the previous push), so this write stays inside buf. */
  if (s->len >= sizeof s->buf) skip(s, 1u);
  s->buf[s->len++] = byte;
  s->stats.bytes_in++;
  if (s->framing == RS_FRAMING_RAW) return push_raw(s, out);
  return push_framed(s, out);
}

rs_status_t rs_stream_feed(rs_stream_t *s, const uint8_t *data, size_t len, rs_msg_t *out,
                           size_t out_cap, size_t *consumed, size_t *n_out) {
  if (consumed != NULL) *consumed = 0;
  if (n_out != NULL) *n_out = 0;
  if (s == NULL || consumed == NULL || n_out == NULL) return RS_ERR_NULL;
  if (data == NULL && len > 0u) return RS_ERR_NULL;
  if (out == NULL && out_cap > 0u) return RS_ERR_NULL;
  size_t i = 0;
  size_t n = 0;
  while (i < len && n < out_cap) {
    if (rs_stream_push(s, data[i], &out[n])) ++n;
    ++i;
  }
  *consumed = i;
  *n_out = n;
  return RS_OK;
}

size_t rs_stream_pending(const rs_stream_t *s) { return s != NULL ? s->len : 0u; }

void rs_stream_finish(rs_stream_t *s) {
  if (s == NULL || s->len == 0u) return;
  s->stats.truncated++;
  skip(s, s->len);
}

void rs_stream_idle(rs_stream_t *s) {
  if (s == NULL) return;
  rs_stream_finish(s);
  s->aligned = true;
  s->confirmed = false;
}

const rs_stream_stats_t *rs_stream_get_stats(const rs_stream_t *s) { return s != NULL ? &s->stats : NULL; }
