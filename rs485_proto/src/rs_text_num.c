/* rs_text_num.c - number formatters of the text format, without printf.
 *
 * A float32 is m * 2^e with a 24-bit m and e in [-149, 104]. Its exact decimal
 * value is an integer N = m * 2^e (e >= 0) or N = m * 5^-e scaled by 10^e
 * (e < 0), at most 2^371: a small fixed-size big integer holds it, its decimal
 * digits are exact, and rounding them to nine digits gives what a correctly
 * rounding "%.9g" prints. Nine significant digits identify every float32. */
#include "rs485/rs_text.h"

#include <string.h>

/* 12 limbs of 32 bits hold 2^24 * 5^149 < 2^371. */
#define BIG_LIMBS 12u
#define F32_DIGITS 9 /* significant digits of the %.9g form */
#define DEC_DIGITS_MAX 120u /* digits of N: 2^371 < 10^112 */

typedef struct big {
  uint32_t limb[BIG_LIMBS]; /* little-endian */
  unsigned n;               /* limbs in use; 0 for the value 0 */
} big_t;

static void big_mul(big_t *b, uint32_t k) {
  uint64_t carry = 0;
  for (unsigned i = 0; i < b->n; ++i) {
    const uint64_t p = (uint64_t)b->limb[i] * k + carry;
    b->limb[i] = (uint32_t)p;
    carry = p >> 32;
  }
  if (carry != 0u && b->n < BIG_LIMBS) b->limb[b->n++] = (uint32_t)carry;
}

/* Divides in place; returns the remainder. */
static uint32_t big_divmod(big_t *b, uint32_t d) {
  uint64_t r = 0;
  for (unsigned i = b->n; i-- > 0;) {
    const uint64_t cur = (r << 32) | b->limb[i];
    b->limb[i] = (uint32_t)(cur / d);
    r = cur % d;
  }
  while (b->n > 0u && b->limb[b->n - 1u] == 0u) --b->n;
  return (uint32_t)r;
}

/* Each formatter builds its text in a local buffer that always holds it (at most
 * 15 characters: "-1.23456789e-38") and copies it out once, bounded by cap. */
typedef struct num {
  char c[RS_TEXT_NUM_MAX];
  size_t n;
} num_t;

static void put_c(num_t *t, char c) { t->c[t->n++] = c; }

static void put_s(num_t *t, const char *s) {
  while (*s != '\0') put_c(t, *s++);
}

static rs_status_t copy_out(const num_t *t, char *buf, size_t cap, size_t *len_out) {
  if (buf == NULL) return RS_ERR_NULL;
  const size_t n = cap == 0u ? 0u : (t->n < cap ? t->n : cap - 1u);
  if (cap > 0u) {
    memcpy(buf, t->c, n);
    buf[n] = '\0';
  }
  if (len_out != NULL) *len_out = n;
  return n == t->n && cap > 0u ? RS_OK : RS_ERR_BUF_TOO_SMALL;
}

/* Decimal digits of b (destroyed), most significant first; returns the count. */
static size_t big_digits(big_t *b, char *dig) {
  char rev[DEC_DIGITS_MAX];
  size_t n = 0;
  while (b->n > 0u) {
    uint32_t chunk = big_divmod(b, 1000000000u);
    /* Nine digits per chunk; the leading chunk's zeros are trimmed below. */
    for (unsigned k = 0; k < 9u && n < DEC_DIGITS_MAX; ++k) {
      rev[n++] = (char)('0' + (int)(chunk % 10u));
      chunk /= 10u;
    }
  }
  while (n > 1u && rev[n - 1u] == '0') --n;
  if (n == 0u) rev[n++] = '0';
  for (size_t i = 0; i < n; ++i) dig[i] = rev[n - 1u - i];
  return n;
}

