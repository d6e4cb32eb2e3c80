#define _POSIX_C_SOURCE 200809L
#include "jaco/port/config.h"
#include "jaco/port/posix/path.h"

#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static void set_err(port_cfg_t *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void set_err(port_cfg_t *c, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(c->err, sizeof c->err, fmt, ap);
  va_end(ap);
}

port_status_t port_cfg_init(port_cfg_t *c, const port_cfg_key_t *keys, size_t n_keys)
{
  if (!c || !keys || n_keys == 0 || n_keys > PORT_CFG_MAX_KEYS) {
    return PORT_ERR_ARG;
  }
  memset(c, 0, sizeof *c);
  c->keys = keys;
  c->n_keys = n_keys;
  return PORT_OK;
}

static long find_key(const port_cfg_t *c, const char *section, const char *key)
{
  for (size_t i = 0; i < c->n_keys; i++) {
    if (strcmp(c->keys[i].section, section) == 0 && strcmp(c->keys[i].key, key) == 0) {
      return (long)i;
    }
  }
  return -1;
}

static bool section_known(const port_cfg_t *c, const char *section)
{
  for (size_t i = 0; i < c->n_keys; i++) {
    if (strcmp(c->keys[i].section, section) == 0) {
      return true;
    }
  }
  return false;
}

/* Whole-string decimal number: no trailing junk, finite. */
static bool parse_double(const char *v, double *out)
{
  if (!v || !*v) {
    return false;
  }
  char *end = NULL;
  errno = 0;
  double d = strtod(v, &end);
  if (end == v || errno == ERANGE) {
    return false;
  }
  while (*end == ' ' || *end == '\t') {
    end++;
  }
  if (*end != '\0' || !isfinite(d)) {
    return false;
  }
  *out = d;
  return true;
}

static bool parse_integer(const char *v, long long *out)
{
  if (!v || !*v) {
    return false;
  }
  char *end = NULL;
  errno = 0;
  long long x = strtoll(v, &end, 10);
  if (end == v || errno == ERANGE) {
    return false;
  }
  while (*end == ' ' || *end == '\t') {
    end++;
  }
  if (*end != '\0') {
    return false;
  }
  *out = x;
  return true;
}

bool port_cfg_parse_bool(const char *v, bool *out)
{
  if (!v) {
    return false;
  }
  static const char *const t[] = {"1", "true", "yes", "on"};
  static const char *const f[] = {"0", "false", "no", "off"};
  for (size_t i = 0; i < 4; i++) {
    if (strcasecmp(v, t[i]) == 0) {
      *out = true;
      return true;
    }
    if (strcasecmp(v, f[i]) == 0) {
      *out = false;
      return true;
    }
  }
  return false;
}

static void names_list(const port_cfg_key_t *k, char *out, size_t cap)
{
  out[0] = '\0';
  for (size_t i = 0; k->names && k->names[i]; i++) {
    size_t len = strlen(out);
    snprintf(out + len, cap - len, "%s%s", i ? "|" : "", k->names[i]);
  }
}

port_status_t port_cfg_set(port_cfg_t *c, const char *section, const char *key, const char *value,
                           const char *origin)
{
  if (!c || !section || !key || !value) {
    return PORT_ERR_ARG;
  }
  if (!origin) {
    origin = "?";
  }
  long idx = find_key(c, section, key);
  if (idx < 0) {
    if (!section_known(c, section)) {
      set_err(c, "%s: unknown section [%s]", origin, section);
    } else {
      set_err(c, "%s: unknown key '%s' in [%s]", origin, key, section);
    }
    return PORT_ERR_CONFIG;
  }
  const port_cfg_key_t *k = &c->keys[idx];
  switch (k->type) {
  case PORT_CFG_DOUBLE: {
    double d;
    if (!parse_double(value, &d)) {
      set_err(c, "%s: [%s] %s: '%s' is not a finite number", origin, section, key, value);
      return PORT_ERR_CONFIG;
    }
    if (d < k->min || d > k->max) {
      set_err(c, "%s: [%s] %s: %g is out of range [%g, %g]", origin, section, key, d, k->min,
              k->max);
      return PORT_ERR_CONFIG;
    }
    *(double *)k->dst = d;
    break;
  }
  case PORT_CFG_INT:
  case PORT_CFG_UINT32: {
    long long x;
    if (!parse_integer(value, &x)) {
      set_err(c, "%s: [%s] %s: '%s' is not an integer", origin, section, key, value);
      return PORT_ERR_CONFIG;
    }
    if ((double)x < k->min || (double)x > k->max) {
      set_err(c, "%s: [%s] %s: %lld is out of range [%.0f, %.0f]", origin, section, key, x,
              k->min, k->max);
      return PORT_ERR_CONFIG;
    }
    if (k->type == PORT_CFG_INT) {
      *(int *)k->dst = (int)x;
    } else {
      *(uint32_t *)k->dst = (uint32_t)x;
    }
    break;
  }
  case PORT_CFG_BOOL: {
    bool b;
    if (!port_cfg_parse_bool(value, &b)) {
      set_err(c, "%s: [%s] %s: '%s' is not a boolean (true/false)", origin, section, key, value);
      return PORT_ERR_CONFIG;
    }
    *(bool *)k->dst = b;
    break;
  }
  case PORT_CFG_STRING: {
    size_t len = strlen(value);
    size_t min_len = k->min > 0 ? (size_t)k->min : 0u;
    if (len < min_len || len >= k->str_cap) {
      set_err(c, "%s: [%s] %s: value must be %zu..%zu characters", origin, section, key, min_len,
              k->str_cap - 1);
      return PORT_ERR_CONFIG;
    }
    memcpy(k->dst, value, len + 1);
    break;
  }
  case PORT_CFG_ENUM: {
    for (int i = 0; k->names && k->names[i]; i++) {
      if (strcmp(value, k->names[i]) == 0) {
        *(int *)k->dst = i;
        return PORT_OK;
      }
    }
    char list[256];
    names_list(k, list, sizeof list);
    set_err(c, "%s: [%s] %s: '%s' is not one of %s", origin, section, key, value, list);
    return PORT_ERR_CONFIG;
  }
  }
  return PORT_OK;
}

