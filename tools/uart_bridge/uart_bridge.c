/* jaco-uart-bridge, the frame side: every good LCM frame of the MCU goes to
 * LCM as it came (channel and payload bytes untouched), the decoder's
 * counters become the run summary. */
#define _POSIX_C_SOURCE 200809L
#include "uart_bridge.h"

#include <inttypes.h>
#include <string.h>

void ub_bridge_init(ub_bridge *b, ub_publish_fn publish, void *ctx)
{
  memset(b, 0, sizeof *b);
  telem_frame_decoder_init(&b->dec);
  b->publish = publish;
  b->ctx = ctx;
}

static void take(ub_bridge *b, const telem_frame *f)
{
  if (f->kind != TELEM_FRAME_LCM) {
    b->not_lcm++;
    return;
  }
  if (!b->publish) {
    return;
  }
  /* lcm_publish takes a C string: a NUL inside would publish on another
   * channel than the MCU named. */
  char channel[TELEM_FRAME_CHANNEL_MAX + 1];
  if (memchr(f->channel, '\0', f->channel_len) != NULL) {
    b->publish_errors++;
    return;
  }
  memcpy(channel, f->channel, f->channel_len);
  channel[f->channel_len] = '\0';
  if (b->publish(b->ctx, channel, f->payload, f->payload_len) == 0) {
    b->published++;
  } else {
    b->publish_errors++;
  }
}

void ub_bridge_feed(ub_bridge *b, const uint8_t *p, size_t n)
{
  telem_frame f;
  b->bytes_in += n;
  for (size_t i = 0; i < n; i++) {
    if (telem_frame_push(&b->dec, p[i], &f)) {
      take(b, &f);
      /* Frames a broken length had covered are complete already. */
      while (telem_frame_next(&b->dec, &f)) {
        take(b, &f);
      }
    }
  }
}

void ub_bridge_finish(ub_bridge *b)
{
  telem_frame f;
  b->held_at_end += telem_frame_held(&b->dec);
  while (telem_frame_flush(&b->dec, &f)) {
    take(b, &f);
  }
}

size_t ub_bridge_stop_frame(ub_bridge *b, uint8_t *out, size_t cap)
{
  size_t n = 0;
  if (telem_frame_encode(out, cap, &n, TELEM_FRAME_STOP, b->tx_seq, NULL, 0, NULL, 0) != TELEM_FRAME_OK) {
    return 0;
  }
  b->tx_seq++;
  return n;
}

void ub_bridge_summary(const ub_bridge *b, FILE *f, const char *ended_by, double seconds)
{
  const telem_frame_counters *c = &b->dec.c;
  fprintf(f, "jaco-uart-bridge summary\n");
  fprintf(f, "  seconds: %.3f\n", seconds);
  fprintf(f, "  bytes read: %" PRIu64 "\n", b->bytes_in);
  fprintf(f, "  good frames: %" PRIu64 "\n", c->frames);
  fprintf(f, "  frames published: %" PRIu64 "\n", b->published);
  fprintf(f, "  publish errors: %" PRIu64 "\n", b->publish_errors);
  fprintf(f, "  frames not LCM: %" PRIu64 "\n", b->not_lcm);
  fprintf(f, "  CRC errors: %" PRIu64 "\n", c->crc_errors);
  fprintf(f, "  bad headers: %" PRIu64 "\n", c->bad_headers);
  fprintf(f, "  skipped bytes: %" PRIu64 "\n", c->skipped_bytes);
  fprintf(f, "  incomplete frame bytes at end: %" PRIu64 "\n", b->held_at_end);
  fprintf(f, "  frames lost by sequence gaps: %" PRIu64 "\n", c->seq_gaps);
  fprintf(f, "  stop requests sent: %" PRIu64 "\n", b->stops_sent);
  fprintf(f, "  ended by: %s\n", ended_by);
  fflush(f);
}
