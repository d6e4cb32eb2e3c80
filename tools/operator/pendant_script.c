/* jaco-pendant's script lines: `DELAY ACTION [ARGS]`, one action a line (pendant.h). */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "pendant.h"

#define MAX_LINE 512
#define MAX_TOKENS 10

static pd_parse fail(char *why, size_t n, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(why, n, fmt, ap);
  va_end(ap);
  return PD_PARSE_ERROR;
}

static bool parse_seconds(const char *s, double max, double *out)
{
  char *end = NULL;
  errno = 0;
  double v = strtod(s, &end);
  if (end == s || *end != '\0' || errno != 0 || !isfinite(v) || v < 0.0 || v > max) return false;
  *out = v;
  return true;
}

/* A decimal or 0x... integer in [lo, hi]. */
static bool parse_int(const char *s, long lo, long hi, long *out)
{
  char *end = NULL;
  errno = 0;
  long v = strtol(s, &end, 0);
  if (end == s || *end != '\0' || errno != 0 || v < lo || v > hi) return false;
  *out = v;
  return true;
}

/* Names are looked up through the core's own name functions, so the script
 * speaks exactly the names jaco-fw prints. */
static int from_names(const char *s, const char *(*name)(int))
{
  for (int v = 0; v < 256; v++) {
    const char *n = name(v);
    if (n && strcmp(n, "?") != 0 && strcasecmp(n, s) == 0) return v;
  }
  return -1;
}
static const char *state_name(int v) { return jc_state_name((jc_state)v); }
static const char *op_name(int v) { return jc_op_state_name((jc_op_state)v); }
static const char *reason_name(int v) { return jc_reason_name((jc_reason)v); }
int pd_state_from_name(const char *s) { return from_names(s, state_name); }
int pd_op_state_from_name(const char *s) { return from_names(s, op_name); }
int pd_reason_from_name(const char *s) { return from_names(s, reason_name); }

static int word(const char *s, const char *const *words, int n)
{
  for (int i = 0; i < n; i++) {
    if (strcasecmp(s, words[i]) == 0) return i;
  }
  return -1;
}

static const char *const kSwitch[] = {"released", "enabled", "panic"};
static const char *const kEstop[] = {"released", "pressed"};
static const char *const kOnOff[] = {"off", "on"};
static const char *const kNmt[] = {"boot", "stopped", "operational", "preop"};
static const uint8_t kNmtByte[] = {JC_OP_NMT_BOOT, JC_OP_NMT_STOPPED, JC_OP_NMT_OPERATIONAL,
                                   JC_OP_NMT_PRE_OPERATIONAL};
static const char *const kCorrupt[] = {"crc", "counter", "dlc"};

static pd_parse want_args(const char *action, int have, int lo, int hi, char *why, size_t n)
{
  if (have < lo) return fail(why, n, "%s: missing argument", action);
  if (have > hi) return fail(why, n, "%s: too many arguments", action);
  return PD_PARSE_ACTION;
}

static pd_parse parse_wait(char **tok, int nargs, pd_action *a, char *why, size_t n)
{
  if (nargs < 1) return fail(why, n, "wait: missing what (state, op or emcy)");
  static const char *const kWhat[] = {"state", "op", "emcy"};
  int what = word(tok[0], kWhat, 3);
  if (what < 0) return fail(why, n, "wait: '%s' is not state, op or emcy", tok[0]);
  if (nargs < 2) return fail(why, n, "wait %s: missing name", kWhat[what]);
  if (nargs > 3) return fail(why, n, "wait %s: too many arguments", kWhat[what]);
  int v = what == 0 ? pd_state_from_name(tok[1]) : what == 1 ? pd_op_state_from_name(tok[1])
                                                              : pd_reason_from_name(tok[1]);
  if (v < 0) {
    static const char *const kKind[] = {"controller state", "operator state", "stop reason"};
    return fail(why, n, "wait %s: '%s' is not a %s name", kWhat[what], tok[1], kKind[what]);
  }
  a->kind = what == 0 ? PD_WAIT_STATE : what == 1 ? PD_WAIT_OP : PD_WAIT_EMCY;
  a->value = v;
  a->timeout_s = PD_TIMEOUT_DEFAULT_S;
  if (nargs == 3 && (!parse_seconds(tok[2], PD_DELAY_MAX_S, &a->timeout_s) || a->timeout_s <= 0.0)) {
    return fail(why, n, "wait %s: timeout '%s' is not a number of seconds in (0, %.0f]", kWhat[what], tok[2],
                PD_DELAY_MAX_S);
  }
  return PD_PARSE_ACTION;
}

