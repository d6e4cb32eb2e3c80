/* A teleoperation session file (fw_teleop_session.h). */
#include "fw_teleop_session.h"

#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

static const char *skip(const char *p)
{
  while (is_blank(*p)) p++;
  return p;
}

/* A decimal integer that ends at a blank or the end of the line. */
static bool read_int(const char **pp, long lo, long hi, long *out)
{
  const char *p = skip(*pp);
  char *end;
  errno = 0;
  const long v = strtol(p, &end, 10);
  if (end == p || errno != 0 || (*end != '\0' && !is_blank(*end)) || v < lo || v > hi) return false;
  *out = v;
  *pp = end;
  return true;
}

int fw_tp_session_parse_line(const char *line, fw_tp_event *ev, char *why, size_t why_cap)
{
  const char *p = skip(line);
  if (*p == '\0' || *p == '#') return 1;
  char *end;
  errno = 0;
  const double t = strtod(p, &end);
  if (end == p || errno != 0 || !is_blank(*end) || !isfinite(t) || t < 0.0 || t > 1e7) {
    snprintf(why, why_cap, "expected a time in seconds (>= 0) first");
    return -1;
  }
  p = skip(end);
  const char *word = p;
  while (*p != '\0' && !is_blank(*p)) p++;
  const size_t wl = (size_t)(p - word);
  memset(ev, 0, sizeof *ev);
  ev->t_ns = (int64_t)llround(t * 1e9);
  if (wl == 6 && strncmp(word, "motion", 6) == 0) {
    ev->kind = FW_TP_EV_MOTION;
    for (int i = 0; i < 6; i++) {
      long v;
      if (!read_int(&p, -32768, 32767, &v)) {
        snprintf(why, why_cap, "motion needs six integer axes x y z rx ry rz (-32768..32767), axis %d is not one", i + 1);
        return -1;
      }
      ev->axis[i] = (int32_t)v;
    }
  } else if ((wl == 5 && strncmp(word, "press", 5) == 0) || (wl == 7 && strncmp(word, "release", 7) == 0)) {
    ev->kind = wl == 5 ? FW_TP_EV_PRESS : FW_TP_EV_RELEASE;
    long b;
    if (!read_int(&p, 0, 31, &b)) {
      snprintf(why, why_cap, "%.*s needs a button number 0..31", (int)wl, word);
      return -1;
    }
    ev->bnum = (uint8_t)b;
  } else {
    snprintf(why, why_cap, "unknown event '%.*s' (motion, press or release)", (int)(wl > 32 ? 32 : wl), word);
    return -1;
  }
  if (*skip(p) != '\0') {
    snprintf(why, why_cap, "junk after the event: '%.32s'", skip(p));
    return -1;
  }
  return 0;
}

int fw_tp_session_load(const char *path, fw_tp_session *s, char *err, size_t err_cap)
{
  memset(s, 0, sizeof *s);
  FILE *f = fopen(path, "r");
  if (!f) {
    snprintf(err, err_cap, "%s: cannot open the session: %s", path, strerror(errno));
    return -1;
  }
  char line[512];
  unsigned long no = 0;
  int rc = 0;
  char why[160];
  while (fgets(line, sizeof line, f)) {
    no++;
    const size_t len = strlen(line);
    if (len == sizeof line - 1 && line[len - 1] != '\n' && !feof(f)) {
      snprintf(err, err_cap, "%s:%lu: line longer than %u characters", path, no, (unsigned)sizeof line - 2u);
      rc = -1;
      break;
    }
    line[strcspn(line, "\n")] = '\0';
    if (no == 1) {
      const size_t hl = strlen(FW_TP_SESSION_HEADER);
      if (strncmp(line, FW_TP_SESSION_HEADER, hl) != 0 || *skip(line + hl) != '\0') {
        snprintf(err, err_cap, "%s:1: not a session file: the first line must be '%s'", path, FW_TP_SESSION_HEADER);
        rc = -1;
        break;
      }
      continue;
    }
    fw_tp_event ev;
    const int r = fw_tp_session_parse_line(line, &ev, why, sizeof why);
    if (r == 1) continue;
    if (r < 0) {
      snprintf(err, err_cap, "%s:%lu: %s", path, no, why);
      rc = -1;
      break;
    }
    if (s->n > 0 && ev.t_ns < s->ev[s->n - 1].t_ns) {
      snprintf(err, err_cap, "%s:%lu: time goes back (%.6f s after %.6f s)", path, no, (double)ev.t_ns / 1e9,
               (double)s->ev[s->n - 1].t_ns / 1e9);
      rc = -1;
      break;
    }
    if (s->n == s->cap) {
      if (s->cap >= FW_TP_SESSION_MAX_EVENTS) {
        snprintf(err, err_cap, "%s:%lu: more than %u events", path, no, FW_TP_SESSION_MAX_EVENTS);
        rc = -1;
        break;
      }
      const size_t cap = s->cap ? 2u * s->cap : 256u;
      fw_tp_event *p = realloc(s->ev, cap * sizeof *p);
      if (!p) {
        snprintf(err, err_cap, "%s:%lu: out of memory", path, no);
        rc = -1;
        break;
      }
      s->ev = p;
      s->cap = cap;
    }
    s->ev[s->n++] = ev;
  }
  if (rc == 0 && ferror(f)) {
    snprintf(err, err_cap, "%s: read error: %s", path, strerror(errno));
    rc = -1;
  }
  if (rc == 0 && no == 0) {
    snprintf(err, err_cap, "%s:1: empty: the first line must be '%s'", path, FW_TP_SESSION_HEADER);
    rc = -1;
  }
  fclose(f);
  if (rc != 0) fw_tp_session_free(s);
  return rc;
}

void fw_tp_session_free(fw_tp_session *s)
{
  free(s->ev);
  memset(s, 0, sizeof *s);
}
