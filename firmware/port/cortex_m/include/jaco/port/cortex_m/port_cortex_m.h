/* Cortex-M port (bare metal, no RTOS): what it implements of the port
 * contract (jaco/port/), for the QEMU MPS2 boards (mps2/: board constants,
 * start-up, linker script, the clock's timer).
 *
 * Implemented:
 *   clock   the board's CMSDK TIMER0 free-running at 25 MHz (40 ns steps), its
 *           wrap interrupt (TIMER0_IRQHandler, defined by the port, once per
 *           172 s) extending it to 64-bit ns; port_clock_init starts it.
 *           port_clock_sleep_until_ns spins on the counter (no scheduler to
 *           give the time to). port_clock_now_ns may be called from thread
 *           mode and from any interrupt.
 *   status  port_status_print: text on the semihosting console (newlib's
 *           rdimon stdout, flushed per call); only under a debugger or QEMU
 *           (-semihosting), never on a free-running board.
 * Not implemented yet: each call returns PORT_ERR_NOT_SUPPORTED (or the
 * neutral value named below) and does nothing else:
 *   bus     port_bus_open -> NOT_SUPPORTED (no UART driver yet); the other
 *           port_bus_ calls get no handle and return PORT_ERR_ARG, as on
 *           every port for a bus that is not open.
 *   telem   port_telem_start -> NOT_SUPPORTED (no link to send it on);
 *           push returns false, the counters read 0.
 *   stop    port_stop_install -> NOT_SUPPORTED (no stop input wired);
 *           port_stop_requested and port_stop_count read 0.
 */
#ifndef JACO_PORT_CORTEX_M_H
#define JACO_PORT_CORTEX_M_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stddef.h>
#include <stdint.h>

#include "jaco/port/status.h"
#include "jaco/port/telem.h"

/* TIMER0's wrap interrupt, placed in the vector table by mps2/startup.c. */
void TIMER0_IRQHandler(void);

/* ---- Services a port without threads adds to the contract ---- */

/* Telemetry's publisher, cooperative: there is no thread to run it, so the
 * main loop calls this in the cycle's idle time (after a cycle's commands are
 * written, before the next slot). It hands the records waiting in t's ring to
 * the sink, oldest first, one at a time while port_clock_now_ns() < until_ns
 * (until_ns <= 0: all of them), and returns how many it handed over. Thread
 * mode only. */
size_t port_telem_service(port_telem *t, int64_t until_ns);

/* The sink's way out: frames one LCM message (jaco/port/telem_frame.h) into
 * the telemetry UART's transmit ring, which its interrupt drains. Never
 * waits: PORT_ERR_BUSY (and one more dropped frame) when the ring has no room
 * for the whole frame, PORT_ERR_ARG for a channel or message over the frame's
 * maxima, PORT_ERR_CLOSED before port_telem_link_open. */
port_status_t port_telem_send_lcm(const char *channel, const uint8_t *msg, size_t n);

/* Opens the telemetry UART (port_board_telem_uart) at baud_bps; the stop
 * input (port_stop_install) reads the same UART. Start-up. */
port_status_t port_telem_link_open(uint32_t baud_bps);

/* Frames sent and frames dropped for want of room, since the link opened. */
uint64_t port_telem_link_sent(void);
uint64_t port_telem_link_dropped(void);

/* Blocks until every queued telemetry byte has left the UART or deadline_ns
 * passed (the end of a run, so the bridge sees the last messages). */
port_status_t port_telem_link_drain(int64_t deadline_ns);

/* 500 Hz tick (the realtime clock's pacing): SysTick interrupts every
 * period_ns of the core clock; port_tick_wait blocks (WFI) until the tick
 * after the last one it returned for and gives the ticks missed in between. */
port_status_t port_tick_start(int64_t period_ns);
uint32_t port_tick_wait(void);
void port_tick_stop(void);

/* The deepest the main stack has been since reset, bytes (the start-up code
 * paints the stack; this finds the first word not painted). */
size_t port_stack_high_water(void);

#ifdef __cplusplus
}
#endif
#endif
