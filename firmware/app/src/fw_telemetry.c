#include "fw_telemetry.h"

static int emit_lcm(void *ctx, const char *channel, const uint8_t *msg, size_t n)
{
  fw_telem_sink *s = (fw_telem_sink *)ctx;
  /* The log first: a live provider that fails (a tcpq server gone) costs the
   * viewer its messages, not the log. */
  const int rc = (!s->lcm || lcm_publish(s->lcm, channel, msg, (unsigned)n) == 0) ? 0 : -1;
  if (s->live && lcm_publish(s->live, channel, msg, (unsigned)n) != 0) {
    s->live_errors++;
  }
  return rc;
}

int fw_telem_sink_fn(void *ctx, const void *rec)
{
  fw_telem_sink *s = (fw_telem_sink *)ctx;
  const fw_telem_rec *r = (const fw_telem_rec *)rec;
  int rc = 0;
  if (r->kind == FW_REC_EVENT && s->print_events) {
    fw_telem_print_event(r);
  }
  if ((s->lcm || s->live) && (r->kind == FW_REC_EVENT || r->kind == FW_REC_CYCLE)) {
    rc = fw_telem_encode(r, s->buf, sizeof s->buf, emit_lcm, s);
  }
  if (rc != 0) {
    s->publish_errors++;
  }
  return rc;
}