static pd_parse parse_action(const char *act, char **tok, int nargs, pd_action *a, char *why, size_t n)
{
  long v = 0;
  int w;
  if (strcmp(act, "enable") == 0) {
    if (want_args(act, nargs, 1, 1, why, n) != PD_PARSE_ACTION) return PD_PARSE_ERROR;
    if ((w = word(tok[0], kSwitch, 3)) < 0) return fail(why, n, "enable: '%s' is not released, enabled or panic", tok[0]);
    a->kind = PD_ENABLE;
    a->value = w;
  } else if (strcmp(act, "estop") == 0) {
    if (want_args(act, nargs, 1, 1, why, n) != PD_PARSE_ACTION) return PD_PARSE_ERROR;
    if ((w = word(tok[0], kEstop, 2)) < 0) return fail(why, n, "estop: '%s' is not released or pressed", tok[0]);
    a->kind = PD_ESTOP;
    a->value = w;
  } else if (strcmp(act, "buttons") == 0) {
    if (want_args(act, nargs, 1, 1, why, n) != PD_PARSE_ACTION) return PD_PARSE_ERROR;
    if (!parse_int(tok[0], 0, 0xFFFF, &v)) return fail(why, n, "buttons: '%s' is not a mask in [0, 0xFFFF]", tok[0]);
    a->kind = PD_BUTTONS;
    a->value = (int)v;
  } else if (strcmp(act, "axes") == 0) {
    if (want_args(act, nargs, 6, 6, why, n) != PD_PARSE_ACTION) return fail(why, n, "axes: needs 6 values X Y Z RX RY RZ");
    for (int i = 0; i < 6; i++) {
      if (!parse_int(tok[i], -JC_OP_AXIS_MAX, JC_OP_AXIS_MAX, &v)) {
        return fail(why, n, "axes: value %d '%s' is not an integer in [-%d, %d]", i + 1, tok[i], JC_OP_AXIS_MAX,
                    JC_OP_AXIS_MAX);
      }
      a->axes[i] = (int16_t)v;
    }
    a->kind = PD_AXES;
  } else if (strcmp(act, "heartbeat") == 0) {
    if (want_args(act, nargs, 1, 1, why, n) != PD_PARSE_ACTION) return PD_PARSE_ERROR;
    if ((w = word(tok[0], kOnOff, 2)) < 0) return fail(why, n, "heartbeat: '%s' is not on or off", tok[0]);
    a->kind = PD_HEARTBEAT;
    a->value = w;
  } else if (strcmp(act, "nmt") == 0) {
    if (want_args(act, nargs, 1, 1, why, n) != PD_PARSE_ACTION) return PD_PARSE_ERROR;
    if ((w = word(tok[0], kNmt, 4)) < 0) {
      return fail(why, n, "nmt: '%s' is not boot, stopped, operational or preop", tok[0]);
    }
    a->kind = PD_NMT;
    a->value = kNmtByte[w];
  } else if (strcmp(act, "corrupt") == 0) {
    if (want_args(act, nargs, 2, 2, why, n) != PD_PARSE_ACTION) return fail(why, n, "corrupt: needs crc|counter|dlc N");
    if ((w = word(tok[0], kCorrupt, 3)) < 0) return fail(why, n, "corrupt: '%s' is not crc, counter or dlc", tok[0]);
    if (!parse_int(tok[1], 1, PD_CORRUPT_MAX, &v)) {
      return fail(why, n, "corrupt: '%s' is not a frame count in [1, %u]", tok[1], PD_CORRUPT_MAX);
    }
    a->kind = PD_CORRUPT;
    a->value = w;
    a->count = (uint32_t)v;
  } else if (strcmp(act, "wait") == 0) {
    return parse_wait(tok, nargs, a, why, n);
  } else if (strcmp(act, "end") == 0) {
    if (want_args(act, nargs, 0, 0, why, n) != PD_PARSE_ACTION) return PD_PARSE_ERROR;
    a->kind = PD_END;
  } else {
    return fail(why, n, "unknown action '%s'", act);
  }
  return PD_PARSE_ACTION;
}

