/* The ARM MPS2 FPGA boards as QEMU models them (mps2-an386 Cortex-M4,
 * mps2-an500 Cortex-M7): the one place the Cortex-M port names a board.
 * Both clock the core and the APB peripherals from the 25 MHz SYSCLK and
 * share the CMSDK peripheral map below (QEMU's hw/arm/mps2.c). */
#ifndef JACO_PORT_MPS2_BOARD_H
#define JACO_PORT_MPS2_BOARD_H

/* Processor and APB clock, Hz. */
#define PORT_BOARD_PCLK_HZ 25000000u

/* CMSDK APB TIMER0: 32-bit down counter at PCLK, with its interrupt. */
#define PORT_BOARD_TIMER0_BASE 0x40000000u
#define PORT_BOARD_TIMER0_IRQ 8u
/* TIMER1: no interrupt; it wakes QEMU's main loop per received byte
 * (port_board.c). */
#define PORT_BOARD_TIMER1_BASE 0x40001000u

/* CMSDK APB UARTs 0 and 1 (the first two -serial options of QEMU): UART0
 * carries the bus, UART1 the telemetry. Each has its own receive and transmit
 * interrupt (RX = 2 * index, TX = RX + 1); their overrun interrupts share
 * IRQ 12, which the port leaves off (it reads the overrun bits instead). */
#define PORT_BOARD_UART0_BASE 0x40004000u
#define PORT_BOARD_UART1_BASE 0x40005000u
#define PORT_BOARD_UART_COUNT 2u
#define PORT_BOARD_UART_RX_IRQ(i) (2u * (i))
#define PORT_BOARD_UART_TX_IRQ(i) (2u * (i) + 1u)
#define PORT_BOARD_BUS_UART 0u
#define PORT_BOARD_TELEM_UART 1u

/* External interrupts in the vector table (startup.c). */
#define PORT_BOARD_N_IRQ 32u

/* The UART interrupt handlers (port_board.c), placed in the vector table by
 * startup.c: each calls port_uart_irq with its UART's index. */
void UART0_RX_IRQHandler(void);
void UART0_TX_IRQHandler(void);
void UART1_RX_IRQHandler(void);
void UART1_TX_IRQHandler(void);

#endif
