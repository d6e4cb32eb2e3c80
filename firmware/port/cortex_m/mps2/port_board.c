/* The MPS2 boards' part of the generic Cortex-M port (jaco/port/cortex_m/
 * board.h): their CMSDK APB UARTs (ARM DDI 0479, 4.5; QEMU's
 * hw/char/cmsdk-apb-uart.c) and the interrupt handlers that hand them to the
 * generic driver. */
#include "jaco/port/cortex_m/board.h"

#include <stdbool.h>
#include <stdint.h>

#include "board.h"
#include "jaco/port/cortex_m/uart.h"

/* CMSDK APB UART registers. */
#define UART_DATA 0x00u
#define UART_STATE 0x04u      /* 0 TX full, 1 RX full, 2 TX overrun, 3 RX overrun (W1C) */
#define UART_CTRL 0x08u       /* 0 TX en, 1 RX en, 2 TX int en, 3 RX int en */
#define UART_INTSTATUS 0x0Cu  /* 0 TX, 1 RX, 2 TX overrun, 3 RX overrun; write 1 to clear */
#define UART_BAUDDIV 0x10u    /* PCLK / rate, at least 16 */
#define STATE_TXFULL (1u << 0)
#define STATE_RXFULL (1u << 1)
#define STATE_RXOVERRUN (1u << 3)
#define CTRL_TXEN (1u << 0)
#define CTRL_RXEN (1u << 1)
#define CTRL_TXIRQ (1u << 2)
#define CTRL_RXIRQ (1u << 3)
#define BAUDDIV_MIN 16u
#define BAUDDIV_MAX 0xFFFFFu

/* NVIC set-enable (ARMv7-M ARM, B3.4). */
#define NVIC_ISER0 (*(volatile uint32_t *)0xE000E100u)

/* CMSDK APB TIMER1, used only to wake QEMU's main loop (below). */
#define TIMER1_CTRL (*(volatile uint32_t *)(PORT_BOARD_TIMER1_BASE + 0x00u))
#define TIMER1_VALUE (*(volatile uint32_t *)(PORT_BOARD_TIMER1_BASE + 0x04u))
#define TIMER1_RELOAD (*(volatile uint32_t *)(PORT_BOARD_TIMER1_BASE + 0x08u))

_Static_assert(PORT_BOARD_UART_COUNT <= PORT_UART_MAX, "the generic driver's table");
_Static_assert(PORT_BOARD_UART_TX_IRQ(PORT_BOARD_UART_COUNT - 1u) < 32u, "the UART interrupts are in ISER0");

static const uint32_t k_uart_base[PORT_BOARD_UART_COUNT] = {PORT_BOARD_UART0_BASE, PORT_BOARD_UART1_BASE};

static volatile uint32_t *reg(unsigned idx, uint32_t off)
{
  return (volatile uint32_t *)(k_uart_base[idx] + off);
}

const char *port_board_name(void)
{
  /* One image per core: the M7 build (double-precision FPU) runs on AN500. */
#if defined(__ARM_FP) && (__ARM_FP & 8)
  return "mps2-an500";
#else
  return "mps2-an386";
#endif
}

uint32_t port_board_core_hz(void) { return PORT_BOARD_PCLK_HZ; }

/* QEMU 7.2's CMSDK UART takes the next received byte from its character
 * backend only when QEMU's main loop runs again, and reading DATA does not
 * make it run: with nothing else due, a byte waits on the socket for ever.
 * (nor does enabling the receiver). Setting TIMER1 one count from expiry
 * re-arms a QEMU timer, which wakes the main loop, which then watches the
 * backend again and hands over the next byte. On the FPGA board TIMER1
 * just counts (its interrupt stays off). */
static void rx_wake(void) { TIMER1_VALUE = 1u; }

/* The FPGA image has no clock or pin set-up: every peripheral runs at reset.
 * TIMER1 free-runs for rx_wake. */
