/* jaco-uart-bridge, the LCM side: the URL's output checked before the line
 * is opened (so a log that cannot be written costs no MCU run), and the
 * publisher. */
#define _GNU_SOURCE
#include "uart_bridge.h"

#include <errno.h>
#include <limits.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <lcm/lcm.h>

static const char *const kProg = "jaco-uart-bridge";

/* The value of option key in "k1=v1&k2=v2" (into out), false if absent. */
static bool url_option(const char *opts, const char *key, char *out, size_t cap)
{
  const size_t kl = strlen(key);
  for (const char *p = opts; p && *p;) {
    const char *end = strchr(p, '&');
    const size_t len = end ? (size_t)(end - p) : strlen(p);
    if (len > kl && strncmp(p, key, kl) == 0 && p[kl] == '=') {
      const size_t vl = len - kl - 1;
      if (vl >= cap) {
        return false;
      }
      memcpy(out, p + kl + 1, vl);
      out[vl] = '\0';
      return true;
    }
    p = end ? end + 1 : NULL;
  }
  return false;
}

int ub_lcm_check_url(const char *url)
{
  if (url[0] == '\0') {
    fprintf(stderr, "%s: --lcm-url: empty (see --help)\n", kProg);
    return 2;
  }
  if (strcmp(url, "none") == 0 || strncmp(url, "file://", 7) != 0) {
    /* Network providers are checked by lcm_create itself. */
    return 0;
  }
  char path[PATH_MAX];
  const char *p = url + 7;
  const char *q = strchr(p, '?');
  const size_t n = q ? (size_t)(q - p) : strlen(p);
  if (n == 0 || n >= sizeof path) {
    fprintf(stderr, "%s: --lcm-url %s: no log file path (see --help)\n", kProg, url);
    return 2;
  }
  memcpy(path, p, n);
  path[n] = '\0';
  char mode[8] = "r"; /* the file provider's default */
  if (q) {
    (void)url_option(q + 1, "mode", mode, sizeof mode);  /* a value too long stays "r": rejected */
  }
  if (strcmp(mode, "w") != 0 && strcmp(mode, "a") != 0) {
    fprintf(stderr, "%s: --lcm-url %s: a log written by the bridge needs ?mode=w or ?mode=a (see --help)\n", kProg,
            url);
    return 2;
  }
  char dir[PATH_MAX];
  memcpy(dir, path, n + 1);
  char *slash = strrchr(dir, '/');
  if (!slash) {
    strcpy(dir, ".");
  } else if (slash == dir) {
    dir[1] = '\0';
  } else {
    *slash = '\0';
  }
  struct stat st;
  if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
    fprintf(stderr, "%s: --lcm-url %s: directory %s does not exist\n", kProg, url, dir);
    return 3;
  }
  if (access(dir, W_OK | X_OK) != 0) {
    fprintf(stderr, "%s: --lcm-url %s: directory %s is not writable: %s\n", kProg, url, dir, strerror(errno));
    return 3;
  }
  if (stat(path, &st) == 0) {
    if (S_ISDIR(st.st_mode)) {
      fprintf(stderr, "%s: --lcm-url %s: %s is a directory\n", kProg, url, path);
      return 3;
    }
    if (access(path, W_OK) != 0) {
      fprintf(stderr, "%s: --lcm-url %s: %s is not writable: %s\n", kProg, url, path, strerror(errno));
      return 3;
    }
  }
  return 0;
}

void *ub_lcm_open(const char *url)
{
  lcm_t *lcm = lcm_create(url);
  if (!lcm) {
    fprintf(stderr, "%s: cannot create LCM on '%s' (option --lcm-url)\n", kProg, url);
  }
  return lcm;
}

void ub_lcm_close(void *lcm)
{
  if (lcm) {
    lcm_destroy((lcm_t *)lcm);
  }
}

int ub_lcm_publish(void *lcm, const char *channel, const uint8_t *payload, size_t n)
{
  return lcm_publish((lcm_t *)lcm, channel, payload, (unsigned int)n) == 0 ? 0 : -1;
}
