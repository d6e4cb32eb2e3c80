/* Golden set of the model self-test (see model_golden.h). Freestanding: no printf. */
#include "model_golden.h"

#include <stddef.h>
#include <string.h>

#include "jaco/model.h"

/* Numerical Recipes LCG: the same integer sequence on every target. */
static uint32_t lcg(uint32_t *s) {
  *s = *s * 1664525u + 1013904223u;
  return *s;
}
/* Uniform-ish integer in [-range, range]. */
static int32_t lcg_range(uint32_t *s, int32_t range) {
  uint32_t span = 2u * (uint32_t)range + 1u;
  return (int32_t)(lcg(s) % span) - range;
}

typedef struct {
  char buf[4096];
  size_t n;
} line_t;

static void line_putc(line_t *L, char c) {
  if (L->n + 1 < sizeof L->buf) L->buf[L->n++] = c;
  L->buf[L->n] = '\0';
}
static void line_hex(line_t *L, uint64_t v, int digits) {
  static const char hx[] = "0123456789abcdef";
  line_putc(L, ' ');
  for (int i = digits - 1; i >= 0; --i) line_putc(L, hx[(v >> (4 * i)) & 0xFu]);
}
static void line_u32(line_t *L, uint32_t v) { line_hex(L, v, 8); }
static void line_begin(line_t *L, const char *tag, int idx) {
  L->n = 0;
  L->buf[0] = '\0';
  for (const char *p = tag; *p; ++p) line_putc(L, *p);
  line_hex(L, (uint64_t)idx, 2);
}
static void put_x(line_t *L, const int32_t *v, int n) {
  for (int i = 0; i < n; ++i) line_u32(L, (uint32_t)v[i]);
}
static void put_f(line_t *L, const float *v, int n) {
  for (int i = 0; i < n; ++i) {
    uint32_t b;
    memcpy(&b, &v[i], sizeof b);
    line_u32(L, b);
  }
}
static void put_d(line_t *L, const double *v, int n) {
  for (int i = 0; i < n; ++i) {
    uint64_t b;
    memcpy(&b, &v[i], sizeof b);
    line_hex(L, b, 16);
  }
}

#define GCAT_STR_(x) #x
#define GCAT_STR(x) GCAT_STR_(x)

#define GS x
#define GR int32_t
#define GIN(raw) ((int32_t)(raw))
#define PUT put_x
#include "model_golden_body.inc"
#undef GS
#undef GR
#undef GIN
#undef PUT

/* Q20 integers are exact in float below 2^24 and the scaling is by a power of two. */
#define GS f
#define GR float
#define GIN(raw) ((float)(int32_t)(raw) * (1.0f / 1048576.0f))
#define PUT put_f
#include "model_golden_body.inc"
#undef GS
#undef GR
#undef GIN
#undef PUT

#define GS d
#define GR double
#define GIN(raw) ((double)(int32_t)(raw) * (1.0 / 1048576.0))
#define PUT put_d
#include "model_golden_body.inc"
#undef GS
#undef GR
#undef GIN
#undef PUT

int jcm_golden_run(jcm_golden_emit_fn emit, void *ctx) {
  int total = 0, n;
  if ((n = golden_x_run(emit, ctx)) < 0) return -1;
  total += n;
  if ((n = golden_f_run(emit, ctx)) < 0) return -1;
  total += n;
  if ((n = golden_d_run(emit, ctx)) < 0) return -1;
  total += n;
  line_t L;
  L.n = 0;
  L.buf[0] = '\0';
  const char *e = "end";
  for (const char *p = e; *p; ++p) line_putc(&L, *p);
  line_hex(&L, (uint64_t)total, 4);
  emit(ctx, L.buf);
  return total + 1;
}
