/* pendant_check: reads a candump -l log (candump -l, jaco-pendant --log or
 * --dry-run) and prints, per pendant frame id, what the operator bus profile
 * requires of it: counts, CRC-8 checked with the core's jc_op_crc8, counter
 * steps (and wraps), lengths, mean period and the longest gap. The tests
 * compare these numbers; the checker itself judges nothing.
 * usage: pendant_check NODE [LOG] (stdin without LOG)
 * It also writes the controller's frames for cansend, made by the core's encoders,
 * so a test can play the controller's side:
 *   pendant_check status NODE STATE OP_STATE OP_REASON FLAGS COUNTER  -> "181#0400..."
 *   pendant_check emcy NODE REASON STATE COUNTER                      -> "081#0082..."
 * (numbers decimal or 0x..).
 * Output lines: "id 190 frames 812 bad_crc 0 bad_counter 0 bad_len 0 wraps 3
 *                mean_ms 10.01 max_gap_ms 11.20" (one line, per id seen). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jaco/operator.h"

typedef struct {
  unsigned id;
  long frames, bad_crc, bad_counter, bad_len, wraps;
  double first_s, last_s, max_gap_s;
  int last_counter;
} stats;

static int hexval(char c)
{
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

static void print_cansend(const jc_can_frame *f)
{
  printf("%03X#", (unsigned)f->id);
  for (unsigned i = 0; i < f->len; i++) printf("%02X", f->data[i]);
  printf("\n");
}

static uint8_t num(const char *s) { return (uint8_t)strtoul(s, NULL, 0); }

int main(int argc, char **argv)
{
  jc_can_frame out;
  if (argc == 8 && strcmp(argv[1], "status") == 0) {
    jc_op_ctrl_status st = {num(argv[3]), 0, num(argv[4]), num(argv[5]), num(argv[6]), 0};
    jc_op_encode_ctrl_status(&out, num(argv[2]), &st, num(argv[7]));
    print_cansend(&out);
    return 0;
  }
  if (argc == 6 && strcmp(argv[1], "emcy") == 0) {
    jc_op_encode_emcy(&out, num(argv[2]), (jc_reason)num(argv[3]), 0, num(argv[4]), num(argv[5]));
    print_cansend(&out);
    return 0;
  }
  if (argc < 2 || argc > 3) {
    fprintf(stderr, "usage: pendant_check NODE [LOG]\n");
    return 2;
  }
  unsigned node = (unsigned)strtoul(argv[1], NULL, 0);
  FILE *f = argc == 3 ? fopen(argv[2], "r") : stdin;
  if (!f) {
    perror(argv[2]);
    return 2;
  }
  const unsigned ids[4] = {JC_OP_ID_HEARTBEAT + node, JC_OP_ID_PDO1 + node, JC_OP_ID_PDO2 + node,
                           JC_OP_ID_PDO3 + node};
  stats st[4];
  memset(st, 0, sizeof st);
  for (int i = 0; i < 4; i++) {
    st[i].id = ids[i];
    st[i].last_counter = -1;
  }
  char line[256];
  while (fgets(line, sizeof line, f)) {
    double t;
    char ifname[32], frame[64];
    if (sscanf(line, " (%lf) %31s %63s", &t, ifname, frame) != 3) continue;
    char *hash = strchr(frame, '#');
    if (!hash) continue;
    *hash = '\0';
    unsigned id = (unsigned)strtoul(frame, NULL, 16);
    int k = -1;
    for (int i = 0; i < 4; i++) {
      if (ids[i] == id) k = i;
    }
    if (k < 0) continue;
    jc_can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.id = id;
    const char *d = hash + 1;
    size_t n = strlen(d) / 2;
    if (n > 8) n = 8;
    for (size_t i = 0; i < n; i++) cf.data[i] = (uint8_t)(hexval(d[2 * i]) * 16 + hexval(d[2 * i + 1]));
    cf.len = (uint8_t)n;
    stats *s = &st[k];
    if (s->frames > 0 && t - s->last_s > s->max_gap_s) s->max_gap_s = t - s->last_s;
    if (s->frames == 0) s->first_s = t;
    s->last_s = t;
    s->frames++;
    if (k == 0) {
      if (cf.len != 1) s->bad_len++;
      continue;
    }
    if (cf.len != 8) {
      s->bad_len++;
      if (cf.len == 7) s->last_counter = cf.data[6];  /* a short frame still took its counter */
      continue;
    }
    if (jc_op_crc8(id, cf.data, 7) != cf.data[7]) s->bad_crc++;
    int c = cf.data[6];
    if (s->last_counter >= 0) {
      if (c != ((s->last_counter + 1) & 0xFF)) s->bad_counter++;
      if (c < s->last_counter) s->wraps++;
    }
    s->last_counter = c;
  }
  for (int i = 0; i < 4; i++) {
    const stats *s = &st[i];
    if (s->frames == 0) continue;
    double mean = s->frames > 1 ? (s->last_s - s->first_s) / (double)(s->frames - 1) : 0.0;
    printf("id %03X frames %ld bad_crc %ld bad_counter %ld bad_len %ld wraps %ld mean_ms %.3f max_gap_ms %.3f\n",
           s->id, s->frames, s->bad_crc, s->bad_counter, s->bad_len, s->wraps, mean * 1e3, s->max_gap_s * 1e3);
  }
  return 0;
}
