/* Linux port: paths a program is given, checked before it acts.
 *
 * A run that drives the arm must not find out after its first cycle that a
 * file it will write later cannot be written, nor read a directory or a FIFO
 * as an empty configuration. Every program checks each path it takes with
 * these before it opens its bus; the messages name the path and the reason.
 * Small and self-contained (libc only): jaco-fw's port and jaco-hostsim both
 * link it (path.cmake).
 */
#ifndef JACO_PORT_POSIX_PATH_H
#define JACO_PORT_POSIX_PATH_H

#include <stdbool.h>
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* An input: a regular file that can be opened for reading. A directory, FIFO,
 * socket or device is refused (a FIFO is not opened for long: O_NONBLOCK).
 * Returns true, or false with the reason (without the path) in why. */
bool port_path_check_input(const char *path, char *why, size_t why_cap);

/* What port_path_check_output does to a file that does not exist yet. */
typedef enum {
  PORT_PATH_KEEP,   /* creates it (empty) and leaves it: the program writes it at once */
  PORT_PATH_REMOVE  /* creates it and removes it again: written later, or only on an event */
} port_path_new_t;

/* An output: the file can be created or written. An existing regular file is
 * opened for writing without truncating it (its content stays until the
 * program writes it); a character device (/dev/null) is taken as is; a
 * directory, FIFO or socket is refused; a file that does not exist is
 * created in its directory (which must exist) and kept or removed by
 * new_file; *created (if not NULL) says whether a kept file was made here,
 * so a caller refusing the run for another reason can remove it again.
 * Returns true, or false with the reason in why. */
bool port_path_check_output(const char *path, port_path_new_t new_file, bool *created, char *why, size_t why_cap);

/* An output directory (files are written into it): it exists and is a
 * writable directory, or its parent is (the program creates it). */
bool port_path_check_output_dir(const char *path, char *why, size_t why_cap);

/* LCM's file provider (file://PATH[?mode=r|w|a...]): true if url is one, with
 * its path in path and *writes set for mode w or a (LCM's default is r). */
bool port_path_lcm_file(const char *url, char *path, size_t path_cap, bool *writes);

#ifdef __cplusplus
}
#endif
#endif
