/* The telemetry frame (jaco/port/telem_frame.h): encoder, CRC-32 and the
 * streaming decoder. Plain C11, no allocation. */
#include "jaco/port/telem_frame.h"

#include <string.h>

uint32_t telem_frame_crc32(uint32_t crc, const uint8_t *p, size_t n)
{
  crc = ~crc;
  for (size_t i = 0; i < n; i++) {
    crc ^= p[i];
    for (int k = 0; k < 8; k++) {
      crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
  }
  return ~crc;
}

size_t telem_frame_size(size_t channel_len, size_t payload_len)
{
  return TELEM_FRAME_HEADER + channel_len + payload_len + TELEM_FRAME_CRC;
}

static void put16(uint8_t *p, uint16_t v)
{
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)(v >> 8);
}

static uint16_t get16(const uint8_t *p) { return (uint16_t)(p[0] | (p[1] << 8)); }

static uint32_t get32(const uint8_t *p)
{
  return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* A header the format allows: a known kind, lengths within the maxima, and a
 * stop request without channel or payload. */
static bool header_ok(unsigned kind, size_t channel_len, size_t payload_len)
{
  if (channel_len > TELEM_FRAME_CHANNEL_MAX || payload_len > TELEM_FRAME_PAYLOAD_MAX) {
    return false;
  }
  if (kind == TELEM_FRAME_LCM) {
    return channel_len > 0u;
  }
  if (kind == TELEM_FRAME_STOP) {
    return channel_len == 0u && payload_len == 0u;
  }
  return false;
}

telem_frame_status telem_frame_encode(uint8_t *out, size_t cap, size_t *n_out, telem_frame_kind kind,
                                      uint16_t seq, const char *channel, size_t channel_len,
                                      const uint8_t *payload, size_t payload_len)
{
  if (!out || !n_out || (channel_len > 0u && !channel) || (payload_len > 0u && !payload) ||
      !header_ok((unsigned)kind, channel_len, payload_len)) {
    return TELEM_FRAME_ERR_ARG;
  }
  const size_t n = telem_frame_size(channel_len, payload_len);
  if (cap < n) {
    return TELEM_FRAME_ERR_SPACE;
  }
  out[0] = TELEM_FRAME_SYNC0;
  out[1] = TELEM_FRAME_SYNC1;
  out[2] = (uint8_t)kind;
  out[3] = (uint8_t)channel_len;
  put16(out + 4, (uint16_t)payload_len);
  put16(out + 6, seq);
  if (channel_len > 0u) {
    memcpy(out + TELEM_FRAME_HEADER, channel, channel_len);
  }
  if (payload_len > 0u) {
    memcpy(out + TELEM_FRAME_HEADER + channel_len, payload, payload_len);
  }
  const size_t body = TELEM_FRAME_HEADER + channel_len + payload_len;
  const uint32_t crc = telem_frame_crc32(0u, out + 2, body - 2u);
  put16(out + body, (uint16_t)(crc & 0xFFFFu));
  put16(out + body + 2u, (uint16_t)(crc >> 16));
  *n_out = n;
  return TELEM_FRAME_OK;
}

void telem_frame_decoder_init(telem_frame_decoder *d)
{
  memset(d, 0, sizeof *d);
}

/* Drops the first k bytes held. */
static void drop(telem_frame_decoder *d, size_t k, bool count)
{
  if (k > d->len) {
    k = d->len;
  }
  memmove(d->buf, d->buf + k, d->len - k);
  d->len -= k;
  if (count) {
    d->c.skipped_bytes += k;
  }
}

/* The frame handed out last is consumed once the caller asks for more. */
static void consume(telem_frame_decoder *d)
{
  if (d->need > 0u) {
    drop(d, d->need, false);
    d->need = 0;
  }
}

/* Looks for a good frame at the start of the bytes held, dropping what cannot
 * start one. True with *out filled when one is complete. */
static bool scan(telem_frame_decoder *d, telem_frame *out)
{
  for (;;) {
    size_t k = 0;
    while (k < d->len && d->buf[k] != TELEM_FRAME_SYNC0) {
      k++;
    }
    if (k > 0u) {
      drop(d, k, true);
    }
    if (d->len < 2u) {
      return false;
    }
    if (d->buf[1] != TELEM_FRAME_SYNC1) {
      drop(d, 1u, true);
      continue;
    }
    if (d->len < TELEM_FRAME_HEADER) {
      return false;
    }
    const unsigned kind = d->buf[2];
    const size_t ch = d->buf[3];
    const size_t pl = get16(d->buf + 4);
    if (!header_ok(kind, ch, pl)) {
      d->c.bad_headers++;
      drop(d, 1u, true);
      continue;
    }
    const size_t need = telem_frame_size(ch, pl);
    if (d->len < need) {
      return false;
    }
    const size_t body = need - TELEM_FRAME_CRC;
    if (telem_frame_crc32(0u, d->buf + 2, body - 2u) != get32(d->buf + body)) {
      d->c.crc_errors++;
      drop(d, 1u, true);
      continue;
    }
    const uint16_t seq = get16(d->buf + 6);
    if (d->have_seq && seq != d->next_seq) {
      d->c.seq_gaps += (uint16_t)(seq - d->next_seq);
    }
    d->have_seq = true;
    d->next_seq = (uint16_t)(seq + 1u);
    d->c.frames++;
    d->need = need;
    out->kind = (telem_frame_kind)kind;
    out->seq = seq;
    out->channel = (const char *)(d->buf + TELEM_FRAME_HEADER);
    out->channel_len = ch;
    out->payload = d->buf + TELEM_FRAME_HEADER + ch;
    out->payload_len = pl;
    return true;
  }
}

bool telem_frame_push(telem_frame_decoder *d, uint8_t byte, telem_frame *out)
{
  consume(d);
  if (d->len == sizeof d->buf) {
    /* Cannot happen (a frame is complete at TELEM_FRAME_MAX bytes at the
     * latest), kept so that no input can write past the buffer. */
    drop(d, 1u, true);
  }
  d->buf[d->len++] = byte;
  telem_frame tmp;
  return scan(d, out ? out : &tmp);
}

bool telem_frame_next(telem_frame_decoder *d, telem_frame *out)
{
  telem_frame tmp;
  consume(d);
  return scan(d, out ? out : &tmp);
}

bool telem_frame_flush(telem_frame_decoder *d, telem_frame *out)
{
  telem_frame tmp;
  consume(d);
  while (d->len > 0u) {
    if (scan(d, out ? out : &tmp)) {
      return true;
    }
    /* What is left starts an incomplete frame (or is a lone sync byte):
     * no more bytes will complete it. */
    drop(d, 1u, true);
  }
  return false;
}

size_t telem_frame_held(const telem_frame_decoder *d)
{
  return d->len - d->need;
}