rs_status_t rs_text_f32(float value, char *buf, size_t cap, size_t *len_out) {
  num_t o = {{0}, 0};
  const uint32_t bits = rs_f32_to_bits(value);
  const bool neg = (bits >> 31) != 0u;
  const uint32_t biased = (bits >> 23) & 0xFFu;
  const uint32_t frac = bits & 0x7FFFFFu;
  if (biased == 0xFFu) {
    put_s(&o, frac != 0u ? "nan" : (neg ? "-inf" : "inf"));
    return copy_out(&o, buf, cap, len_out);
  }
  if (neg) put_c(&o, '-');
  if (biased == 0u && frac == 0u) {
    put_c(&o, '0');
    return copy_out(&o, buf, cap, len_out);
  }
  const uint32_t m = biased == 0u ? frac : (frac | 0x800000u);
  const int e = biased == 0u ? -149 : (int)biased - 150;

  /* value = N * 10^-k exactly. */
  big_t b;
  b.limb[0] = m;
  b.n = 1;
  int k = 0;
  if (e >= 0) {
    for (int left = e; left > 0; left -= 31) big_mul(&b, 1u << (left > 31 ? 31 : left));
  } else {
    k = -e;
    int left = k;
    for (; left >= 13; left -= 13) big_mul(&b, 1220703125u); /* 5^13 */
    uint32_t p = 1;
    for (; left > 0; --left) p *= 5u;
    big_mul(&b, p);
  }
  char dig[DEC_DIGITS_MAX];
  size_t nd = big_digits(&b, dig);
  int x10 = (int)nd - 1 - k; /* decimal exponent of the first digit */

  /* Round to nine significant digits, ties to even. */
  if (nd > (size_t)F32_DIGITS) {
    const char next = dig[F32_DIGITS];
    bool rest = false;
    for (size_t i = F32_DIGITS + 1; i < nd; ++i) rest = rest || dig[i] != '0';
    const bool odd = ((dig[F32_DIGITS - 1] - '0') & 1) != 0;
    const bool up = next > '5' || (next == '5' && (rest || odd));
    nd = F32_DIGITS;
    if (up) {
      size_t i = nd;
      while (i > 0u && dig[i - 1u] == '9') dig[--i] = '0';
      if (i == 0u) {
        dig[0] = '1'; /* 999999999.5 -> 1000000000 */
        ++x10;
      } else {
        dig[i - 1u]++;
      }
    }
  }
  while (nd > 1u && dig[nd - 1u] == '0') --nd;

  if (x10 < -4 || x10 >= F32_DIGITS) {
    /* d.ddde+XX */
    put_c(&o, dig[0]);
    if (nd > 1u) put_c(&o, '.');
    for (size_t i = 1; i < nd; ++i) put_c(&o, dig[i]);
    put_c(&o, 'e');
    put_c(&o, x10 < 0 ? '-' : '+');
    const unsigned ax = (unsigned)(x10 < 0 ? -x10 : x10);
    if (ax >= 100u) put_c(&o, (char)('0' + (int)(ax / 100u)));
    put_c(&o, (char)('0' + (int)(ax / 10u % 10u)));
    put_c(&o, (char)('0' + (int)(ax % 10u)));
  } else if (x10 >= 0) {
    for (int i = 0; i <= x10; ++i) put_c(&o, (size_t)i < nd ? dig[i] : '0');
    if (nd > (size_t)x10 + 1u) {
      put_c(&o, '.');
      for (size_t i = (size_t)x10 + 1u; i < nd; ++i) put_c(&o, dig[i]);
    }
  } else {
    put_s(&o, "0.");
    for (int i = -1; i > x10; --i) put_c(&o, '0');
    for (size_t i = 0; i < nd; ++i) put_c(&o, dig[i]);
  }
  return copy_out(&o, buf, cap, len_out);
}

rs_status_t rs_text_u32(uint32_t value, char *buf, size_t cap, size_t *len_out) {
  num_t o = {{0}, 0};
  char rev[10];
  size_t n = 0;
  do {
    rev[n++] = (char)('0' + (int)(value % 10u));
    value /= 10u;
  } while (value != 0u);
  while (n > 0u) put_c(&o, rev[--n]);
  return copy_out(&o, buf, cap, len_out);
}

rs_status_t rs_text_i32(int32_t value, char *buf, size_t cap, size_t *len_out) {
  if (value >= 0) return rs_text_u32((uint32_t)value, buf, cap, len_out);
  num_t o = {{0}, 0};
  put_c(&o, '-');
  /* The magnitude as unsigned: -INT32_MIN does not fit an int32. */
  char mag[RS_TEXT_NUM_MAX];
  (void)rs_text_u32(0u - (uint32_t)value, mag, sizeof mag, NULL);
  put_s(&o, mag);
  return copy_out(&o, buf, cap, len_out);
}

rs_status_t rs_text_hex(uint32_t value, unsigned min_digits, char *buf, size_t cap, size_t *len_out) {
  static const char kHex[] = "0123456789abcdef";
  if (min_digits < 1u || min_digits > 8u) return RS_ERR_ARG;
  num_t o = {{0}, 0};
  char rev[8];
  size_t n = 0;
  do {
    rev[n++] = kHex[value & 0xFu];
    value >>= 4;
  } while (value != 0u);
  while (n < min_digits) rev[n++] = '0';
  while (n > 0u) put_c(&o, rev[--n]);
  return copy_out(&o, buf, cap, len_out);
}
