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

/* TIMER0's wrap interrupt, placed in the vector table by mps2/startup.c. */
void TIMER0_IRQHandler(void);

#ifdef __cplusplus
}
#endif
#endif
