/* The STM32F405's part of the generic Cortex-M port (jaco/port/cortex_m/
 * board.h): its USARTs (RM0090 section 30; QEMU's hw/char/stm32f2xx_usart.c)
 * and the interrupt handlers that hand them to the generic driver.
 *
 * What QEMU 7.2 models of a USART: SR's RXNE (one received byte at a time:
 * the next waits in QEMU until DR is read), TXE and TC always set (a write to
 * DR leaves at once), reception only with UE and RE set, no baud timing, no
 * overrun; and an interrupt for RXNE only: 7.2 never raises one for TXE
 * (measured: TXEIE set, TXE set, no interrupt), so port_board_uart_tx_irq
 * sets the interrupt pending itself. The generic driver's handler must send
 * while port_board_uart_tx_ready (not one byte per interrupt): under QEMU
 * that empties its ring in one interrupt. */
#include "jaco/port/cortex_m/board.h"

#include <stdbool.h>
#include <stdint.h>

#include "board.h"
#include "jaco/port/cortex_m/uart.h"

/* USART registers and bits (RM0090 30.6). */
#define USART_SR 0x00u
#define USART_DR 0x04u
#define USART_BRR 0x08u
#define USART_CR1 0x0Cu
#define USART_CR2 0x10u
#define USART_CR3 0x14u
#define SR_ORE (1u << 3)
#define SR_RXNE (1u << 5)
#define SR_TXE (1u << 7)
#define CR1_RE (1u << 2)
#define CR1_TE (1u << 3)
#define CR1_RXNEIE (1u << 5)
#define CR1_TXEIE (1u << 7)
#define CR1_UE (1u << 13)
#define CR1_OVER8 (1u << 15)

/* RCC clock enables (RM0090 7.3.10-14) and GPIOA (8.4). */
#define RCC_AHB1ENR (*(volatile uint32_t *)(PORT_BOARD_RCC_BASE + 0x30u))
#define RCC_APB1ENR (*(volatile uint32_t *)(PORT_BOARD_RCC_BASE + 0x40u))
#define RCC_APB2ENR (*(volatile uint32_t *)(PORT_BOARD_RCC_BASE + 0x44u))
#define RCC_AHB1ENR_GPIOAEN (1u << 0)
#define RCC_APB1ENR_USART2EN (1u << 17)
#define RCC_APB2ENR_USART1EN (1u << 4)
#define GPIOA_MODER (*(volatile uint32_t *)(PORT_BOARD_GPIOA_BASE + 0x00u))
#define GPIOA_OSPEEDR (*(volatile uint32_t *)(PORT_BOARD_GPIOA_BASE + 0x08u))
#define GPIOA_AFRL (*(volatile uint32_t *)(PORT_BOARD_GPIOA_BASE + 0x20u))
#define GPIOA_AFRH (*(volatile uint32_t *)(PORT_BOARD_GPIOA_BASE + 0x24u))
#define GPIO_AF7_USART 7u
/* NVIC set-enable and set-pending, IRQ 32..63 (ARMv7-M ARM, B3.4). */
#define NVIC_ISER1 (*(volatile uint32_t *)0xE000E104u)
#define NVIC_ISPR1 (*(volatile uint32_t *)0xE000E204u)

_Static_assert(PORT_BOARD_N_UART <= PORT_UART_MAX, "the generic driver's table");
_Static_assert(PORT_BOARD_USART1_IRQ >= 32u && PORT_BOARD_USART1_IRQ < 64u && PORT_BOARD_USART2_IRQ >= 32u &&
                   PORT_BOARD_USART2_IRQ < 64u,
               "the USART interrupts are in ISER1");

typedef struct {
  uint32_t base;
  uint32_t kernel_hz; /* the bus clock BRR divides */
  uint32_t irq;
} usart_t;

static const usart_t k_usart[PORT_BOARD_N_UART] = {
    {PORT_BOARD_USART1_BASE, PORT_BOARD_APB2_HZ, PORT_BOARD_USART1_IRQ},
    {PORT_BOARD_USART2_BASE, PORT_BOARD_APB1_HZ, PORT_BOARD_USART2_IRQ},
};

/* An overrun seen in SR, until irq_ack reports it: the chip clears ORE by the
 * same SR-then-DR reads that fetch a byte, so rx_ready must catch it. */
static volatile bool g_overrun[PORT_BOARD_N_UART];

static volatile uint32_t *reg(unsigned idx, uint32_t off)
{
  return (volatile uint32_t *)(k_usart[idx].base + off);
}

const char *port_board_name(void) { return "netduinoplus2"; }

uint32_t port_board_core_hz(void) { return PORT_BOARD_CORE_HZ; }

/* Pin p of GPIOA to alternate function af, high speed (the bus runs at
 * Mbit/s). */
static void gpioa_af(unsigned p, uint32_t af)
{
  GPIOA_MODER = (GPIOA_MODER & ~(3u << (2u * p))) | (2u << (2u * p));
  GPIOA_OSPEEDR |= 3u << (2u * p);
  volatile uint32_t *afr = p < 8u ? &GPIOA_AFRL : &GPIOA_AFRH;
  const unsigned sh = 4u * (p % 8u);
  *afr = (*afr & ~(0xFu << sh)) | (af << sh);
}

