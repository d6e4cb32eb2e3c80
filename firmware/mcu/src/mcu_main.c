/* jaco-fw-mcu: the JACO2 controller as bare-metal firmware on a Cortex-M.
 *
 * The same run as jaco-fw on Linux (fw_run.h: start-up into torque mode,
 * 2 ms cycles, controlled stop, summary), on the Cortex-M port: the RS-485
 * bus on the board's bus UART, telemetry as framed LCM messages on its
 * telemetry UART (jaco-uart-bridge republishes them on the PC), the stop
 * request arriving on that same UART, status text and the summary on the
 * semihosting console. There is no file system: the configuration is the
 * INI compiled into the image (fw_config_builtin.h, made at build time by
 * jaco-fw-config-gen with jaco-fw's own parser and validation).
 *
 * Clocks as on Linux: lockstep runs cycles back to back, paced by the bus;
 * realtime starts each cycle on a SysTick tick at the period (port_tick).
 * Without threads, telemetry is published cooperatively: after each step
 * (lockstep) or in the rest of each 2 ms slot (realtime) the records waiting
 * are encoded and framed into the UART's transmit ring, which its interrupt
 * drains; a full ring drops records (counted), the cycle never waits for it.
 * Exit code (semihosting, qemu's own): jaco-fw's (fw_options.h). */
#include <stdio.h>
#include <string.h>

#include "fw_config_builtin.h"
#include "fw_options.h"
#include "fw_run.h"
#include "fw_telem_record.h"
#include "jaco/port/bus.h"
#include "jaco/port/clock.h"
#include "jaco/port/cortex_m/board.h"
#include "jaco/port/cortex_m/port_cortex_m.h"
#include "jaco/port/status.h"
#include "jaco/port/stop.h"
#include "jaco/port/telem.h"
#include "jaco/runtime.h"
#include "mcu_build.h"

/* Records waiting for the line (JACO_MCU_TELEM_RING_LEN): at about 900
 * framed bytes a cycle, 64 records are 128 ms of telemetry (33 KiB of RAM). */

/* Everything is static: sized at build time, no allocation. The statistics
 * and the telemetry records go to a board's core-coupled RAM where it has
 * one (sections .bss.ccm.*: the STM32F405's 64 KiB CCM, which no DMA
 * reaches and none needs here); other boards place them in .bss. */
#define MCU_CCM(name) __attribute__((section(".bss.ccm." name)))
static jc_runtime g_rt;
static fw_stats g_stats MCU_CCM("stats");
static port_bus_link g_bus;
static fw_telem_rec g_ring_buf[MCU_TELEM_RING_LEN] MCU_CCM("telem");
static fw_telem_rec g_scratch;
static port_telem *g_telem;
#if MCU_FAULT_SNAPSHOT
static jc_recorder g_fault_snapshot;
#define MCU_SNAPSHOT (&g_fault_snapshot)
#else
#define MCU_SNAPSHOT NULL
#endif

/* Heap calls, counted: the images are linked with --wrap=_malloc_r and
 * --wrap=_realloc_r (firmware/mcu/CMakeLists.txt), so every allocation of
 * newlib (stdio takes its buffers at the first lines of the start-up, its
 * number formatting its work space) passes here. Nothing may allocate once the
 * cycles run: the summary says how many did, and tests/mcu checks it is 0. */
struct _reent;
void *__real__malloc_r(struct _reent *r, size_t n);
void *__real__realloc_r(struct _reent *r, void *p, size_t n);
void *__wrap__malloc_r(struct _reent *r, size_t n);
void *__wrap__realloc_r(struct _reent *r, void *p, size_t n);
static volatile uint32_t g_heap_calls;
void *__wrap__malloc_r(struct _reent *r, size_t n)
{
  g_heap_calls = g_heap_calls + 1u;
  return __real__malloc_r(r, n);
}
void *__wrap__realloc_r(struct _reent *r, void *p, size_t n)
{
  g_heap_calls = g_heap_calls + 1u;
  return __real__realloc_r(r, p, n);
}

typedef struct mcu_sink {
  uint8_t buf[FW_TELEM_MSG_MAX];
  uint64_t publish_errors;
} mcu_sink;
static mcu_sink g_sink;

static int emit_frame(void *ctx, const char *channel, const uint8_t *msg, size_t n)
{
  (void)ctx;
  return port_telem_send_lcm(channel, msg, n) == PORT_OK ? 0 : -1;
}

/* The publisher's sink, in the cycle's idle time: the event line on the
 * console, the messages on the telemetry UART. */
static int mcu_sink_fn(void *ctx, const void *rec)
{
  mcu_sink *s = (mcu_sink *)ctx;
  const fw_telem_rec *r = (const fw_telem_rec *)rec;
  if (r->kind == FW_REC_EVENT) {
    fw_telem_print_event(r);
  }
  int rc = fw_telem_encode(r, s->buf, sizeof s->buf, emit_frame, s);
  if (rc != 0) {
    s->publish_errors++;
  }
  return rc;
}

/* Lockstep: hand over what waits after every step (the bus paces the cycle). */
static void after_step(void *ctx)
{
  (void)ctx;
  (void)port_telem_service(g_telem, 0);
}

/* Realtime: publish while the slot leaves time for it (a record's encoding
 * and framing take far less than this margin), then wait for the SysTick
 * tick that starts the slot. The tick runs at the period from the start of
 * the cycles (cycle_phase), so it falls on fw_run's slots; a slot already
 * more than half a period old starts at once. */
