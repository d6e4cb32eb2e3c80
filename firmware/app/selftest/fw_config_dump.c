/* The conversion's result as text, expanded from the option table's core
 * column (fw_options_table.h). */
#include "fw_config_dump.h"

#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "jaco/port/bus.h"
#include "jaco/port/clock.h"

/* Two 32-bit halves: newlib-nano cannot print 64-bit integers. */
static void put_u64(const char *name, int idx, uint64_t v)
{
  printf("%s[%d] %08lx%08lx\n", name, idx, (unsigned long)(v >> 32), (unsigned long)(v & 0xffffffffu));
}
static void dump_f64(const char *name, int idx, double v)
{
  uint64_t u;
  memcpy(&u, &v, sizeof u);
  put_u64(name, idx, u);
}
static void dump_f32(const char *name, int idx, float v)
{
  uint32_t u;
  memcpy(&u, &v, sizeof u);
  printf("%s[%d] f%08lx\n", name, idx, (unsigned long)u);
}
static void dump_int(const char *name, int idx, long long v) { put_u64(name, idx, (uint64_t)v); }
static void dump_str(const char *name, int idx, const char *v) { printf("%s[%d] '%s'\n", name, idx, v); }

#define DUMP(name, idx, v)                                                                             \
  _Generic((v), double: dump_f64, float: dump_f32, char *: dump_str, const char *: dump_str, \
           default: dump_int)(name, idx, v)

/* Rows whose conv keeps the value in the program print nothing. */
#define FW_DUMP_APP(name, idx, v)
#define FW_DUMP_DERIVED(name, idx, v)
#define FW_DUMP_SAME(name, idx, v) DUMP(name, idx, v);
#define FW_DUMP_DEG FW_DUMP_SAME
#define FW_DUMP_MM FW_DUMP_SAME
#define FW_DUMP_MS_NS FW_DUMP_SAME
#define FW_DUMP_US_NS FW_DUMP_SAME
#define FW_DUMP_PER_CYCLE FW_DUMP_SAME
#define FW_DUMP_F32 FW_DUMP_SAME
#define FW_DUMP_FLAG_WORD FW_DUMP_SAME
#define FW_DUMP_PLAN_CMD FW_DUMP_SAME
#define FW_DUMP_CYCLES_2MS FW_DUMP_SAME

static uint32_t fnv1a(const char *s)
{
  uint32_t h = 2166136261u;
  for (; *s; s++) {
    h = (h ^ (uint8_t)*s) * 16777619u;
  }
  return h;
}

int fw_config_dump(const fw_options *o, const char *ini)
{
  static jc_config c;
  memset(&c, 0, sizeof c);
  char err[512];
  if (fw_options_to_core(o, &c, err, sizeof err) != 0) {
    printf("to_core refused: %s\n", err);
    return 1;
  }
  static jc_runtime rt;
  port_bus_link link = {0};
  const jc_bus bus = port_bus_seam(&link);
  const jc_clock clk = port_clock_seam();
  const jc_rt_status rs = jc_runtime_init(&rt, &c, &bus, &clk);
  printf("runtime %s %s\n", jc_rt_status_name(rs), rs == JC_RT_OK ? "-" : rt.config_error);
#define FW_KEY(type, section, key, alias, field, conv, core, lo, hi, def, help) FW_DUMP_##conv(#core, 0, c.core)
#define FW_AXIS(type, section, key_pre, key_post, field, conv, core, lo, hi, def, help) \
  FW_DUMP_##conv(#core, i, c.core[i])
#define FW_JOINT(type, key, field, conv, core, lo, hi, def, help) FW_DUMP_##conv(#core, j, c.core[j])
#define FW_AXES_BEGIN for (int i = 0; i < 3; i++) {
#define FW_AXES_END }
#define FW_JOINTS_BEGIN for (int j = 0; j < JC_NJ; j++) {
#define FW_JOINTS_END }
#include "fw_options_table.h"
  /* What no single key decides (fw_options_convert). */
  DUMP("reply_timeout_ns", 0, c.reply_timeout_ns);
  DUMP("gains.period_s", 0, c.gains.period_s);
  for (int j = 0; j < JC_NJ; j++) {
    DUMP("torque_safety_max_Nm", j, c.torque_safety_max_Nm[j]);
    DUMP("gains.jt_kd_soft_Nms_rad", j, c.gains.jt_kd_soft_Nms_rad[j]);
    DUMP("limits.q_min_rad", j, c.limits.q_min_rad[j]);
    DUMP("limits.q_max_rad", j, c.limits.q_max_rad[j]);
  }
  printf("ini %lu fnv %08lx\n", (unsigned long)strlen(ini), (unsigned long)fnv1a(ini));
  printf("end\n");
  return rs == JC_RT_OK ? 0 : 1;
}
