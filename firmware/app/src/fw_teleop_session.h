/* A teleoperation session file: what a space mouse sent, as jaco-fw records it
 * ([teleop] record, source spnav) and replays it ([teleop] replay), and what the
 * fake spacenavd of the tests plays back (tests/tools/fake_spacenavd.py).
 *
 *   # jaco-teleop-session 1                      the first line, as written
 *   <t_s> motion <x> <y> <z> <rx> <ry> <rz>      libspnav's axis order, integers
 *   <t_s> press <bnum>                           a button went down (bnum 0..31)
 *   <t_s> release <bnum>                         ... and up
 *
 * t_s: seconds since the session's start (>= 0), non-decreasing. Further lines that
 * start with '#' and blank lines are ignored. Anything else is an error naming the
 * file and the line. */
#ifndef JACO_FW_TELEOP_SESSION_H
#define JACO_FW_TELEOP_SESSION_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FW_TP_SESSION_HEADER "# jaco-teleop-session 1"
#define FW_TP_SESSION_MAX_EVENTS 10000000u  /* ~ 46 h of 60 Hz events */

typedef enum { FW_TP_EV_MOTION = 0, FW_TP_EV_PRESS = 1, FW_TP_EV_RELEASE = 2 } fw_tp_event_kind;

typedef struct fw_tp_event {
  int64_t t_ns;        /* since the session's start */
  uint8_t kind;        /* fw_tp_event_kind */
  uint8_t bnum;        /* press / release */
  int32_t axis[6];     /* motion */
} fw_tp_event;

typedef struct fw_tp_session {
  fw_tp_event *ev;     /* allocated by the load */
  size_t n, cap;
} fw_tp_session;

/* One line (no newline) into *ev. Returns 0 for an event, 1 for a line to skip
 * (comment, blank), -1 for a bad line with the reason in why. */
int fw_tp_session_parse_line(const char *line, fw_tp_event *ev, char *why, size_t why_cap);

/* Reads path into s (allocates). 0, or -1 with "path:line: reason" in err. */
int fw_tp_session_load(const char *path, fw_tp_session *s, char *err, size_t err_cap);

void fw_tp_session_free(fw_tp_session *s);

#ifdef __cplusplus
}
#endif
#endif
