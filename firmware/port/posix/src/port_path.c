#define _POSIX_C_SOURCE 200809L
#include "jaco/port/posix/path.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static bool fail(char *why, size_t cap, const char *fmt, const char *arg)
{
  if (why && cap) {
    snprintf(why, cap, fmt, arg);
  }
  return false;
}

static const char *kind(mode_t m)
{
  return S_ISDIR(m) ? "a directory" : S_ISFIFO(m) ? "a FIFO" : S_ISSOCK(m) ? "a socket"
         : S_ISCHR(m) ? "a character device" : S_ISBLK(m) ? "a block device" : S_ISREG(m) ? "a regular file" : "not a regular file";
}

bool port_path_check_input(const char *path, char *why, size_t why_cap)
{
  if (!path || !path[0]) {
    return fail(why, why_cap, "%s", "empty path");
  }
  /* O_NONBLOCK: opening a FIFO must not wait for a writer. */
  int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    return fail(why, why_cap, "cannot be read: %s", strerror(errno));
  }
  struct stat st;
  const int r = fstat(fd, &st);
  const int e = errno;
  close(fd);
  if (r != 0) {
    return fail(why, why_cap, "cannot be read: %s", strerror(e));
  }
  if (!S_ISREG(st.st_mode)) {
    return fail(why, why_cap, "is %s, not a regular file", kind(st.st_mode));
  }
  return true;
}

/* The directory part of path ("." for a bare name). */
static void dir_of(const char *path, char *dir, size_t cap)
{
  const char *slash = strrchr(path, '/');
  if (!slash) {
    snprintf(dir, cap, ".");
  } else if (slash == path) {
    snprintf(dir, cap, "/");
  } else {
    snprintf(dir, cap, "%.*s", (int)(slash - path), path);
  }
}

static bool dir_usable(const char *dir, char *why, size_t why_cap)
{
  struct stat st;
  if (stat(dir, &st) != 0) {
    return fail(why, why_cap, errno == ENOENT ? "directory '%s' does not exist" : "directory '%s' cannot be used", dir);
  }
  if (!S_ISDIR(st.st_mode)) {
    return fail(why, why_cap, "'%s' is not a directory", dir);
  }
  return true;
}

/* After a stat of path failed: true when it failed only because path does not exist
 * and its directory (into dir) is one to create it in. Called with stat's errno. */
static bool absent_in_usable_dir(const char *path, char *dir, size_t cap, char *why, size_t why_cap)
{
  if (errno != ENOENT) {
    return fail(why, why_cap, "cannot be used: %s", strerror(errno));
  }
  dir_of(path, dir, cap);
  return dir_usable(dir, why, why_cap);
}

bool port_path_check_output(const char *path, port_path_new_t new_file, bool *created, char *why, size_t why_cap)
{
  if (created) {
    *created = false;
  }
  if (!path || !path[0]) {
    return fail(why, why_cap, "%s", "empty path");
  }
  struct stat st;
  if (stat(path, &st) == 0) {
    if (S_ISCHR(st.st_mode)) {
      return true;
    }
    if (!S_ISREG(st.st_mode)) {
      return fail(why, why_cap, "is %s, not a file that can be written", kind(st.st_mode));
    }
    /* Opened without O_TRUNC: the content is the program's to replace later. */
    int fd = open(path, O_WRONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
      return fail(why, why_cap, "cannot be written: %s", strerror(errno));
    }
    close(fd);
    return true;
  }
  char dir[4096];
  if (!absent_in_usable_dir(path, dir, sizeof dir, why, why_cap)) {
    return false;
  }
  /* Creating it is the only test that holds for every user (root included)
   * and every file system (read-only, full inode table). */
  int fd = open(path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    return fail(why, why_cap, "cannot be created: %s", strerror(errno));
  }
  close(fd);
  if (new_file == PORT_PATH_REMOVE) {
    (void)unlink(path);
  } else if (created) {
    *created = true;
  }
  return true;
}

bool port_path_check_output_dir(const char *path, char *why, size_t why_cap)
{
  if (!path || !path[0]) {
    return fail(why, why_cap, "%s", "empty path");
  }
  struct stat st;
  if (stat(path, &st) == 0) {
    if (!S_ISDIR(st.st_mode)) {
      return fail(why, why_cap, "is %s, not a directory", kind(st.st_mode));
    }
    if (access(path, W_OK | X_OK) != 0) {
      return fail(why, why_cap, "cannot be written: %s", strerror(errno));
    }
    return true;
  }
  char dir[4096];
  if (!absent_in_usable_dir(path, dir, sizeof dir, why, why_cap)) {
    return false;
  }
  if (access(dir, W_OK | X_OK) != 0) {
    return fail(why, why_cap, "cannot be created: %s", strerror(errno));
  }
  return true;
}

bool port_path_lcm_file(const char *url, char *path, size_t path_cap, bool *writes)
{
  static const char prefix[] = "file://";
  if (!url || strncmp(url, prefix, sizeof prefix - 1) != 0) {
    return false;
  }
  const char *p = url + sizeof prefix - 1;
  const size_t len = strcspn(p, "?");
  snprintf(path, path_cap, "%.*s", (int)len, p);
  *writes = false;
  const char *arg = p[len] == '?' ? p + len + 1 : NULL;
  while (arg && *arg) {
    const size_t n = strcspn(arg, "&");
    if (n >= 5 && strncmp(arg, "mode=", 5) == 0) {
      *writes = n > 5 && (arg[5] == 'w' || arg[5] == 'a');
    }
    arg = arg[n] == '&' ? arg + n + 1 : NULL;
  }
  return true;
}
