/*
 * pendant_run.h - jaco-pendant's run (hosted, POSIX): the options, a loaded
 * script, and the loop that sends the periodic frames, plays the script or the
 * keyboard / space mouse, and prints the controller's frames (pendant_run.c,
 * pendant_input.c). Prefix pd_.
 */
#ifndef JACO_TOOLS_PENDANT_RUN_H
#define JACO_TOOLS_PENDANT_RUN_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "pendant.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
  PD_EXIT_DONE = 0,     /* the script ended (or `end`), q, --duration, a signal in keyboard / space-mouse mode */
  PD_EXIT_RUN = 1,      /* a signal stopped a script before its end, or the CAN socket failed while running */
  PD_EXIT_USAGE = 2,    /* bad arguments or a bad script line: nothing was sent */
  PD_EXIT_SETUP = 3,    /* no interface, no AF_CAN, the log not writable, spacenavd not reachable */
  PD_EXIT_TIMEOUT = 4,  /* a script's wait timed out */
  PD_EXIT_OUTPUT = 5    /* stdout or the --log file could not be written: the run stops there */
};

typedef enum pd_mode { PD_MODE_NONE = 0, PD_MODE_SCRIPT, PD_MODE_KEYBOARD, PD_MODE_SPACEMOUSE } pd_mode;

typedef struct pd_opts {
  const char *interface;     /* NULL only with dry_run */
  uint8_t node, controller_node;
  int period_ms;
  pd_mode mode;
  const char *script_path;
  const char *log_path;      /* NULL: none */
  bool quiet, dry_run;
  double duration_s;         /* 0: no limit */
} pd_opts;

typedef struct pd_script {
  pd_action *actions;
  int *lines;                /* the file's line number of each action */
  size_t n;
} pd_script;

/* Reads and checks the whole script; on a bad line prints `FILE:LINE: what` to
 * stderr and returns false (nothing has been sent). */
bool pd_script_load(const char *path, pd_script *s);
void pd_script_free(pd_script *s);

/* Sets up (log, socket, input) and runs; returns the exit code. */
int pd_run(const pd_opts *o, const pd_script *s);

/* ---- input devices (pendant_input.c) */

/* Terminal keys without Enter; restored by pd_keys_restore (also on signals, via the loop). */
void pd_keys_raw(void);
void pd_keys_restore(void);

/* spacenavd through libspnav: the socket's fd, or -1 with why. */
int pd_spnav_open(char *why, size_t why_len);
/* Drains pending events into axes (clamped to +-JC_OP_AXIS_MAX) and buttons;
 * returns 1 if they changed, 0 if not, -1 when the daemon closed the connection. */
int pd_spnav_read(int16_t axes[6], uint16_t *buttons);
void pd_spnav_close(void);

#ifdef __cplusplus
}
#endif
#endif /* JACO_TOOLS_PENDANT_RUN_H */
