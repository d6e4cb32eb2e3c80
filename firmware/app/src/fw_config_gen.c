/* jaco-fw-config-gen: the configuration of an MCU image, checked as jaco-fw
 * checks it and written as C (fw_config_builtin.h). */
#define _GNU_SOURCE
#include <errno.h>
#include <libgen.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fw_config_emit.h"
#include "fw_options_cli.h"
#include "jaco/port/bus.h"
#include "jaco/port/clock.h"

#define PROG "jaco-fw-config-gen"

/* Exit codes (also in --help). */
enum { GEN_EXIT_OK = 0, GEN_EXIT_USAGE = 2, GEN_EXIT_OUTPUT = 3 };

static void usage(FILE *f)
{
  fprintf(f,
          "usage: " PROG " --output FILE.c [jaco-fw options: --config FILE, --controller NAME, ...]\n"
          "       " PROG " --help\n\n"
          "Reads jaco-fw's options with jaco-fw's own parser (--config FILE first, then\n"
          "the options, which override it), converts and validates them as jaco-fw does\n"
          "before it opens anything (fw_options_to_core, jc_runtime_init), and writes a C\n"
          "file defining fw_config_builtin (every setting, doubles as hex floats) and\n"
          "fw_config_builtin_ini (the --print-config text), declared in\n"
          "fw_config_builtin.h: the configuration compiled into an MCU image.\n"
          "A bad setting prints jaco-fw's message, with this program's name in front.\n\n"
          "  --output FILE.c   where to write (written to FILE.c.XXXXXX, then renamed);\n"
          "                    checked before anything is read\n"
          "  --help            this text (jaco-fw --help lists jaco-fw's options)\n\n"
          "Exit: 0 written, 2 bad usage or configuration (nothing written),\n"
          "3 output not writable.\n");
}

/* The output must be a regular file (or none yet) in a writable directory:
 * the temporary file and the rename both happen there. */
static int check_output(const char *path, char *why, size_t cap)
{
  struct stat st;
  if (stat(path, &st) == 0) {
    if (!S_ISREG(st.st_mode)) {
      snprintf(why, cap, "%s is not a regular file", path);
      return -1;
    }
    if (access(path, W_OK) != 0) {
      snprintf(why, cap, "%s: %s", path, strerror(errno));
      return -1;
    }
  } else if (errno != ENOENT) {
    snprintf(why, cap, "%s: %s", path, strerror(errno));
    return -1;
  }
  char copy[4096];
  snprintf(copy, sizeof copy, "%s", path);
  const char *dir = dirname(copy);
  errno = 0;
  if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
    snprintf(why, cap, "directory %s: %s", dir, errno ? strerror(errno) : "not a directory");
    return -1;
  }
  if (access(dir, W_OK | X_OK) != 0) {
    snprintf(why, cap, "directory %s: %s", dir, strerror(errno));
    return -1;
  }
  return 0;
}

/* The --print-config text of o. */
static char *ini_text(const fw_options *o)
{
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) {
    return NULL;
  }
  fw_options_print_ini(o, f);
  if (fclose(f) != 0) {
    free(buf);
    return NULL;
  }
  return buf;
}

static int write_output(const char *path, const fw_options *o, const char *ini, const char *const *args, int n)
{
  char tmp[4200];
  snprintf(tmp, sizeof tmp, "%s.XXXXXX", path);
  const int fd = mkstemp(tmp);
  FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
  if (!f) {
    fprintf(stderr, PROG ": cannot write %s: %s\n", tmp, strerror(errno));
    if (fd >= 0) {
      close(fd);
      unlink(tmp);
    }
    return GEN_EXIT_OUTPUT;
  }
  /* mkstemp's 0600 would outlive the rename. */
  const mode_t mask = umask(0);
  umask(mask);
  int bad = fchmod(fd, 0666 & ~mask) != 0;
  bad = fw_config_emit(f, o, ini, args, n) != 0 || bad;
  bad = fclose(f) != 0 || bad;
  if (bad || rename(tmp, path) != 0) {
    fprintf(stderr, PROG ": cannot write %s: %s\n", path, strerror(errno));
    unlink(tmp);
    return GEN_EXIT_OUTPUT;
  }
  return GEN_EXIT_OK;
}

int main(int argc, char **argv)
{
  /* Ours: --output and --help; every other argument is jaco-fw's. */
  char **fw_argv = calloc((size_t)argc + 1u, sizeof *fw_argv);
  if (!fw_argv) {
    return GEN_EXIT_USAGE;
  }
  int fw_argc = 0;
  fw_argv[fw_argc++] = "jaco-fw";
  const char *out = NULL;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--help") == 0) {
      usage(stdout);
      return GEN_EXIT_OK;
    }
    if (strcmp(argv[i], "--output") == 0) {
      if (i + 1 >= argc) {
        fprintf(stderr, PROG ": option --output needs a value\n(" PROG " --help)\n");
        return GEN_EXIT_USAGE;
      }
      out = argv[++i];
    } else if (strncmp(argv[i], "--output=", 9) == 0) {
      out = argv[i] + 9;
    } else {
      fw_argv[fw_argc++] = argv[i];
    }
  }
  if (!out || !out[0]) {
    fprintf(stderr, PROG ": --output FILE.c is required\n(" PROG " --help)\n");
    return GEN_EXIT_USAGE;
  }
  char why[4400];
  if (check_output(out, why, sizeof why) != 0) {
    fprintf(stderr, PROG ": cannot write the output (option --output): %s\n", why);
    return GEN_EXIT_OUTPUT;
  }

  /* jaco-fw's path up to opening anything, with its messages (fw_main.c). */
  static fw_options o;
  char err[1024];
  fw_options_default(&o);
  if (fw_options_parse(&o, fw_argc, fw_argv, err, sizeof err) != 0) {
    fprintf(stderr, PROG ": %s\n(jaco-fw --help lists every option)\n", err);
    return GEN_EXIT_USAGE;
  }
  if (o.help || o.version) {
    fprintf(stderr, PROG ": --help SECTION, --help-all and --version are jaco-fw's (jaco-fw %s)\n",
            o.version ? "--version" : "--help-all");
    return GEN_EXIT_USAGE;
  }
  if (o.print_config) {
    fprintf(stderr, PROG ": option --print-config: the output holds that text (fw_config_builtin_ini)\n");
    return GEN_EXIT_USAGE;
  }
  static jc_config cfg;
  if (fw_options_to_core(&o, &cfg, err, sizeof err) != 0) {
    fprintf(stderr, PROG ": %s\n", err);
    return GEN_EXIT_USAGE;
  }
  /* The runtime validates the whole configuration at init; no bus is open
   * (jaco-fw passes the same unopened link). */
  static jc_runtime rt;
  static port_bus_link link;
  link.bus = NULL;
  link.write_timeout_ns = cfg.reply_timeout_ns;
  const jc_bus bus = port_bus_seam(&link);
  const jc_clock clk = port_clock_seam();
  const jc_rt_status rs = jc_runtime_init(&rt, &cfg, &bus, &clk);
  if (rs != JC_RT_OK) {
    fprintf(stderr, PROG ": configuration rejected by the runtime: %s (%s)\n", rt.config_error,
            jc_rt_status_name(rs));
    return GEN_EXIT_USAGE;
  }

  char *ini = ini_text(&o);
  if (!ini) {
    fprintf(stderr, PROG ": out of memory\n");
    return GEN_EXIT_USAGE;
  }
  const int rc = write_output(out, &o, ini, (const char *const *)(fw_argv + 1), fw_argc - 1);
  free(ini);
  free(fw_argv);
  return rc;
}
