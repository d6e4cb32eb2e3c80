/* The generic Cortex-M UART driver: interrupt driven, one fixed receive ring
 * and one fixed transmit ring per UART (no allocation), over a board's
 * registers (jaco/port/cortex_m/board.h). The bus (port_bus_*), telemetry out
 * and the stop input are built on it.
 *
 * Rings are single-producer single-consumer between thread mode and the
 * UART's interrupt: receive filled by the interrupt, read in thread mode;
 * transmit the other way. A byte that finds the receive ring full is dropped
 * and counted (rx_overflow), as is one the hardware lost (hw_overrun). Rings
 * come from a pool of two (the bus and the telemetry): a third open UART is
 * PORT_ERR_BUSY. */
#ifndef JACO_PORT_CORTEX_M_UART_H
#define JACO_PORT_CORTEX_M_UART_H

#include <stddef.h>
#include <stdint.h>

#include "jaco/port/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PORT_UART_MAX 4u
/* Ring sizes, bytes, powers of two. The bus ring holds far more than a
 * cycle's replies (a 0x14 plan with three replies: 360 bytes); telemetry's
 * transmit ring holds about 6 cycles of jaco-fw's messages. */
#define PORT_UART_RX_RING 1024u
#define PORT_UART_TX_RING 4096u

typedef struct {
  uint64_t rx_bytes;
  uint64_t tx_bytes;
  uint64_t rx_overflow;   /* received with the ring full: dropped */
  uint64_t hw_overrun;    /* the hardware lost a byte before the interrupt read it */
} port_uart_counters_t;

/* Sets up UART idx (port_board_uart_setup), with empty rings and counters
 * at 0. PORT_ERR_ARG for an index the board lacks or a rate of 0,
 * PORT_ERR_BUSY when it is open already or no ring is free, else what the
 * board's set-up returns (PORT_ERR_BAUD). Start-up. */
port_status_t port_uart_open(unsigned idx, uint32_t baud_bps);
/* Stops its transmit interrupt and returns its rings to the pool; bytes that
 * still arrive are read by the interrupt and discarded. Its counters stay
 * readable until it is opened again. */
void port_uart_close(unsigned idx);

/* Queues up to n bytes to send, without waiting; returns how many it took
 * (0 on a closed UART). Thread mode, one caller per UART. */
size_t port_uart_write(unsigned idx, const uint8_t *buf, size_t n);
/* Bytes the transmit ring can take now. */
size_t port_uart_tx_room(unsigned idx);
/* True when every queued byte has left the ring. */
int port_uart_tx_idle(unsigned idx);

/* Takes up to cap received bytes, without waiting; returns how many (0 on a
 * closed UART). Thread mode, one caller per UART. */
size_t port_uart_read(unsigned idx, uint8_t *buf, size_t cap);
/* Bytes received and not read yet. */
size_t port_uart_rx_avail(unsigned idx);
/* Discards what was received and not read. */
void port_uart_rx_flush(unsigned idx);

port_uart_counters_t port_uart_counters(unsigned idx);

#ifdef __cplusplus
}
#endif
#endif