#define MCU_IDLE_MARGIN_NS 200000
static int64_t g_period_ns;
static void wait_slot(void *ctx, int64_t slot_ns)
{
  (void)ctx;
  (void)port_telem_service(g_telem, slot_ns - MCU_IDLE_MARGIN_NS);
  while (port_clock_now_ns() < slot_ns - g_period_ns / 2) {
    (void)port_tick_wait();
  }
}

static void cycle_phase(void *ctx, bool entering)
{
  (void)ctx;
  port_tick_stop();
  if (entering) {
    (void)port_tick_start(g_period_ns);
  }
}

int main(void)
{
  static fw_options o;
  static jc_config cfg;
  char err[512];
  port_status_t ps = port_board_init();
  if (ps == PORT_OK) {
    ps = port_clock_init();
  }
  if (ps != PORT_OK) {
    port_status_print("jaco-fw-mcu: board set-up failed: %s\n", port_status_str(ps));
    return FW_EXIT_SETUP;
  }
  port_status_print("jaco-fw-mcu %s on %s, configuration %s\n", MCU_BUILD_VERSION, port_board_name(),
                    fw_config_builtin_source);
  o = fw_config_builtin;
  if (fw_options_to_core(&o, &cfg, err, sizeof err) != 0) {
    port_status_print("jaco-fw-mcu: %s\n", err);
    return FW_EXIT_USAGE;
  }
  if (o.monitor) {
    port_status_print("jaco-fw-mcu: the read-only monitor (monitor.enabled) runs on Linux only\n");
    return FW_EXIT_USAGE;
  }
  if (fw_run_init_runtime(&g_rt, &cfg, &g_bus, "jaco-fw-mcu") != FW_EXIT_OK) {
    return FW_EXIT_USAGE;
  }
  const bool realtime = o.clock == FW_CLOCK_REALTIME;

  ps = port_telem_link_open(MCU_TELEM_BAUD);
  const port_telem_config_t tcfg = {g_ring_buf, sizeof g_ring_buf[0], MCU_TELEM_RING_LEN, mcu_sink_fn,
                                    &g_sink, &g_scratch, cfg.period_ns};
  if (ps == PORT_OK) {
    ps = port_telem_start(&g_telem, &tcfg);
  }
  if (ps == PORT_OK) {
    ps = port_stop_install();
  }
  if (ps != PORT_OK) {
    port_status_print("jaco-fw-mcu: cannot start telemetry and the stop input on UART %u: %s\n",
                      port_board_telem_uart(), port_status_str(ps));
    return FW_EXIT_SETUP;
  }
  char why[128];
  ps = port_bus_open(&g_bus.bus, "bus", o.baud, why, sizeof why);
  if (ps != PORT_OK) {
    port_status_print("jaco-fw-mcu: cannot open the bus UART: %s: %s\n", port_status_str(ps), why);
    return FW_EXIT_SETUP;
  }
  char line[160];
  port_bus_describe(g_bus.bus, line, sizeof line);
  port_status_print("jaco-fw-mcu: bus %s\n", line);
  port_status_print("jaco-fw: %s clock, %.0f Hz, controller %s, trajectory %s, model %s, duration %g s\n",
                    realtime ? "realtime" : "lockstep", 1e9 / (double)cfg.period_ns, cfg.controller,
                    cfg.trajectory, jc_model_scalar_name(cfg.model_scalar), o.duration_s);
  fw_run_print_plan(&cfg, o.baud);

  static fw_run run;
  fw_run_begin(&run, &g_rt, &cfg, &g_stats, g_telem, realtime, o.duration_s, MCU_SNAPSHOT);
  g_period_ns = cfg.period_ns;
  if (realtime && port_tick_start(cfg.period_ns) != PORT_OK) {
    port_status_print("jaco-fw-mcu: the %.1f ms period does not fit SysTick's 24-bit reload at %lu Hz\n",
                      (double)cfg.period_ns / 1e6, (unsigned long)port_board_core_hz());
    return FW_EXIT_USAGE;
  }
  /* No operator bus on the MCU yet (its port has no CAN driver): no op_step, no op_wait;
   * no teleoperation input either. */
  const fw_run_platform plat = {NULL, realtime ? wait_slot : NULL, realtime ? NULL : after_step,
                                realtime ? cycle_phase : NULL, NULL, NULL, NULL, NULL};
  fw_run_startup(&run, &plat);
  const uint32_t heap_before = g_heap_calls;
  fw_run_cycles(&run, &plat);
  const uint32_t heap_during = g_heap_calls - heap_before;
  const port_bus_counters_t bus_counters = port_bus_counters(g_bus.bus);
  port_bus_close(g_bus.bus);
  port_telem_stop(g_telem);
  (void)port_telem_link_drain(port_clock_now_ns() + 2000000000);
  int rc = fw_run_report(&run, &bus_counters, g_sink.publish_errors, NULL, stdout);
  printf("mcu telemetry link     frames %llu, dropped %llu\n", (unsigned long long)port_telem_link_sent(),
         (unsigned long long)port_telem_link_dropped());
  printf("mcu stack high water   %u bytes\n", (unsigned)port_stack_high_water());
  printf("mcu heap calls         %lu before the cycles, %lu during them\n", (unsigned long)heap_before,
         (unsigned long)heap_during);
  (void)fflush(stdout);
  return rc;
}
