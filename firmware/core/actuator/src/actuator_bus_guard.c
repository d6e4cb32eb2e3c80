/* Bus guard: the allow-list check right before the port's write (jaco/actuator.h). */
#include <string.h>

#include "jaco/actuator.h"

/* Where the 20 message bytes sit in a frame: raw frames are the message,
 * framed ones start with A5 5A LEN (docs/protocol.md, "Link framing"). */
static size_t msg_offset(rs_framing_t framing) { return framing == RS_FRAMING_FRAMED ? 3u : 0u; }

static const jc_guard_rule *find_rule(const jc_bus_guard *g, uint16_t cmd) {
  for (size_t i = 0; i < g->n_rules; ++i)
    if (g->rules[i].cmd == cmd) return &g->rules[i];
  return NULL;
}

/* One frame: the message it carries if it is allowed, else false (*m still
 * holds what could be read, for the report). */
static bool frame_allowed(const jc_bus_guard *g, const uint8_t *frame, size_t fsize, rs_msg_t *m) {
  memset(m, 0, sizeof(*m));
  m->cmd = 0xFFFFu;
  rs_msg_t got;
  if (rs_msg_decode(frame + msg_offset(g->framing), RS_MSG_SIZE, &got) != RS_OK) return false;
  *m = got;
  /* The frame must be exactly what the encoder makes of the message: sync,
   * length and CRC right, nothing hidden in the framing. */
  uint8_t again[RS_FRAME_MAX];
  size_t n = 0;
  if (rs_frame_encode(g->framing, &got, again, sizeof(again), &n) != RS_OK || n != fsize ||
      memcmp(again, frame, fsize) != 0)
    return false;
  if (rs_msg_validate(&got) != RS_OK) return false;
  if (!rs_addr_is_host(got.src) || !rs_addr_is_joint(got.dst)) return false;
  const jc_guard_rule *r = find_rule(g, got.cmd);
  if (r == NULL) return false;
  if (r->zero_data) {
    for (size_t i = 0; i < sizeof(got.data); ++i)
      if (got.data[i] != 0u) return false;
  }
  return true;
}

static bool check(const jc_bus_guard *g, const uint8_t *buf, size_t len, rs_msg_t *bad) {
  const size_t fsize = rs_frame_size(g->framing);
  memset(bad, 0, sizeof(*bad));
  bad->cmd = 0xFFFFu;
  if (buf == NULL || fsize == 0u || len == 0u || len % fsize != 0u) return false;
  for (size_t at = 0; at < len; at += fsize)
    if (!frame_allowed(g, buf + at, fsize, bad)) return false;
  return true;
}

bool jc_bus_guard_allows(const jc_bus_guard *g, const uint8_t *buf, size_t len) {
  rs_msg_t bad;
  return g != NULL && check(g, buf, len, &bad);
}

static int32_t guard_write(void *ctx, const uint8_t *buf, size_t len) {
  jc_bus_guard *g = (jc_bus_guard *)ctx;
  rs_msg_t bad;
  if (!check(g, buf, len, &bad)) {
    g->writes_refused++;
    if (!g->refused_any) {
      g->refused_any = true;
      g->first_refused_cmd = bad.cmd;
      g->first_refused_dst = bad.dst;
    }
    return -1;
  }
  const int32_t n = g->inner.write(g->inner.ctx, buf, len);
  if (n == (int32_t)len) {
    g->writes_passed++;
    g->msgs_passed += (uint32_t)(len / rs_frame_size(g->framing));
  }
  return n;
}

static int32_t guard_read(void *ctx, uint8_t *buf, size_t cap, int64_t deadline_ns) {
  jc_bus_guard *g = (jc_bus_guard *)ctx;
  return g->inner.read(g->inner.ctx, buf, cap, deadline_ns);
}

jc_act_status jc_bus_guard_init(jc_bus_guard *g, const jc_bus *inner, rs_framing_t framing,
                                const jc_guard_rule *rules, size_t n_rules) {
  if (g == NULL || inner == NULL || inner->write == NULL || inner->read == NULL || (rules == NULL && n_rules > 0u))
    return JC_ACT_ERR_NULL;
  memset(g, 0, sizeof(*g));
  if (rs_frame_size(framing) == 0u) return JC_ACT_ERR_CONFIG;
  g->inner = *inner;
  g->framing = framing;
  g->rules = rules;
  g->n_rules = n_rules;
  return JC_ACT_OK;
}

jc_bus jc_bus_guard_seam(jc_bus_guard *g) {
  jc_bus b;
  b.ctx = g;
  b.write = guard_write;
  b.read = guard_read;
  return b;
}
