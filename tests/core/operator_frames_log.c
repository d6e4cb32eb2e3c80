/* operator-frames-log: frames built with the operator module's encoders, printed in
 * candump's log format, for the DBC cross-check (test_operator_dbc.py).
 *
 * Reads one command a line from stdin (blank lines and '#' comments skipped):
 *   heartbeat NODE NMT
 *   safety    NODE ENABLE ESTOP BUTTONS COUNTER
 *   axes      NODE ROT X Y Z RX RY RZ COUNTER      (ROT 0: PDO2 x y z, 1: PDO3 rx ry rz)
 *   status    NODE STATE FAULT OP_STATE OP_REASON FLAGS JOINT COUNTER
 *   joints    NODE Q1..Q6 TAU1..TAU6                (rad, Nm; nan / inf accepted; 3 frames)
 *   emcy      NODE REASON JOINT STATE COUNTER
 * and prints each frame as "(seconds) IFACE ID#DATA", one millisecond apart.
 *
 * Exit codes: 0 all lines encoded; 1 a bad line (named on stderr, nothing printed for
 * it or after it); 2 bad usage. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jaco/operator.h"

#define MAX_WORDS 16

static void usage(FILE *to)
{
  fputs("usage: operator-frames-log [--iface NAME] [--names] [--help] < commands\n"
        "  Encodes each command line of stdin with the operator module's encoders and\n"
        "  prints the frames in candump -l format (one millisecond apart).\n"
        "  --iface NAME  interface name in the log (default vcan0)\n"
        "  --names       print the names of jc_state, jc_op_state and jc_reason values\n"
        "                (\"state N NAME\", \"op_state N NAME\", \"reason N NAME\") and exit\n"
        "  commands: heartbeat NODE NMT | safety NODE ENABLE ESTOP BUTTONS COUNTER |\n"
        "            axes NODE ROT X Y Z RX RY RZ COUNTER |\n"
        "            status NODE STATE FAULT OP_STATE OP_REASON FLAGS JOINT COUNTER |\n"
        "            joints NODE Q1..Q6 TAU1..TAU6 | emcy NODE REASON JOINT STATE COUNTER\n"
        "exit codes: 0 ok, 1 bad input line, 2 bad usage\n",
        to);
}

static void print_names(void)
{
  for (int s = 0; s < 256; s++) {
    const char *n = jc_state_name((jc_state)s);
    if (strcmp(n, "?") != 0) printf("state %d %s\n", s, n);
  }
  for (int s = 0; s < 256; s++) {
    const char *n = jc_op_state_name((jc_op_state)s);
    if (strcmp(n, "?") != 0) printf("op_state %d %s\n", s, n);
  }
  for (int r = 0; r < 256; r++) {
    const char *n = jc_reason_name((jc_reason)r);
    if (strcmp(n, "?") != 0) printf("reason %d %s\n", r, n);
  }
}

/* An integer word within [lo, hi] (decimal or 0x hex). */
static int int_word(const char *w, long lo, long hi, long *out)
{
  char *end = NULL;
  errno = 0;
  long v = strtol(w, &end, 0);
  if (errno != 0 || end == w || *end != '\0' || v < lo || v > hi) return -1;
  *out = v;
  return 0;
}

static int real_word(const char *w, double *out)
{
  char *end = NULL;
  errno = 0;
  double v = strtod(w, &end);
  if (end == w || *end != '\0') return -1;
  *out = v;
  return 0;
}

/* Integer words w[from..from+n-1] with their bounds, into v. */
static int ints(char **w, int from, int n, const long lo[], const long hi[], long v[])
{
  for (int i = 0; i < n; i++) {
    if (int_word(w[from + i], lo[i], hi[i], &v[i]) != 0) return -1;
  }
  return 0;
}

static void print_frame(const char *iface, unsigned long ms, const jc_can_frame *f)
{
  printf("(%lu.%06lu) %s %03X#", ms / 1000ul, (ms % 1000ul) * 1000ul, iface, (unsigned)f->id);
  for (unsigned i = 0; i < f->len; i++) printf("%02X", f->data[i]);
  putchar('\n');
}

