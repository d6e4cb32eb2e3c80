/* The Cortex-M port's UART services under QEMU, driven by a host test
 * (tests/cross/test_cross_uart.cpp) on the other end of both UARTs: the bus
 * UART (uart0) and the telemetry UART (uart1) on Unix sockets. The bus also
 * carries the steps' hand-shake: one byte from this side says a step begins.
 *
 *   R  ready; the host sends ECHO_BYTES of xorshift32 (seed 1), this side
 *      echoes them through port_bus_read_until / write_until (the rings wrap
 *      many times) and checks them itself
 *   T  the host sends 3 bytes; a read for 8 must time out at its deadline
 *      with those 3
 *   L  telemetry: frames through the contract's ring and service into the
 *      link, then frames until the transmit ring is full (interrupts masked)
 *   S  the host sends garbage and broken stop frames on the telemetry line,
 *      which must not stop; G: then one good stop frame, which must
 *   E  end: tick and stack checks follow, the summary goes to semihosting
 *
 * Output: lines on the semihosting console (SYS_WRITE0, no stdio: the image
 * must link no allocator); exit code 0 when every check held. */
#include <stdint.h>
#include <string.h>

#include "jaco/port/bus.h"
#include "jaco/port/clock.h"
#include "jaco/port/cortex_m/board.h"
#include "jaco/port/cortex_m/port_cortex_m.h"
#include "jaco/port/cortex_m/uart.h"
#include "jaco/port/stop.h"
#include "jaco/port/telem.h"
#include "jaco/port/telem_frame.h"
#include "selftest_semihost.h"

#define BAUD 1000000u
#define ECHO_BYTES 65536u
#define TELEM_RECORDS 300u
#define TELEM_CHANNEL "JACO_SELFTEST"
#define FILL_CHANNEL "JACO_SELFTEST_FILL"
#define FILL_PAYLOAD 1000u
#define STOP_BAD_BYTES 40u
#define MS 1000000LL
/* How long a step waits for the host's next bytes. The port clock is QEMU's
 * virtual clock, which runs on while a loaded host deschedules QEMU or the
 * test: a step's wait is generous (the host's own is 60 s), and only the
 * timeout step measures a deadline. */
#define STEP_WAIT_NS (30000 * MS)

static int g_failures;

/* ---- semihosting text output, without stdio ---- */

static void sh_write0(const char *s)
{
  (void)selftest_semihost(0x04, (void *)(uintptr_t)s); /* SYS_WRITE0 */
}

static char g_line[160];
static size_t g_len;

static void out_s(const char *s)
{
  while (*s != '\0' && g_len + 1u < sizeof g_line) {
    g_line[g_len++] = *s++;
  }
  g_line[g_len] = '\0';
}

static void out_u(uint64_t v)
{
  char d[21];
  size_t i = sizeof d - 1u;
  d[i] = '\0';
  do {
    d[--i] = (char)('0' + (char)(v % 10u));
    v /= 10u;
  } while (v != 0u);
  out_s(&d[i]);
}

static void out_i(int64_t v)
{
  if (v < 0) {
    out_s("-");
    out_u((uint64_t)(-(v + 1)) + 1u);
  } else {
    out_u((uint64_t)v);
  }
}

static void out_end(void)
{
  out_s("\n");
  sh_write0(g_line);
  g_len = 0;
  g_line[0] = '\0';
}

static void check(int ok, const char *what)
{
  if (!ok) {
    g_failures++;
    out_s("uart FAIL ");
    out_s(what);
    out_end();
  }
}

/* ---- the steps ---- */

static uint32_t xorshift32(uint32_t *s)
{
  uint32_t x = *s;
  x ^= x << 13;
  x ^= x >> 17;
  x ^= x << 5;
  *s = x;
  return x;
}

static port_bus *g_bus;

static void mark(uint8_t step)
{
  size_t w = 0;
  check(port_bus_write_until(g_bus, &step, 1, port_clock_now_ns() + STEP_WAIT_NS, &w) == PORT_OK && w == 1u,
        "step mark written");
}

