/* libFuzzer target for the streaming decoder, both framings.
 * Input byte 0 selects the framing (bit 0) and seeds the chunk sizes; the
 * rest is the bus byte stream. Asserts (abort on failure) that every
 * yielded message passes validation, re-encodes and re-decodes to itself
 * (after an idle line),
 * survives every typed decoder, and that the counters stay consistent. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "rs485/rs485.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define CHECK(c) \
  do {           \
    if (!(c)) abort(); \
  } while (0)

static void check_counters(const rs_stream_t *s) {
  const rs_stream_stats_t *st = rs_stream_get_stats(s);
  const uint32_t unit = (uint32_t)rs_frame_size(s->framing);
  CHECK(st->bytes_in == st->msgs_ok * unit + st->bytes_skipped + (uint32_t)rs_stream_pending(s));
  CHECK(rs_stream_pending(s) < unit);
  CHECK(st->resyncs <= st->bytes_skipped);
}

static void exercise_decoders(const rs_msg_t *m) {
  union {
    rs_motion_state_t ms;
    rs_position_cmd_t pc;
    rs_position_current_t pcu;
    rs_pos_torque_cmd_t pt;
    rs_pos_all_values_cmd_t pav;
    rs_all_values_2_t v2;
    rs_all_values_3_t v3;
    rs_ack_t ack;
    rs_torque_safety_t ts;
    rs_torque_validation_t tv;
    rs_switch_mode_reply_t sr;
    rs_error_report_t er;
    rs_torque_filters_t tf;
    rs_torque_limits_t tl;
    rs_torque_feedforward_t tff;
    rs_torque_params1_t p1;
    rs_torque_params2_t p2;
    rs_raw_payload_t raw;
  } u;
  uint32_t w = 0;
  bool b = false;
  rs_codec_cfg_t cfg;
  rs_codec_cfg_default(&cfg);
  cfg.reply_flag_word = 1;
  /* Exactly the decoder of the message's own command must accept it. */
  int ok = 0;
  ok += rs_dec_actual_position(m, &u.ms) == RS_OK;
  ok += rs_dec_all_values_1(m, &u.ms) == RS_OK;
  ok += rs_dec_position_cmd(m, &u.pc) == RS_OK;
  ok += rs_dec_position_current(m, &u.pcu) == RS_OK;
  ok += rs_dec_pos_torque_cmd(m, &u.pt, NULL) == RS_OK;
  (void)rs_dec_pos_torque_cmd(m, &u.pt, &cfg);
  (void)rs_dec_pos_all_values_cmd(m, &u.pav); /* same bytes, other use of 0x14 */
  ok += rs_dec_all_values_2(m, &u.v2) == RS_OK;
  ok += rs_dec_all_values_3(m, &u.v3) == RS_OK;
  ok += rs_dec_ack(m, &u.ack, &b) == RS_OK;
  ok += rs_dec_torque_safety(m, &u.ts) == RS_OK;
  ok += rs_dec_torque_validation(m, &u.tv) == RS_OK;
  ok += rs_dec_switch_mode_request(m, &w, &b) == RS_OK;
  ok += rs_dec_switch_mode_reply(m, &u.sr) == RS_OK;
  ok += rs_dec_error_report(m, &u.er) == RS_OK;
  ok += rs_dec_clear_fault(m, &w) == RS_OK;
  ok += rs_dec_torque_filters(m, &u.tf) == RS_OK;
  ok += rs_dec_torque_limits(m, &u.tl) == RS_OK;
  ok += rs_dec_torque_feedforward(m, &u.tff) == RS_OK;
  ok += rs_dec_torque_params1(m, &u.p1) == RS_OK;
  ok += rs_dec_torque_params2(m, &u.p2) == RS_OK;
  CHECK(rs_dec_raw(m, &u.raw) == RS_OK);
  CHECK(ok <= 1);
  CHECK(rs_cmd_find(m->cmd) != NULL);
  CHECK(strcmp(rs_cmd_name(m->cmd), "UNKNOWN") != 0);
  /* Both text forms fit their documented buffers and report their length. */
  char text[RS_TEXT_JSON_MAX];
  size_t len = 0;
  CHECK(rs_text_line(m, &cfg, true, text, RS_TEXT_LINE_MAX, &len) == RS_OK);
  CHECK(len == strlen(text));
  CHECK(rs_text_json(m, NULL, text, sizeof text, &len) == RS_OK);
  CHECK(len == strlen(text) && text[0] == '{' && text[len - 1] == '}');
}

static void check_message(rs_framing_t f, const rs_msg_t *m) {
  CHECK(rs_msg_validate(m) == RS_OK);
  exercise_decoders(m);
  /* Re-encode and decode with a fresh decoder: identical. */
  uint8_t frame[RS_FRAME_MAX];
  size_t n = 0;
  CHECK(rs_frame_encode(f, m, frame, sizeof frame, &n) == RS_OK);
  CHECK(n == rs_frame_size(f));
  rs_stream_t s2;
  CHECK(rs_stream_init(&s2, f) == RS_OK);
  /* After an idle line the decoder is aligned: a lone message then decodes
   * exactly (unaligned, a SET_ADDRESS may lose its tie to a header inside
   * its own data, by design: see rs_link.h). */
  rs_stream_idle(&s2);
  rs_msg_t back;
  size_t used = 0, k = 0;
  CHECK(rs_stream_feed(&s2, frame, n, &back, 1, &used, &k) == RS_OK);
  CHECK(k == 1 && used == n);
  CHECK(rs_msg_equal(m, &back));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1) return 0;
  const rs_framing_t f = (data[0] & 1u) ? RS_FRAMING_FRAMED : RS_FRAMING_RAW;
  uint32_t seed = (uint32_t)data[0] * 2654435761u + 1u;
  data++;
  size--;

  rs_stream_t s;
  CHECK(rs_stream_init(&s, f) == RS_OK);
  rs_msg_t out[3];
  size_t pos = 0;
  uint32_t yielded = 0;
  while (pos < size) {
    seed = seed * 1103515245u + 12345u;
    size_t chunk = 1u + (seed >> 16) % 41u;
    if (chunk > size - pos) chunk = size - pos;
    size_t off = 0;
    while (off < chunk) {
      size_t used = 0, k = 0;
      CHECK(rs_stream_feed(&s, data + pos + off, chunk - off, out, 3, &used, &k) == RS_OK);
      CHECK(k <= 3 && used <= chunk - off);
      CHECK(used > 0 || k > 0);
      for (size_t i = 0; i < k; ++i) check_message(f, &out[i]);
      yielded += (uint32_t)k;
      off += used;
      check_counters(&s);
    }
    pos += chunk;
    /* Occasionally an idle line between chunks. */
    if (((seed >> 8) & 0x3Fu) == 0u) {
      rs_stream_idle(&s);
      check_counters(&s);
    }
  }
  CHECK(s.stats.msgs_ok == yielded);
  rs_stream_finish(&s);
  check_counters(&s);
  CHECK(rs_stream_pending(&s) == 0);
  CHECK(s.stats.bytes_in == (uint32_t)size);
  return 0;
}
