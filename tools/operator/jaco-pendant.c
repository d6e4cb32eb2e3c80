/* jaco-pendant: plays the operator's pendant on a SocketCAN interface in the
 * operator bus profile (docs/can-profile.md): heartbeat, enabling switch,
 * e-stop, buttons and 6 axes, from a script, the keyboard or a space mouse;
 * prints the controller's status, emergencies and heartbeat. */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pendant_run.h"

static const char *const kProg = "jaco-pendant";

static void usage(void)
{
  printf("usage: %s --interface IF [--node N] [--controller-node N] [--period-ms MS]\n"
         "                    (--script FILE | --keyboard | --spacemouse) [--log FILE] [--quiet]\n"
         "                    [--duration S] [--dry-run]\n"
         "Plays the operator's pendant on the operator bus (docs/can-profile.md): every period it sends\n"
         "the heartbeat (0x700+node, NMT state), the safety frame (0x180+node: enabling switch, e-stop,\n"
         "buttons, counter, CRC-8) and the axes frames (0x280+node x y z, 0x380+node rx ry rz), and it\n"
         "prints the controller's status (0x180+C), emergencies (0x080+C) and heartbeat (0x700+C) as\n"
         "they change, each line as t=SECONDS since the start.\n"
         "  --interface IF         SocketCAN interface (vcan0, can0)\n"
         "  --node N               the pendant's node id, 1..127 (default 16)\n"
         "  --controller-node N    the controller's node id, 1..127, not the pendant's (default 1)\n"
         "  --period-ms MS         period of all frames, 1..1000 ms (default 10)\n"
         "  --script FILE          one action a line, `DELAY ACTION [ARGS]`, DELAY in seconds after the\n"
         "                         previous line finished; `#` comments. Actions:\n"
         "                           enable released|enabled|panic    estop released|pressed\n"
         "                           buttons MASK                     axes X Y Z RX RY RZ (+-350)\n"
         "                           heartbeat on|off (all frames)    nmt boot|stopped|operational|preop\n"
         "                           corrupt crc|counter|dlc N        (the next N safety frames)\n"
         "                           wait state NAME [TIMEOUT_S]      (controller state, e.g. RUNNING)\n"
         "                           wait op NAME [TIMEOUT_S]         (operator state, e.g. ENABLED)\n"
         "                           wait emcy REASON [TIMEOUT_S]     (an emergency with that reason)\n"
         "                           end\n"
         "                         A wait's timeout defaults to 30 s. The whole script is checked before\n"
         "                         anything is sent. Actions take effect at the next period; each one's\n"
         "                         reaction time (until the controller's status first changed) is printed.\n"
         "  --keyboard             keys: e enable, r release, p panic, s e-stop on/off, h heartbeat on/off,\n"
         "                         q quit (the terminal is restored on exit, SIGINT and SIGTERM)\n"
         "  --spacemouse           the axes and buttons from spacenavd through libspnav ($SPNAV_SOCKET),\n"
         "                         clamped to +-350; the enabling switch from the keys as --keyboard\n"
         "  --log FILE             every frame sent and received, candump -l format\n"
         "  --quiet                no action or controller lines (errors and dry-run frames only)\n"
         "  --duration S           stop after S seconds (default: until the script ends, q or a signal)\n"
         "  --dry-run              no CAN socket: the frames go to stdout in candump -l format (interface\n"
         "                         'dry' unless --interface is given) and nothing is received\n"
         "Exit: 0 done (the script ended, q, --duration, a signal in keyboard / space-mouse mode);\n"
         "1 a signal stopped a script, or the CAN socket failed while running; 2 bad arguments or a bad\n"
         "script line (`FILE:LINE: what`), nothing sent; 3 set-up: no such interface, no AF_CAN in the\n"
         "kernel, the log not writable, spacenavd not reachable (nothing sent); 4 a wait timed out\n"
         "(`FILE:LINE:` and what was last seen); 5 stdout or the --log file could not be written (a\n"
         "full disk): the pendant stops sending at once, which the controller sees as a lost\n"
         "heartbeat.\n",
         kProg);
}

static int usage_error(const char *opt, const char *msg)
{
  fprintf(stderr, "%s: %s: %s (see --help)\n", kProg, opt, msg);
  return PD_EXIT_USAGE;
}