static void step_echo(void)
{
  uint8_t buf[256];
  uint32_t prng = 1u;
  uint32_t got_total = 0, mismatches = 0;
  int timeouts = 0;
  while (got_total < ECHO_BYTES) {
    size_t got = 0;
    const port_status_t st = port_bus_read_until(g_bus, buf, sizeof buf, 1, port_clock_now_ns() + STEP_WAIT_NS, &got);
    if (st != PORT_OK) {
      timeouts++;
      break;
    }
    for (size_t i = 0; i < got; i++) {
      if (buf[i] != (uint8_t)(xorshift32(&prng) & 0xFFu)) {
        mismatches++;
      }
    }
    size_t w = 0;
    if (port_bus_write_until(g_bus, buf, got, port_clock_now_ns() + STEP_WAIT_NS, &w) != PORT_OK || w != got) {
      timeouts++;
      break;
    }
    got_total += (uint32_t)got;
  }
  const port_uart_counters_t u = port_uart_counters(port_board_bus_uart());
  const port_bus_counters_t c = port_bus_counters(g_bus);
  check(got_total == ECHO_BYTES && mismatches == 0u && timeouts == 0, "echo: every byte, in order");
  check(u.rx_overflow == 0u && u.hw_overrun == 0u && c.io_errors == 0u, "echo: nothing lost in the driver");
  check(c.bytes_rx == ECHO_BYTES && c.bytes_tx == ECHO_BYTES + 1u, "echo: the bus counts what it moved");
  out_s("uart echo bytes ");
  out_u(got_total);
  out_s(" mismatches ");
  out_u(mismatches);
  out_s(" rx_overflow ");
  out_u(u.rx_overflow);
  out_s(" hw_overrun ");
  out_u(u.hw_overrun);
  out_s(" reads ");
  out_u(c.reads);
  out_end();
}

static void step_timeout(void)
{
  uint8_t buf[16];
  size_t got = 0;
  const uint64_t timeouts0 = port_bus_counters(g_bus).read_timeouts;
  const int64_t deadline = port_clock_now_ns() + 200 * MS;
  const port_status_t st = port_bus_read_until(g_bus, buf, sizeof buf, 8, deadline, &got);
  const int64_t back = port_clock_now_ns();
  check(st == PORT_ERR_TIMEOUT, "a short read times out");
  check(got == 3u && buf[0] == 0x11u && buf[1] == 0x22u && buf[2] == 0x33u, "a timed-out read keeps its bytes");
  check(back >= deadline, "a read never returns before its deadline");
  /* A deadline in the past: what is there (nothing), at once. */
  const int64_t p0 = port_clock_now_ns();
  size_t got2 = 7;
  const port_status_t st2 = port_bus_read_until(g_bus, buf, sizeof buf, 1, p0 - 1, &got2);
  const int64_t p1 = port_clock_now_ns();
  check(st2 == PORT_ERR_TIMEOUT && got2 == 0u, "a past deadline reads what is there");
  check(port_bus_counters(g_bus).read_timeouts == timeouts0 + 2u, "read timeouts counted");
  size_t got3 = 9;
  check(port_bus_read_until(g_bus, buf, 4, 5, deadline, &got3) == PORT_ERR_ARG && got3 == 0u, "min over cap refused");
  out_s("uart timeout got ");
  out_u(got);
  out_s(" late_ns ");
  out_i(back - deadline);
  out_s(" past_ns ");
  out_i(p1 - p0);
  out_end();
}

/* The record the cycle would push: here an index the sink turns into a message. */
typedef struct {
  uint32_t i;
} rec_t;

static void payload_of(uint32_t i, uint8_t *p, size_t *n)
{
  *n = 4u + (i * 37u) % 700u;
  p[0] = (uint8_t)i;
  p[1] = (uint8_t)(i >> 8);
  p[2] = (uint8_t)(i >> 16);
  p[3] = (uint8_t)(i >> 24);
  for (size_t j = 4; j < *n; j++) {
    p[j] = (uint8_t)(i + j * 7u);
  }
}

