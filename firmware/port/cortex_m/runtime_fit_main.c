/* The whole core on the board, in the board's memory map: the runtime
 * (actuator, control, safety, the double model) and the float and fixed
 * model builds (the golden set, run, not printed) linked into one image whose
 * linker script is the board's; the image builds only if it fits. Under QEMU
 * it initialises the runtime with the default configuration, runs the
 * start-up against a silent bus to its discovery timeout and the stop to
 * DONE, and prints sizeof(jc_runtime), the recorder's depth and the deepest
 * the stack went. Exit code 0 when the runtime did what a silent bus makes it
 * do. */
#include <stdint.h>
#include <stdio.h>

#include "jaco/port/clock.h"
#include "jaco/port/status.h"
#include "jaco/runtime.h"
#include "model_golden.h"

/* Start-up paints the stack from _sstack to below its first frame. */
extern uint32_t _sstack, _estack;
#define STACK_PAINT 0x5A5A5A5Au

/* The runtime in .bss, where the board's linker script puts it. */
static jc_runtime g_rt;

static int32_t silent_write(void *ctx, const uint8_t *buf, size_t len)
{
  (void)ctx;
  (void)buf;
  return (int32_t)len;
}

/* Nothing ever answers: wait out the deadline, as a bus read does. */
static int32_t silent_read(void *ctx, uint8_t *buf, size_t cap, int64_t deadline_ns)
{
  (void)ctx;
  (void)buf;
  (void)cap;
  (void)port_clock_sleep_until_ns(deadline_ns);
  return 0;
}

static void count_line(void *ctx, const char *line)
{
  (void)line;
  ++*(int *)ctx;
}

static size_t stack_high_water(void)
{
  const uint32_t *p = &_sstack;
  while (p < &_estack && *p == STACK_PAINT) {
    ++p;
  }
  return (size_t)((uintptr_t)&_estack - (uintptr_t)p);
}

int main(void)
{
  int failures = 0;
  if (port_clock_init() != PORT_OK) {
    return 1;
  }

  jc_config cfg;
  jc_config_default(&cfg);
  const jc_bus bus = {NULL, silent_write, silent_read};
  const jc_clock clock = port_clock_seam();
  const jc_rt_status st = jc_runtime_init(&g_rt, &cfg, &bus, &clock);
  if (st != JC_RT_OK) {
    printf("fit FAIL jc_runtime_init: %s (%s)\n", jc_rt_status_name(st), g_rt.config_error);
    return 1;
  }
  const size_t stack_init = stack_high_water();
  const int64_t t0 = port_clock_now_ns();
  jc_step r = JC_STEP_BUSY;
  unsigned steps = 0;
  while (r == JC_STEP_BUSY && steps < 1000u) {
    r = jc_runtime_step_startup(&g_rt);
    steps++;
  }
  const jc_reason fault = jc_runtime_fault(&g_rt);
  unsigned cycles = 0;
  jc_cycle_record rec;
  while (jc_runtime_cycle(&g_rt, &rec) == JC_STEP_BUSY && cycles < 1000u) {
    cycles++;
  }
  const int64_t t1 = port_clock_now_ns();
  const size_t stack_runtime = stack_high_water();
  int golden_lines = 0;
  const int n = jcm_golden_run(count_line, &golden_lines);
  if (n <= 0 || n != golden_lines) {
    printf("fit FAIL golden set: %d lines\n", n);
    failures++;
  }

  /* The model builds after the runtime: the stack mark above is the
   * runtime's alone. */
  const size_t stack_golden = stack_high_water();
  if (r != JC_STEP_FAILED || fault != JC_REASON_DISCOVERY_TIMEOUT) {
    printf("fit FAIL start-up on a silent bus: step %d, fault %s\n", (int)r, jc_reason_name(fault));
    failures++;
  }
  if (jc_runtime_state(&g_rt) != JC_STATE_FAULT || cycles >= 1000u) {
    printf("fit FAIL the stop: state %s after %u cycles\n", jc_state_name(jc_runtime_state(&g_rt)), cycles);
    failures++;
  }
  printf("fit sizeof_jc_runtime %u recorder_len %u sizeof_jc_cycle_record %u\n", (unsigned)sizeof(jc_runtime),
         (unsigned)JC_RECORDER_LEN, (unsigned)sizeof(jc_cycle_record));
  printf("fit startup_steps %u stop_cycles %u fault %s run_ms %ld\n", steps, cycles, jc_reason_name(fault),
         (long)((t1 - t0) / 1000000));
  /* Cumulative: each is the deepest so far (printf's own comes last). */
  printf("fit stack_high_water runtime_init %u runtime %u golden %u of %u\n", (unsigned)stack_init,
         (unsigned)stack_runtime, (unsigned)stack_golden, (unsigned)((uintptr_t)&_estack - (uintptr_t)&_sstack));
  printf("fit %s (%d failures)\n", failures == 0 ? "ok" : "FAILED", failures);
  fflush(stdout);
  return failures == 0 ? 0 : 1;
}