port_status_t port_board_init(void)
{
  TIMER1_RELOAD = 0xFFFFFFFFu;
  TIMER1_VALUE = 0xFFFFFFFFu;
  TIMER1_CTRL = 1u;
  return PORT_OK;
}

unsigned port_board_uart_count(void) { return PORT_BOARD_UART_COUNT; }

unsigned port_board_bus_uart(void) { return PORT_BOARD_BUS_UART; }

unsigned port_board_telem_uart(void) { return PORT_BOARD_TELEM_UART; }

port_status_t port_board_uart_setup(unsigned idx, uint32_t baud_bps)
{
  if (idx >= PORT_BOARD_UART_COUNT || baud_bps == 0u) {
    return PORT_ERR_ARG;
  }
  const uint32_t div = (PORT_BOARD_PCLK_HZ + baud_bps / 2u) / baud_bps;
  if (div < BAUDDIV_MIN || div > BAUDDIV_MAX) {
    return PORT_ERR_BAUD;
  }
  /* Within 2 %: |PCLK/div - baud| * 50 <= baud, in integers. */
  const uint32_t actual = PORT_BOARD_PCLK_HZ / div;
  const uint32_t err = actual > baud_bps ? actual - baud_bps : baud_bps - actual;
  if ((uint64_t)err * 50u > baud_bps) {
    return PORT_ERR_BAUD;
  }
  *reg(idx, UART_CTRL) = 0u;
  *reg(idx, UART_BAUDDIV) = div;
  *reg(idx, UART_STATE) = STATE_RXOVERRUN | (1u << 2);
  *reg(idx, UART_INTSTATUS) = 0xFu;
  if ((*reg(idx, UART_STATE) & STATE_RXFULL) != 0u) {
    (void)*reg(idx, UART_DATA); /* a byte from before the set-up */
  }
  *reg(idx, UART_CTRL) = CTRL_TXEN | CTRL_RXEN | CTRL_RXIRQ;
  NVIC_ISER0 = (1u << PORT_BOARD_UART_RX_IRQ(idx)) | (1u << PORT_BOARD_UART_TX_IRQ(idx));
  rx_wake(); /* the receiver is on: QEMU starts listening at its next pass */
  return PORT_OK;
}

void port_board_uart_tx_irq(unsigned idx, bool on)
{
  /* Read-modify-write: the generic driver calls it from its interrupt or with
   * interrupts masked, never both at once. */
  const uint32_t c = *reg(idx, UART_CTRL);
  *reg(idx, UART_CTRL) = on ? (c | CTRL_TXIRQ) : (c & ~CTRL_TXIRQ);
}

bool port_board_uart_tx_ready(unsigned idx) { return (*reg(idx, UART_STATE) & STATE_TXFULL) == 0u; }

void port_board_uart_put(unsigned idx, uint8_t byte) { *reg(idx, UART_DATA) = byte; }

bool port_board_uart_rx_ready(unsigned idx) { return (*reg(idx, UART_STATE) & STATE_RXFULL) != 0u; }

uint8_t port_board_uart_get(unsigned idx)
{
  const uint8_t b = (uint8_t)(*reg(idx, UART_DATA) & 0xFFu);
  rx_wake();
  return b;
}

bool port_board_uart_irq_ack(unsigned idx)
{
  /* INTSTATUS latches TX (set when the holding register empties with the TX
   * interrupt on) and RX; reading DATA does not clear it, and the interrupt
   * line stays high until it is written. */
  const bool overrun = (*reg(idx, UART_STATE) & STATE_RXOVERRUN) != 0u;
  if (overrun) {
    *reg(idx, UART_STATE) = STATE_RXOVERRUN;
  }
  *reg(idx, UART_INTSTATUS) = 0xFu;
  return overrun;
}

void UART0_RX_IRQHandler(void) { port_uart_irq(0u); }
void UART0_TX_IRQHandler(void) { port_uart_irq(0u); }
void UART1_RX_IRQHandler(void) { port_uart_irq(1u); }
void UART1_TX_IRQHandler(void) { port_uart_irq(1u); }