static int telem_sink(void *ctx, const void *rec)
{
  (void)ctx;
  rec_t r;
  memcpy(&r, rec, sizeof r);
  static uint8_t msg[TELEM_FRAME_PAYLOAD_MAX];
  size_t n = 0;
  payload_of(r.i, msg, &n);
  /* The link never waits: a full ring is a publish failure the test counts. */
  return port_telem_send_lcm(TELEM_CHANNEL, msg, n) == PORT_OK ? 0 : -1;
}

static void step_telem(void)
{
  static uint8_t ring[64 * sizeof(rec_t)];
  rec_t scratch;
  port_telem *t = NULL;
  port_telem_config_t cfg = {ring, sizeof(rec_t), 64, telem_sink, NULL, &scratch, 2 * MS};
  check(port_telem_start(&t, &cfg) == PORT_OK && t != NULL, "telem start");
  const uint64_t sent0 = port_telem_link_sent(), dropped0 = port_telem_link_dropped();
  /* A cycle's worth at a time (at most 4 frames of 733 bytes fit the
   * transmit ring), the link drained in between as the idle time would. */
  for (uint32_t i = 0; i < TELEM_RECORDS;) {
    for (uint32_t k = 0; k < 4u && i < TELEM_RECORDS; k++, i++) {
      rec_t r = {i};
      check(port_telem_push(t, &r), "push into a ring with room");
    }
    check(port_telem_service(t, 1) == 0u, "service by a past deadline hands nothing");
    (void)port_telem_service(t, 0);
    check(port_telem_link_drain(port_clock_now_ns() + STEP_WAIT_NS) == PORT_OK, "the link drains");
  }
  const uint64_t published = port_telem_published(t), failures = port_telem_publish_failures(t);
  check(published == TELEM_RECORDS && failures == 0u, "every record published");
  check(port_telem_link_sent() - sent0 == published && port_telem_link_dropped() == dropped0,
        "the link sent what the sink handed it");
  /* The record ring full: the next push is dropped and counted; stop hands
   * the rest to the sink, which fails those the link has no room for. */
  for (uint32_t k = 0; k < 64u; k++) {
    rec_t r = {TELEM_RECORDS + k};
    check(port_telem_push(t, &r), "push up to the ring's capacity");
  }
  rec_t extra = {0xFFFFFFFFu};
  check(!port_telem_push(t, &extra) && port_telem_dropped(t) == 1u, "push into a full ring drops and counts");
  port_telem_stop(t);
  const uint64_t published2 = port_telem_published(t), failures2 = port_telem_publish_failures(t);
  check(published2 + failures2 == TELEM_RECORDS + 64u, "stop hands every record to the sink");
  check(port_telem_link_sent() - sent0 == published2 && port_telem_link_dropped() - dropped0 == failures2,
        "the link counts what it sent and dropped");
  check(port_telem_link_drain(port_clock_now_ns() + STEP_WAIT_NS) == PORT_OK, "the link drains");

  /* The ring full: interrupts masked, nothing drains; frames fit until the
   * next would not, which is dropped whole. */
  static uint8_t fill[FILL_PAYLOAD];
  for (size_t j = 0; j < sizeof fill; j++) {
    fill[j] = (uint8_t)(j ^ 0x5Au);
  }
  uint32_t primask;
  __asm__ volatile("mrs %0, primask\n\tcpsid i" : "=r"(primask)::"memory");
  const uint64_t fsent0 = port_telem_link_sent(), fdrop0 = port_telem_link_dropped();
  port_status_t st = PORT_OK;
  int fitted = 0;
  while (st == PORT_OK && fitted < 100) {
    st = port_telem_send_lcm(FILL_CHANNEL, fill, sizeof fill);
    if (st == PORT_OK) {
      fitted++;
    }
  }
  const size_t room = port_uart_tx_room(port_board_telem_uart());
  __asm__ volatile("msr primask, %0" ::"r"(primask) : "memory");
  const size_t fsize = telem_frame_size(sizeof FILL_CHANNEL - 1u, sizeof fill);
  check(st == PORT_ERR_BUSY && port_telem_link_dropped() == fdrop0 + 1u, "a frame without room is dropped and counted");
  /* Each write may start one byte on an idle UART (the rest waits for the
   * masked interrupt). */
  check(room < fsize && fitted >= 1 && (size_t)fitted * fsize <= PORT_UART_TX_RING + (size_t)fitted,
        "frames fit the transmit ring until the next would not");
  check(port_telem_link_sent() == fsent0 + (uint64_t)fitted, "frames that fit are sent");
  check(port_telem_send_lcm(FILL_CHANNEL, fill, TELEM_FRAME_PAYLOAD_MAX + 1u) == PORT_ERR_ARG, "a payload over the maximum");
  check(port_telem_send_lcm(NULL, fill, 1) == PORT_ERR_ARG, "no channel");
  check(port_telem_link_drain(port_clock_now_ns() + STEP_WAIT_NS) == PORT_OK, "the link drains");
  out_s("uart telem sent ");
  out_u(port_telem_link_sent());
  out_s(" dropped ");
  out_u(port_telem_link_dropped());
  out_s(" published ");
  out_u(published2);
  out_s(" failures ");
  out_u(failures2);
  out_s(" fill ");
  out_u((uint64_t)fitted);
  out_end();
}