typedef struct {
  port_cfg_t *c;
  const char *path;
  FILE *f;
  int line;            /* the line inih is on: counted by the reader (inih does not pass it) */
  bool at_line_start;
  bool failed;         /* a key was refused (c->err has it) ... */
  int failed_line;     /* ... on this line */
} ini_ctx_t;

/* inih's reader: counts lines (the handler's messages name them), and stops
 * at the first refused key. */
static char *ini_reader_fn(char *str, int num, void *stream)
{
  ini_ctx_t *x = (ini_ctx_t *)stream;
  if (x->failed || !fgets(str, num, x->f)) {
    return NULL;
  }
  if (x->at_line_start) {
    x->line++;
  }
  const size_t len = strlen(str);
  /* A line longer than inih's buffer comes in pieces: one line still. */
  x->at_line_start = len > 0 && str[len - 1] == '\n';
  return str;
}

static int ini_handler_fn(void *user, const char *section, const char *name, const char *value)
{
  ini_ctx_t *x = (ini_ctx_t *)user;
  if (x->failed) {
    return 0; /* keep the first error only */
  }
  x->failed_line = x->line;
  char origin[300];
  snprintf(origin, sizeof origin, "%s:%d", x->path, x->line);
  if (!section[0]) {
    set_err(x->c, "%s: key '%s' outside any [section]", origin, name);
    x->failed = true;
    return 0;
  }
  long idx = find_key(x->c, section, name);
  if (idx >= 0 && x->c->seen_in_file[idx]) {
    set_err(x->c, "%s: [%s] %s given twice", origin, section, name);
    x->failed = true;
    return 0;
  }
  if (port_cfg_set(x->c, section, name, value, origin) != PORT_OK) {
    x->failed = true;
    return 0;
  }
  x->c->seen_in_file[idx] = 1;
  return 1;
}

/* The text of line n of path, for a syntax error's message. */
static void line_text(const char *path, int n, char *out, size_t cap)
{
  out[0] = '\0';
  FILE *f = fopen(path, "r");
  if (!f) {
    return;
  }
  char buf[256];
  int at = 0;
  bool start = true;
  while (fgets(buf, sizeof buf, f)) {
    if (start) {
      at++;
    }
    if (at == n && start) {
      const char *p = buf;
      while (*p == ' ' || *p == '\t') {
        p++;
      }
      snprintf(out, cap, "%.*s", (int)strcspn(p, "\r\n"), p);
      break;
    }
    start = strchr(buf, '\n') != NULL;
  }
  fclose(f);
}

port_status_t port_cfg_load_ini(port_cfg_t *c, const char *path)
{
  if (!c || !path) {
    return PORT_ERR_ARG;
  }
  /* A directory reads as an empty file and a FIFO blocks: only a readable
   * regular file is a configuration. */
  char why[256];
  if (!port_path_check_input(path, why, sizeof why)) {
    set_err(c, "%s: configuration file %s", path, why);
    return PORT_ERR_CONFIG;
  }
  FILE *f = fopen(path, "r");
  if (!f) {
    set_err(c, "%s: cannot open configuration file: %s", path, strerror(errno));
    return PORT_ERR_CONFIG;
  }
  memset(c->seen_in_file, 0, sizeof c->seen_in_file);
  ini_ctx_t x = {c, path, f, 0, true, false, 0};
  int r = ini_parse_stream(ini_reader_fn, &x, ini_handler_fn, &x);
  const bool read_error = ferror(f) != 0;
  fclose(f);
  if (r == -2) {
    set_err(c, "%s: out of memory while parsing", path);
    return PORT_ERR_CONFIG;
  }
  /* The first error in the file wins: a syntax error inih found before the
   * refused key (a header without ']' is one: the keys below it would be
   * read into the section before and refused there), else the key. */
  if (r > 0 && !(x.failed && x.failed_line == r)) {
    char text[96];
    line_text(path, r, text, sizeof text);
    if (text[0] == '[') {
      set_err(c, "%s:%d: malformed section header '%s' (expected [section])", path, r, text);
    } else {
      set_err(c, "%s:%d: syntax error (expected [section] or key = value): '%s'", path, r, text);
    }
    return PORT_ERR_CONFIG;
  }
  if (x.failed) {
    return PORT_ERR_CONFIG;
  }
  if (read_error) {
    set_err(c, "%s: read error", path);
    return PORT_ERR_CONFIG;
  }
  return PORT_OK;
}

