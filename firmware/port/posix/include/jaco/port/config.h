/* Linux port: strict configuration from an INI file (inih) and the command line.
 *
 * The program describes every setting once, in a table of port_cfg_key_t: INI
 * section and key, type, allowed range or names, where the value goes, help.
 * The same table drives the INI file ([section] key = value), the long options
 * (--section-key VALUE, underscores as dashes, plus an optional short alias
 * such as --baud) and the generated --help. Strict on purpose: an unknown
 * section or key, a key given twice in one file, a number with trailing junk,
 * NaN or inf, a value out of range or a name not in the list is an error whose
 * message names the key (or option) and the file line. Nothing is applied
 * partially: the caller stops before opening any device.
 */
#ifndef JACO_PORT_CONFIG_H
#define JACO_PORT_CONFIG_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include "jaco/port/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  PORT_CFG_DOUBLE,   /* double, finite, in [min, max] */
  PORT_CFG_INT,      /* int, decimal, in [min, max] */
  PORT_CFG_UINT32,   /* uint32_t, decimal, in [min, max] */
  PORT_CFG_BOOL,     /* bool: true/false, yes/no, on/off, 1/0 */
  PORT_CFG_STRING,   /* char[str_cap], at least min characters, must fit */
  PORT_CFG_ENUM      /* int index into names[] (NULL-terminated) */
} port_cfg_type_t;

typedef struct {
  const char *section;        /* INI section, e.g. "link", "joint3" */
  const char *key;            /* INI key, e.g. "baud", "offset_deg" */
  const char *alias;          /* extra long option (e.g. "baud"), or NULL */
  port_cfg_type_t type;
  double min, max;            /* DOUBLE/INT/UINT32 range, inclusive; STRING: min length */
  void *dst;                  /* where the parsed value is stored */
  size_t str_cap;             /* STRING: size of the char array at dst */
  const char *const *names;   /* ENUM: accepted names, NULL-terminated */
  const char *help;           /* one line, with the unit */
} port_cfg_key_t;

/* The set of keys, plus bookkeeping for duplicate detection within one file. */
#define PORT_CFG_MAX_KEYS 512
typedef struct {
  const port_cfg_key_t *keys;
  size_t n_keys;
  uint8_t seen_in_file[PORT_CFG_MAX_KEYS];
  char err[512];              /* last error, names key/option and line */
} port_cfg_t;

port_status_t port_cfg_init(port_cfg_t *c, const port_cfg_key_t *keys, size_t n_keys);

/* Parses value for [section] key. origin names where it came from, e.g.
 * "jaco-fw.ini:12" or "--baud", and goes into the error message. */
port_status_t port_cfg_set(port_cfg_t *c, const char *section, const char *key,
                           const char *value, const char *origin);

/* A boolean word as the INI file takes it: true/false, yes/no, on/off, 1/0
 * (any case). Returns false, *out untouched, for anything else. */
bool port_cfg_parse_bool(const char *v, bool *out);

/* Loads an INI file: every key must be in the table. path must name a
 * readable regular file (a directory or FIFO is refused, named); an error
 * names the file line (FILE:LINE: ...): a refused key, a malformed section
 * header ('[control' without ']'), any other syntax error. */
port_status_t port_cfg_load_ini(port_cfg_t *c, const char *path);

/* Finds the key for a long option name (without "--"): "section-key" with
 * dashes for underscores, or an alias. NULL if there is none. */
const port_cfg_key_t *port_cfg_find_option(const port_cfg_t *c, const char *opt);

/* Writes the option name of k ("link-baud") into out. */
void port_cfg_option_name(const port_cfg_key_t *k, char *out, size_t cap);

/* Formats the current value of k into out (for the effective-config dump). */
void port_cfg_format_value(const port_cfg_key_t *k, char *out, size_t cap);

/* Prints the help of one key: option, alias (unless spelled as the option),
 * type/range/names, default, and its help line below. */
void port_cfg_print_key(const port_cfg_key_t *k, FILE *f);

/* Prints every key, one [section] heading per section, in table order. */
void port_cfg_print_help(const port_cfg_t *c, FILE *f);

/* The same for the keys of one section (NULL: all); returns how many. */
size_t port_cfg_print_help_section(const port_cfg_t *c, const char *section, FILE *f);

/* Prints the effective configuration as an INI file (reloadable). */
void port_cfg_print_ini(const port_cfg_t *c, FILE *f);

#ifdef __cplusplus
}
#endif
#endif