/* Polls the stop input until the telemetry UART received `bytes` more (the
 * host's two sockets are not ordered against each other), then a little more. */
static int poll_stop(uint64_t rx0, uint64_t bytes, int64_t wait_ns)
{
  const int64_t end = port_clock_now_ns() + STEP_WAIT_NS;
  int seen = 0;
  while (port_clock_now_ns() < end) {
    seen |= port_stop_requested();
    if (port_uart_counters(port_board_telem_uart()).rx_bytes >= rx0 + bytes) {
      break;
    }
  }
  const int64_t tail = port_clock_now_ns() + wait_ns;
  while (port_clock_now_ns() < tail) {
    seen |= port_stop_requested();
  }
  return seen;
}

static void step_stop(void)
{
  check(port_stop_install() == PORT_OK, "stop install with the link open");
  const uint64_t rx0 = port_uart_counters(port_board_telem_uart()).rx_bytes;
  mark('S');
  const int bad = poll_stop(rx0, STOP_BAD_BYTES, 50 * MS);
  check(bad == 0 && port_stop_count() == 0, "garbage and broken stop frames do not stop");
  mark('G');
  const int good = poll_stop(rx0 + STOP_BAD_BYTES, 13u, 10 * MS);
  check(good == (int)TELEM_FRAME_STOP && port_stop_requested() == (int)TELEM_FRAME_STOP, "a stop frame stops");
  check(port_stop_count() == 1, "one stop request counted");
  out_s("uart stop bad ");
  out_i(bad);
  out_s(" good ");
  out_i(good);
  out_s(" count ");
  out_i(port_stop_count());
  out_end();
}

/* One window of 50 tick waits: the mean period by the port clock, and the
 * ticks the waits reported missed. */
static int64_t tick_window(uint32_t *missed)
{
  (void)port_tick_wait();
  const int64_t t0 = port_clock_now_ns();
  *missed = 0;
  for (int k = 0; k < 50; k++) {
    *missed += port_tick_wait();
  }
  return (port_clock_now_ns() - t0) / (50 + (int64_t)*missed);
}

