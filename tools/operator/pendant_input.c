/* jaco-pendant's input devices: the terminal's keys and a space mouse through
 * libspnav (spacenavd's socket, $SPNAV_SOCKET) (pendant_run.h). */
#define _GNU_SOURCE
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <spnav.h>

#include "pendant_run.h"

static struct termios g_saved;
static bool g_raw = false;

void pd_keys_raw(void)
{
  if (g_raw || !isatty(STDIN_FILENO) || tcgetattr(STDIN_FILENO, &g_saved) != 0) return;
  struct termios t = g_saved;
  /* Keys without Enter or echo; ISIG stays so Ctrl-C still reaches the loop as SIGINT. */
  t.c_lflag &= (tcflag_t) ~(ICANON | ECHO);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  if (tcsetattr(STDIN_FILENO, TCSANOW, &t) == 0) g_raw = true;
}

void pd_keys_restore(void)
{
  if (!g_raw) return;
  tcsetattr(STDIN_FILENO, TCSANOW, &g_saved);
  g_raw = false;
}

static int g_spnav_fd = -1;

int pd_spnav_open(char *why, size_t why_len)
{
  if (spnav_open() != 0) {
    const char *path = getenv("SPNAV_SOCKET");
    snprintf(why, why_len, "spacenavd not reachable (libspnav: spnav_open failed; SPNAV_SOCKET=%s)",
             path ? path : "unset, /var/run/spnav.sock");
    return -1;
  }
  g_spnav_fd = spnav_fd();
  return g_spnav_fd;
}

static int16_t clamp(int v)
{
  if (v > JC_OP_AXIS_MAX) return JC_OP_AXIS_MAX;
  if (v < -JC_OP_AXIS_MAX) return -JC_OP_AXIS_MAX;
  return (int16_t)v;
}

int pd_spnav_read(int16_t axes[6], uint16_t *buttons)
{
  int changed = 0;
  spnav_event ev;
  int got = 0;
  while (spnav_poll_event(&ev) != 0) {
    got++;
    if (ev.type == SPNAV_EVENT_MOTION) {
      const int v[6] = {ev.motion.x, ev.motion.y, ev.motion.z, ev.motion.rx, ev.motion.ry, ev.motion.rz};
      for (int i = 0; i < 6; i++) {
        int16_t c = clamp(v[i]);
        if (c != axes[i]) changed = 1;
        axes[i] = c;
      }
    } else if (ev.type == SPNAV_EVENT_BUTTON && ev.button.bnum >= 0 && ev.button.bnum < 16) {
      uint16_t bit = (uint16_t)(1u << ev.button.bnum);
      uint16_t b = ev.button.press ? (uint16_t)(*buttons | bit) : (uint16_t)(*buttons & ~bit);
      if (b != *buttons) changed = 1;
      *buttons = b;
    }
  }
  if (got == 0 && g_spnav_fd >= 0) {
    /* Readable with no event: the daemon hung up (libspnav reports it as "no event"). */
    char c;
    ssize_t r = recv(g_spnav_fd, &c, 1, MSG_PEEK | MSG_DONTWAIT);
    if (r == 0 || (r < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) return -1;
  }
  return changed;
}

void pd_spnav_close(void)
{
  if (g_spnav_fd >= 0) spnav_close();
  g_spnav_fd = -1;
}
