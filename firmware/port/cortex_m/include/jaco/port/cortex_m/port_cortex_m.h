/* Cortex-M port (bare metal, no RTOS): the whole port contract
 * (jaco/port/) for a Cortex-M board. The generic part (src/) is written once
 * against a board folder's registers (jaco/port/cortex_m/board.h); the QEMU
 * MPS2 boards' folder is mps2/ (board constants, UART registers, start-up
 * with the vector table, linker script, the clock's timer).
 *
 *   clock   the board's timer (MPS2: CMSDK TIMER0 free-running at 25 MHz,
 *           40 ns steps, its wrap interrupt TIMER0_IRQHandler extending it to
 *           64-bit ns); port_clock_init starts it. port_clock_sleep_until_ns
 *           spins on the counter. port_clock_now_ns may be called from thread
 *           mode and from any interrupt.
 *   bus     the board's bus UART through the interrupt-driven ring driver
 *           (jaco/port/cortex_m/uart.h): port_bus_open takes the names "bus"
 *           (port_board_bus_uart) and "uartN" (the board's index N); any other
 *           name is PORT_ERR_OPEN with the reason. Reads and writes spin on
 *           the port clock up to their deadlines (WFI could sleep past one);
 *           two handles; latency warning always false.
 *   telem   the contract's ring without a thread: port_telem_service below is
 *           the publisher, run in the main loop's idle time; port_telem_stop
 *           hands what is left to the sink. The sink's way out is the
 *           telemetry link (port_telem_link_open, port_telem_send_lcm).
 *   stop    a TELEM_FRAME_STOP frame arriving on the telemetry UART;
 *           port_stop_install needs the link open (PORT_ERR_CLOSED before).
 *           port_stop_requested reads the bytes waiting (a few steps each)
 *           and returns TELEM_FRAME_STOP (2) once a stop frame came; every
 *           other byte on that line is discarded.
 *   status  port_status_print: text on the semihosting console (newlib's
 *           rdimon stdout, flushed per call); only under a debugger or QEMU
 *           (-semihosting), never on a free-running board. It is the one
 *           service that pulls in the C library's allocator (stdio's buffers).
 * Added for a port without threads: the cooperative telemetry publisher, the
 * telemetry link, a SysTick tick and the stack's high-water mark (below).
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

/* TIMER0's wrap interrupt and the tick's SysTick handler, placed in the
 * vector table by the board's start-up code. */
void TIMER0_IRQHandler(void);
void SysTick_Handler(void);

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
 * maxima, PORT_ERR_CLOSED before port_telem_link_open. Each frame queued
 * takes the link's next sequence number (a dropped one does not), so the
 * bridge's sequence gaps count only what the line lost. Thread mode only (one
 * frame buffer). */
port_status_t port_telem_send_lcm(const char *channel, const uint8_t *msg, size_t n);

/* Opens the telemetry UART (port_board_telem_uart) at baud_bps; the stop
 * input (port_stop_install) reads the same UART. Start-up, once
 * (PORT_ERR_BUSY the second time); PORT_ERR_BAUD as port_board_uart_setup. */
port_status_t port_telem_link_open(uint32_t baud_bps);

/* Frames sent and frames dropped for want of room, since the link opened. */
uint64_t port_telem_link_sent(void);
uint64_t port_telem_link_dropped(void);

/* Blocks until every queued telemetry byte has left the UART or deadline_ns
 * passed (the end of a run, so the bridge sees the last messages). */
port_status_t port_telem_link_drain(int64_t deadline_ns);

/* 500 Hz tick (the realtime clock's pacing): SysTick interrupts every
 * period_ns of the core clock (port_board_core_hz); PORT_ERR_ARG when the
 * period does not fit its 24-bit reload. port_tick_wait blocks (WFI) until
 * the tick after the last one it returned for and gives the ticks missed in
 * between (0 when it was called in time); it returns 0 at once when the tick
 * is not running. */
port_status_t port_tick_start(int64_t period_ns);
uint32_t port_tick_wait(void);
void port_tick_stop(void);

/* The deepest the main stack has been since reset, bytes below _estack (the
 * start-up code paints the stack region, _sstack up to its own frame, with
 * PORT_STACK_PAINT; this finds the lowest word not painted). */
#define PORT_STACK_PAINT 0x5A5A5A5Au
size_t port_stack_high_water(void);

#ifdef __cplusplus
}
#endif
#endif