static void step_tick(void)
{
  check(port_tick_start(0) == PORT_ERR_ARG, "tick period 0");
  check(port_tick_start(1000 * MS) == PORT_ERR_ARG, "tick period over the 24-bit reload");
  check(port_tick_start(2 * MS) == PORT_OK, "tick 2 ms");
  /* 2 ms apart, not 1 or 4 or 20 (a reload from the wrong clock). QEMU runs
   * SysTick's timer in its main loop and folds the ticks it is late for into
   * one, which only ever makes a window's mean longer: every window must be
   * above 1.8 ms, and one of up to five windows (a loaded host's scheduling
   * comes and goes) below 3.5 ms, short of the 4 ms of a reload from half the
   * clock. A wrong reload fails either way. */
  uint32_t missed = 0;
  int64_t best = INT64_MAX, worst = 0;
  int windows = 0;
  while (windows < 5 && best >= 35 * MS / 10) {
    uint32_t m = 0;
    const int64_t per = tick_window(&m);
    best = per < best ? per : best;
    worst = per > worst ? per : worst;
    missed += m;
    windows++;
    check(per > 18 * MS / 10, "ticks never less than 2 ms apart by the port clock");
  }
  check(best < 35 * MS / 10, "ticks 2 ms apart by the port clock");
  /* Late on purpose: 20 ms of spinning is 9 or 10 ticks missed. Folded ticks
   * may make it fewer on a loaded host, even none: never more than 10, and at
   * least one counted in one of up to five tries. */
  uint32_t late = 0;
  for (int k = 0; k < 5 && late == 0u; k++) {
    (void)port_tick_wait();
    const int64_t t1 = port_clock_now_ns();
    while (port_clock_now_ns() < t1 + 20 * MS) {
    }
    late = port_tick_wait();
    check(late <= 10u, "no more ticks missed than elapsed");
  }
  port_tick_stop();
  check(late >= 1u, "ticks missed are counted");
  check(port_tick_wait() == 0u, "no wait with the tick stopped");
  out_s("uart tick windows ");
  out_i(windows);
  out_s(" best_ns ");
  out_i(best);
  out_s(" worst_ns ");
  out_i(worst);
  out_s(" missed ");
  out_u(missed);
  out_s(" late_missed ");
  out_u(late);
  out_end();
}

/* A deep frame the compiler cannot drop, to move the stack's mark. */
static __attribute__((noinline)) uint32_t deep(uint32_t seed)
{
  volatile uint8_t big[6000];
  for (size_t i = 0; i < sizeof big; i += 64u) {
    big[i] = (uint8_t)(seed + i);
  }
  return big[seed % sizeof big];
}

static void step_stack(void)
{
  const size_t before = port_stack_high_water();
  (void)deep(3u);
  const size_t after = port_stack_high_water();
  check(before > 0u && before < 6000u, "the stack mark before the deep frame");
  check(after >= 6000u && after > before && after < 32u * 1024u, "the deep frame moved the mark");
  out_s("uart stack high_water ");
  out_u(before);
  out_s(" after_deep ");
  out_u(after);
  out_end();
}

int main(void)
{
  check(port_board_init() == PORT_OK, "board init");
  check(port_clock_init() == PORT_OK, "clock init");
  check(port_telem_send_lcm(TELEM_CHANNEL, NULL, 0) == PORT_ERR_CLOSED, "telemetry before the link");
  check(port_stop_install() == PORT_ERR_CLOSED, "stop before the link");
  check(port_telem_link_open(BAUD) == PORT_OK, "telemetry link open");
  check(port_telem_link_open(BAUD) == PORT_ERR_BUSY, "telemetry link open twice");
  char why[96];
  port_bus *other = NULL;
  check(port_bus_open(&other, "uart1", BAUD, why, sizeof why) == PORT_ERR_BUSY && other == NULL,
        "the telemetry UART is not a bus");
  check(port_bus_open(&g_bus, "bus", BAUD, why, sizeof why) == PORT_OK && g_bus != NULL, "bus open");
  check(port_bus_open(&other, "uart0", BAUD, why, sizeof why) == PORT_ERR_BUSY, "the bus UART is taken");
  char desc[160];
  port_bus_describe(g_bus, desc, sizeof desc);
  check(!port_bus_latency_warning(g_bus), "no latency warning");
  out_s("uart bus ");
  out_s(desc);
  out_end();
  if (g_bus) {
    mark('R');
    step_echo();
    mark('T');
    step_timeout();
    mark('L');
    step_telem();
    step_stop();
    mark('E');
  }
  step_tick();
  step_stack();
  port_bus_close(g_bus);
  out_s(g_failures == 0 ? "uart ok (0 failures)" : "uart FAILED (");
  if (g_failures != 0) {
    out_i(g_failures);
    out_s(" failures)");
  }
  out_end();
  return g_failures == 0 ? 0 : 1;
}
