/* The contract's stop input on Linux: SIGINT and SIGTERM. */
#define _POSIX_C_SOURCE 200809L
#include "jaco/port/stop.h"

#include <signal.h>
#include <stddef.h>
#include <string.h>

/* Process-wide by nature: a signal handler has nowhere else to write. Plain
 * sig_atomic_t stores are the async-signal-safe way to hand it over. */
static volatile sig_atomic_t g_stop_signal;
static volatile sig_atomic_t g_stop_count;

static void on_stop_signal(int sig)
{
  g_stop_signal = sig;
  g_stop_count = g_stop_count + 1;
}

port_status_t port_stop_install(void)
{
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  /* No SA_RESTART: a blocking call on the way out returns EINTR instead of
   * waiting; the cycle loop itself retries its own sleeps. */
  sa.sa_flags = 0;
  if (sigaction(SIGINT, &sa, NULL) != 0 || sigaction(SIGTERM, &sa, NULL) != 0) {
    return PORT_ERR_ARG;
  }
  struct sigaction ign;
  memset(&ign, 0, sizeof ign);
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  if (sigaction(SIGPIPE, &ign, NULL) != 0) {
    return PORT_ERR_ARG;
  }
  return PORT_OK;
}

int port_stop_requested(void)
{
  return (int)g_stop_signal;
}

int port_stop_count(void)
{
  return (int)g_stop_count;
}