/* Encodes one command into out[]; the number of frames, or -1 (msg says why). */
static int encode(char **w, int nw, jc_can_frame out[3], const char **msg)
{
  const char *cmd = w[0];
  long v[16];
  *msg = "wrong number of words";
  if (strcmp(cmd, "heartbeat") == 0) {
    static const long lo[] = {1, 0}, hi[] = {127, 255};
    if (nw != 3) return -1;
    *msg = "value out of range";
    if (ints(w, 1, 2, lo, hi, v) != 0) return -1;
    jc_op_encode_heartbeat(&out[0], (uint8_t)v[0], (uint8_t)v[1]);
    return 1;
  }
  if (strcmp(cmd, "safety") == 0) {
    static const long lo[] = {1, 0, 0, 0, 0}, hi[] = {127, 255, 255, 65535, 255};
    if (nw != 6) return -1;
    *msg = "value out of range";
    if (ints(w, 1, 5, lo, hi, v) != 0) return -1;
    jc_op_pendant_safety s = {(uint8_t)v[1], (uint8_t)v[2], (uint16_t)v[3]};
    jc_op_encode_pendant_safety(&out[0], (uint8_t)v[0], &s, (uint8_t)v[4]);
    return 1;
  }
  if (strcmp(cmd, "axes") == 0) {
    static const long lo[] = {1, 0, -32768, -32768, -32768, -32768, -32768, -32768, 0};
    static const long hi[] = {127, 1, 32767, 32767, 32767, 32767, 32767, 32767, 255};
    if (nw != 10) return -1;
    *msg = "value out of range";
    if (ints(w, 1, 9, lo, hi, v) != 0) return -1;
    int16_t a[6];
    for (int i = 0; i < 6; i++) a[i] = (int16_t)v[2 + i];
    jc_op_encode_pendant_axes(&out[0], (uint8_t)v[0], v[1] != 0, a, (uint8_t)v[8]);
    return 1;
  }
  if (strcmp(cmd, "status") == 0) {
    static const long lo[] = {1, 0, 0, 0, 0, 0, 0, 0}, hi[] = {127, 255, 255, 255, 255, 255, 255, 255};
    if (nw != 9) return -1;
    *msg = "value out of range";
    if (ints(w, 1, 8, lo, hi, v) != 0) return -1;
    jc_op_ctrl_status s = {(uint8_t)v[1], (uint8_t)v[2], (uint8_t)v[3],
                           (uint8_t)v[4], (uint8_t)v[5], (uint8_t)v[6]};
    jc_op_encode_ctrl_status(&out[0], (uint8_t)v[0], &s, (uint8_t)v[7]);
    return 1;
  }
  if (strcmp(cmd, "joints") == 0) {
    static const long lo[] = {1}, hi[] = {127};
    if (nw != 14) return -1;
    *msg = "value out of range";
    if (ints(w, 1, 1, lo, hi, v) != 0) return -1;
    double q[6], tau[6];
    *msg = "not a number";
    for (int i = 0; i < 6; i++) {
      if (real_word(w[2 + i], &q[i]) != 0 || real_word(w[8 + i], &tau[i]) != 0) return -1;
    }
    jc_op_encode_joints(out, (uint8_t)v[0], q, tau);
    return 3;
  }
  if (strcmp(cmd, "emcy") == 0) {
    static const long lo[] = {1, 0, 0, 0, 0}, hi[] = {127, 255, 255, 255, 255};
    if (nw != 6) return -1;
    *msg = "value out of range";
    if (ints(w, 1, 5, lo, hi, v) != 0) return -1;
    jc_op_encode_emcy(&out[0], (uint8_t)v[0], (jc_reason)v[1], (uint8_t)v[2], (uint8_t)v[3], (uint8_t)v[4]);
    return 1;
  }
  *msg = "unknown command";
  return -1;
}

int main(int argc, char **argv)
{
  const char *iface = "vcan0";
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
      usage(stdout);
      return 0;
    } else if (strcmp(argv[i], "--names") == 0) {
      print_names();
      return 0;
    } else if (strcmp(argv[i], "--iface") == 0 && i + 1 < argc && argv[i + 1][0] != '\0') {
      iface = argv[++i];
    } else {
      fprintf(stderr, "operator-frames-log: bad argument '%s'\n", argv[i]);
      usage(stderr);
      return 2;
    }
  }
  char line[512];
  unsigned long lineno = 0, ms = 0;
  while (fgets(line, sizeof line, stdin) != NULL) {
    lineno++;
    if (strchr(line, '\n') == NULL && !feof(stdin)) {
      fprintf(stderr, "operator-frames-log: line %lu: too long\n", lineno);
      return 1;
    }
    char *w[MAX_WORDS + 1];
    int nw = 0;
    for (char *tok = strtok(line, " \t\r\n"); tok != NULL; tok = strtok(NULL, " \t\r\n")) {
      if (tok[0] == '#') break;
      if (nw == MAX_WORDS + 1) break;
      w[nw++] = tok;
    }
    if (nw == 0) continue;
    jc_can_frame f[3];
    const char *msg = "";
    int n = nw > MAX_WORDS ? -1 : encode(w, nw, f, &msg);
    if (nw > MAX_WORDS) msg = "too many words";
    if (n < 0) {
      fprintf(stderr, "operator-frames-log: line %lu: %s: %s\n", lineno, w[0], msg);
      return 1;
    }
    for (int i = 0; i < n; i++) print_frame(iface, ms++, &f[i]);
  }
  if (ferror(stdin)) {
    fprintf(stderr, "operator-frames-log: reading stdin failed\n");
    return 1;
  }
  return fflush(stdout) == 0 ? 0 : 1;
}