/* The clocks of GPIOA, USART1 and USART2, and the USART pins: USART1 TX/RX on
 * PA9/PA10, USART2 on PA2/PA3 (AF7). QEMU models neither RCC nor GPIO and
 * drops these writes; the chip needs them. Nothing here waits on a flag, so
 * the same code runs on both. (The PLL is not set up: see board.h.) */
port_status_t port_board_init(void)
{
  RCC_AHB1ENR |= RCC_AHB1ENR_GPIOAEN;
  RCC_APB2ENR |= RCC_APB2ENR_USART1EN;
  RCC_APB1ENR |= RCC_APB1ENR_USART2EN;
  (void)RCC_APB1ENR; /* two bus cycles before the peripherals see the clock */
  gpioa_af(2u, GPIO_AF7_USART);
  gpioa_af(3u, GPIO_AF7_USART);
  gpioa_af(9u, GPIO_AF7_USART);
  gpioa_af(10u, GPIO_AF7_USART);
  return PORT_OK;
}

unsigned port_board_uart_count(void) { return PORT_BOARD_N_UART; }

unsigned port_board_bus_uart(void) { return PORT_BOARD_BUS_UART; }

unsigned port_board_telem_uart(void) { return PORT_BOARD_TELEM_UART; }

port_status_t port_board_uart_setup(unsigned idx, uint32_t baud_bps)
{
  if (idx >= PORT_BOARD_N_UART || baud_bps == 0u) {
    return PORT_ERR_ARG;
  }
  /* kernel / baud is USARTDIV in 1/16 (16x oversampling: BRR is that number,
   * mantissa and 4-bit fraction) or in 1/8 (8x: 3-bit fraction, for the rates
   * where 16x would need USARTDIV < 1). RM0090 30.3.4. */
  const uint32_t hz = k_usart[idx].kernel_hz;
  const uint32_t div = (hz + baud_bps / 2u) / baud_bps;
  uint32_t brr, over8;
  if (div >= 16u && div <= 0xFFFFu) {
    brr = div;
    over8 = 0u;
  } else if (div >= 8u && div < 16u) {
    brr = ((div >> 3) << 4) | (div & 7u);
    over8 = CR1_OVER8;
  } else {
    return PORT_ERR_BAUD;
  }
  /* Within 2 %: |hz/div - baud| * 50 <= baud, in integers. */
  const uint32_t actual = hz / div;
  const uint32_t err = actual > baud_bps ? actual - baud_bps : baud_bps - actual;
  if ((uint64_t)err * 50u > baud_bps) {
    return PORT_ERR_BAUD;
  }
  *reg(idx, USART_CR1) = 0u;
  *reg(idx, USART_CR2) = 0u; /* 1 stop bit */
  *reg(idx, USART_CR3) = 0u; /* no flow control, no DMA */
  *reg(idx, USART_BRR) = brr;
  /* A byte from before the set-up, and an overrun: SR then DR clears both. */
  (void)*reg(idx, USART_SR);
  (void)*reg(idx, USART_DR);
  *reg(idx, USART_CR1) = CR1_UE | over8 | CR1_TE | CR1_RE | CR1_RXNEIE;
  NVIC_ISER1 = 1u << (k_usart[idx].irq - 32u);
  return PORT_OK;
}

void port_board_uart_tx_irq(unsigned idx, bool on)
{
  /* Read-modify-write: the generic driver calls it from its interrupt or with
   * interrupts masked, never both at once. */
  const uint32_t c = *reg(idx, USART_CR1);
  *reg(idx, USART_CR1) = on ? (c | CR1_TXEIE) : (c & ~CR1_TXEIE);
  if (on) {
    /* The chip raises it for TXE anyway (one more entry, harmless); QEMU 7.2
     * never does. */
    NVIC_ISPR1 = 1u << (k_usart[idx].irq - 32u);
  }
}

bool port_board_uart_tx_ready(unsigned idx) { return (*reg(idx, USART_SR) & SR_TXE) != 0u; }

void port_board_uart_put(unsigned idx, uint8_t byte) { *reg(idx, USART_DR) = byte; }

bool port_board_uart_rx_ready(unsigned idx)
{
  const uint32_t sr = *reg(idx, USART_SR);
  if ((sr & SR_ORE) != 0u) {
    g_overrun[idx] = true;
  }
  return (sr & SR_RXNE) != 0u;
}

uint8_t port_board_uart_get(unsigned idx) { return (uint8_t)(*reg(idx, USART_DR) & 0xFFu); }

bool port_board_uart_irq_ack(unsigned idx)
{
  /* RXNE and TXE clear by reading and writing DR; nothing else is latched but
   * an overrun (ORE), which an SR read then a DR read clears. The driver has
   * emptied DR before it acks, so the DR read loses no byte. */
  if ((*reg(idx, USART_SR) & SR_ORE) != 0u) {
    (void)*reg(idx, USART_DR);
    g_overrun[idx] = true;
  }
  const bool overrun = g_overrun[idx];
  g_overrun[idx] = false;
  return overrun;
}

void USART1_IRQHandler(void) { port_uart_irq(0u); }
void USART2_IRQHandler(void) { port_uart_irq(1u); }