pd_parse pd_parse_line(const char *line, pd_action *out, char *why, size_t why_len)
{
  char buf[MAX_LINE];
  size_t len = strlen(line);
  while (len > 0 && (line[len - 1] == '\n' || line[len - 1] == '\r')) len--;
  if (len >= sizeof buf) return fail(why, why_len, "line longer than %d characters", MAX_LINE - 1);
  memcpy(buf, line, len);
  buf[len] = '\0';
  char *hash = strchr(buf, '#');
  if (hash) *hash = '\0';

  char *tok[MAX_TOKENS];
  int nt = 0;
  for (char *p = buf;;) {
    while (*p && isspace((unsigned char)*p)) p++;
    if (!*p) break;
    if (nt == MAX_TOKENS) return fail(why, why_len, "too many words");
    tok[nt++] = p;
    while (*p && !isspace((unsigned char)*p)) p++;
    if (*p) *p++ = '\0';
  }
  if (nt == 0) return PD_PARSE_EMPTY;

  pd_action a;
  memset(&a, 0, sizeof a);
  if (!parse_seconds(tok[0], PD_DELAY_MAX_S, &a.delay_s)) {
    return fail(why, why_len, "delay '%s' is not a number of seconds in [0, %.0f]", tok[0], PD_DELAY_MAX_S);
  }
  if (nt < 2) return fail(why, why_len, "missing action after the delay");
  if (parse_action(tok[1], tok + 2, nt - 2, &a, why, why_len) != PD_PARSE_ACTION) return PD_PARSE_ERROR;
  *out = a;
  return PD_PARSE_ACTION;
}

void pd_action_text(const pd_action *a, char *buf, size_t n)
{
  switch (a->kind) {
    case PD_ENABLE: snprintf(buf, n, "enable=%s", kSwitch[a->value % 3]); break;
    case PD_ESTOP: snprintf(buf, n, "estop=%s", kEstop[a->value ? 1 : 0]); break;
    case PD_BUTTONS: snprintf(buf, n, "buttons=0x%04X", (unsigned)a->value); break;
    case PD_AXES:
      snprintf(buf, n, "axes=%d,%d,%d,%d,%d,%d", a->axes[0], a->axes[1], a->axes[2], a->axes[3], a->axes[4],
               a->axes[5]);
      break;
    case PD_HEARTBEAT: snprintf(buf, n, "heartbeat=%s", kOnOff[a->value ? 1 : 0]); break;
    case PD_NMT: {
      const char *name = "?";
      for (int i = 0; i < 4; i++) {
        if (kNmtByte[i] == (uint8_t)a->value) name = kNmt[i];
      }
      snprintf(buf, n, "nmt=%s", name);
      break;
    }
    case PD_CORRUPT: snprintf(buf, n, "corrupt=%s*%u", kCorrupt[a->value % 3], (unsigned)a->count); break;
    case PD_WAIT_STATE: snprintf(buf, n, "wait state=%s", jc_state_name((jc_state)a->value)); break;
    case PD_WAIT_OP: snprintf(buf, n, "wait op=%s", jc_op_state_name((jc_op_state)a->value)); break;
    case PD_WAIT_EMCY: snprintf(buf, n, "wait emcy=%s", jc_reason_name((jc_reason)a->value)); break;
    case PD_END: snprintf(buf, n, "end"); break;
    default: snprintf(buf, n, "?"); break;
  }
}