void port_cfg_option_name(const port_cfg_key_t *k, char *out, size_t cap)
{
  snprintf(out, cap, "%s-%s", k->section, k->key);
  for (char *p = out; *p; p++) {
    if (*p == '_') {
      *p = '-';
    }
  }
}

const port_cfg_key_t *port_cfg_find_option(const port_cfg_t *c, const char *opt)
{
  char name[128];
  for (size_t i = 0; i < c->n_keys; i++) {
    const port_cfg_key_t *k = &c->keys[i];
    if (k->alias && strcmp(k->alias, opt) == 0) {
      return k;
    }
    port_cfg_option_name(k, name, sizeof name);
    if (strcmp(name, opt) == 0) {
      return k;
    }
  }
  return NULL;
}

void port_cfg_format_value(const port_cfg_key_t *k, char *out, size_t cap)
{
  switch (k->type) {
  case PORT_CFG_DOUBLE: {
    /* Shortest of %.15g/%.17g that reads back to the same double. */
    double v = *(const double *)k->dst;
    snprintf(out, cap, "%.15g", v);
    if (strtod(out, NULL) != v) {
      snprintf(out, cap, "%.17g", v);
    }
    break;
  }
  case PORT_CFG_INT: snprintf(out, cap, "%d", *(const int *)k->dst); break;
  case PORT_CFG_UINT32: snprintf(out, cap, "%u", *(const uint32_t *)k->dst); break;
  case PORT_CFG_BOOL: snprintf(out, cap, "%s", *(const bool *)k->dst ? "true" : "false"); break;
  case PORT_CFG_STRING: snprintf(out, cap, "%s", (const char *)k->dst); break;
  case PORT_CFG_ENUM: {
    int i = *(const int *)k->dst;
    snprintf(out, cap, "%s", (k->names && i >= 0) ? k->names[i] : "?");
    break;
  }
  }
}

void port_cfg_print_key(const port_cfg_key_t *k, FILE *f)
{
  char opt[128], range[256], val[128];
  port_cfg_option_name(k, opt, sizeof opt);
  port_cfg_format_value(k, val, sizeof val);
  switch (k->type) {
  case PORT_CFG_DOUBLE: snprintf(range, sizeof range, "number in [%g, %g]", k->min, k->max); break;
  case PORT_CFG_INT:
  case PORT_CFG_UINT32: snprintf(range, sizeof range, "integer in [%.0f, %.0f]", k->min, k->max); break;
  case PORT_CFG_BOOL: snprintf(range, sizeof range, "true|false"); break;
  case PORT_CFG_STRING: snprintf(range, sizeof range, "text"); break;
  case PORT_CFG_ENUM: names_list(k, range, sizeof range); break;
  }
  /* An alias spelled like the option itself (lcm-url) is one name, shown once. */
  const bool alias = k->alias && strcmp(k->alias, opt) != 0;
  fprintf(f, "  --%s%s%s  (%s = ..., %s; default %s)\n      %s\n", opt, alias ? ", --" : "", alias ? k->alias : "",
          k->key, range, val, k->help ? k->help : "");
}

size_t port_cfg_print_help_section(const port_cfg_t *c, const char *section, FILE *f)
{
  const char *last = "";
  size_t n = 0;
  for (size_t i = 0; i < c->n_keys; i++) {
    const port_cfg_key_t *k = &c->keys[i];
    if (section && strcmp(section, k->section) != 0) {
      continue;
    }
    if (strcmp(last, k->section) != 0) {
      fprintf(f, "\n  [%s]\n", k->section);
      last = k->section;
    }
    port_cfg_print_key(k, f);
    n++;
  }
  return n;
}

void port_cfg_print_help(const port_cfg_t *c, FILE *f)
{
  (void)port_cfg_print_help_section(c, NULL, f);
}

void port_cfg_print_ini(const port_cfg_t *c, FILE *f)
{
  const char *last = "";
  char val[256];
  for (size_t i = 0; i < c->n_keys; i++) {
    const port_cfg_key_t *k = &c->keys[i];
    if (strcmp(last, k->section) != 0) {
      fprintf(f, "%s[%s]\n", i ? "\n" : "", k->section);
      last = k->section;
    }
    port_cfg_format_value(k, val, sizeof val);
    if (k->help && k->help[0]) {
      fprintf(f, "; %s\n", k->help);
    }
    fprintf(f, "%s = %s\n", k->key, val);
  }
}