static bool parse_long(const char *v, long lo, long hi, long *out)
{
  if (!v || !v[0]) return false;
  char *end = NULL;
  errno = 0;
  long x = strtol(v, &end, 0);
  if (*end != '\0' || errno != 0 || x < lo || x > hi) return false;
  *out = x;
  return true;
}

static int set_mode(pd_opts *o, pd_mode m, const char *opt)
{
  if (o->mode != PD_MODE_NONE) return usage_error(opt, "only one of --script, --keyboard, --spacemouse");
  o->mode = m;
  return -1;
}

/* -1 when the options are good, else the exit code. */
static int parse_args(int argc, char **argv, pd_opts *o)
{
  memset(o, 0, sizeof *o);
  o->node = 16;
  o->controller_node = 1;
  o->period_ms = 10;
  long v = 0;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    const char *val = i + 1 < argc ? argv[i + 1] : NULL;
    int rc = -1;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      usage();
      if (fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "%s: cannot write stdout: %s\n", kProg, strerror(errno));
        return PD_EXIT_OUTPUT;
      }
      return PD_EXIT_DONE;
    } else if (strcmp(a, "--keyboard") == 0) {
      rc = set_mode(o, PD_MODE_KEYBOARD, a);
    } else if (strcmp(a, "--spacemouse") == 0) {
      rc = set_mode(o, PD_MODE_SPACEMOUSE, a);
    } else if (strcmp(a, "--quiet") == 0) {
      o->quiet = true;
    } else if (strcmp(a, "--dry-run") == 0) {
      o->dry_run = true;
    } else {
      /* options with a value */
      if (strcmp(a, "--interface") == 0) {
        if (!val || !val[0]) return usage_error(a, "missing interface name");
        if (strlen(val) > 15) return usage_error(a, "longer than 15 characters");
        o->interface = val;
      } else if (strcmp(a, "--node") == 0) {
        if (!parse_long(val, 1, JC_OP_NODE_MAX, &v)) return usage_error(a, "not a node id in [1, 127]");
        o->node = (uint8_t)v;
      } else if (strcmp(a, "--controller-node") == 0) {
        if (!parse_long(val, 1, JC_OP_NODE_MAX, &v)) return usage_error(a, "not a node id in [1, 127]");
        o->controller_node = (uint8_t)v;
      } else if (strcmp(a, "--period-ms") == 0) {
        if (!parse_long(val, 1, 1000, &v)) return usage_error(a, "not an integer in [1, 1000]");
        o->period_ms = (int)v;
      } else if (strcmp(a, "--script") == 0) {
        if (!val || !val[0]) return usage_error(a, "missing file");
        rc = set_mode(o, PD_MODE_SCRIPT, a);
        o->script_path = val;
      } else if (strcmp(a, "--log") == 0) {
        if (!val || !val[0]) return usage_error(a, "missing file");
        o->log_path = val;
      } else if (strcmp(a, "--duration") == 0) {
        char *end = NULL;
        double d = val ? strtod(val, &end) : NAN;
        if (!val || end == val || *end != '\0' || !isfinite(d) || d <= 0.0 || d > 1e6) {
          return usage_error(a, "not a number of seconds in (0, 1e6]");
        }
        o->duration_s = d;
      } else {
        return usage_error(a, "unknown option");
      }
      i++;
    }
    if (rc >= 0) return rc;
  }
  if (o->mode == PD_MODE_NONE) return usage_error("mode", "one of --script FILE, --keyboard, --spacemouse is required");
  if (!o->interface && !o->dry_run) return usage_error("--interface", "required");
  if (o->node == o->controller_node) return usage_error("--node", "the pendant's node id is the controller's");
  return -1;
}

int main(int argc, char **argv)
{
  pd_opts o;
  int rc = parse_args(argc, argv, &o);
  if (rc >= 0) return rc;
  pd_script s;
  memset(&s, 0, sizeof s);
  if (o.mode == PD_MODE_SCRIPT && !pd_script_load(o.script_path, &s)) return PD_EXIT_USAGE;
  rc = pd_run(&o, o.mode == PD_MODE_SCRIPT ? &s : NULL);
  pd_script_free(&s);
  return rc;
}
