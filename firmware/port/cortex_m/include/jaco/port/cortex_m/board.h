/* What a board folder (firmware/port/cortex_m/<board>/) gives the generic
 * Cortex-M port: the UARTs' registers, the core clock and the board's
 * interrupt numbers. Everything else (the UART rings, the bus, telemetry, the
 * stop input, the 500 Hz tick) is written once in cortex_m/src against these
 * calls, so a new board (an STM32F7/H7 with an RS-485 transceiver) is one new
 * folder: these functions, its clock (port_clock.c), start-up code with the
 * vector table, and a linker script (docs/mcu.md, "Porting").
 *
 * UART indices are the board's own (0 = the first UART it wires). Every call
 * takes an index below port_board_uart_count(); the generic driver checks it
 * before it calls. The register calls are used from thread mode and from the
 * UART's interrupt; none of them blocks. */
#ifndef JACO_PORT_CORTEX_M_BOARD_H
#define JACO_PORT_CORTEX_M_BOARD_H

#include <stdbool.h>
#include <stdint.h>

#include "jaco/port/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The board's name, for the start-up log ("mps2-an500"). */
const char *port_board_name(void);

/* Core clock, Hz (SysTick counts it). */
uint32_t port_board_core_hz(void);

/* Board set-up before any other port call: clocks and pins of the UARTs and
 * the timer. Start-up, once; calling it again is harmless. */
port_status_t port_board_init(void);

/* UARTs the board wires (at most PORT_UART_MAX, jaco/port/cortex_m/uart.h). */
unsigned port_board_uart_count(void);

/* Programs UART idx for baud_bps 8N1, receiver and transmitter on, its
 * receive interrupt on, its transmit interrupt off, and enables its
 * interrupts in the NVIC. PORT_ERR_BAUD if the divider cannot reach the rate
 * within 2 %. */
port_status_t port_board_uart_setup(unsigned idx, uint32_t baud_bps);

/* The transmit-ready interrupt of UART idx on or off (on while bytes wait). */
void port_board_uart_tx_irq(unsigned idx, bool on);

/* True when UART idx can take one more byte to send, then put one. */
bool port_board_uart_tx_ready(unsigned idx);
void port_board_uart_put(unsigned idx, uint8_t byte);

/* True when UART idx holds a received byte, then get it. */
bool port_board_uart_rx_ready(unsigned idx);
uint8_t port_board_uart_get(unsigned idx);

/* Clears what the board latches for UART idx in its interrupt (CMSDK: the
 * INTSTATUS bits); returns true if the hardware saw a receive overrun since
 * the last call. Called after every pass of the UART interrupt over the
 * receiver and transmitter; the driver then looks once more at both, for what
 * the clearing may have hidden. */
bool port_board_uart_irq_ack(unsigned idx);

/* Which UART carries the RS-485 bus and which the telemetry (framed LCM out,
 * the stop request in), and the names port_bus_open accepts for the bus. */
unsigned port_board_bus_uart(void);
unsigned port_board_telem_uart(void);

/* The generic driver's interrupt entry: the board's UART handlers (one per
 * UART, or one per direction) call it with their UART's index. */
void port_uart_irq(unsigned idx);

#ifdef __cplusplus
}
#endif
#endif
