/* The Netduino Plus 2 (STM32F405RG, Cortex-M4F, single-precision FPU) as QEMU
 * 7.2 models it (-M netduinoplus2): the one place the Cortex-M port names this
 * board. The register map and the interrupt numbers are the chip's (RM0090);
 * the clocks are QEMU's, which models no RCC: SYSCLK is fixed at 168 MHz and
 * the general-purpose timers count at 1 GHz whatever their bus clock. A real
 * F405 run from the same 168 MHz (HSE + PLL, not set up here: QEMU cannot run
 * that code) gives APB1 42 MHz, APB2 84 MHz and the APB1 timers 84 MHz;
 * PORT_BOARD_TIM_HZ and the PLL set-up are what porting to the real board
 * changes (docs/mcu.md, "Porting"). */
#ifndef JACO_PORT_NETDUINOPLUS2_BOARD_H
#define JACO_PORT_NETDUINOPLUS2_BOARD_H

/* Core clock (SysTick's processor clock source), Hz. */
#define PORT_BOARD_CORE_HZ 168000000u
/* The USARTs' kernel clocks: APB2 (USART1, USART6) and APB1 (USART2..UART5).
 * QEMU ignores BRR; these make the divider right on the real chip. */
#define PORT_BOARD_APB2_HZ 84000000u
#define PORT_BOARD_APB1_HZ 42000000u

/* TIM2: 32-bit, the clock's time base, free-running; TIM5: 32-bit, the
 * clock's heartbeat, whose update interrupt reads the clock often enough to
 * see every wrap of TIM2 (port_clock.c says why TIM2's own does not). QEMU's
 * timers tick at 1 GHz (its stm32f2xx_timer "clock-frequency" default, which
 * the F405 SoC keeps), and count from reset whether enabled or not. */
#define PORT_BOARD_TIM2_BASE 0x40000000u
#define PORT_BOARD_TIM5_BASE 0x40000C00u
#define PORT_BOARD_TIM5_IRQ 50u
#define PORT_BOARD_TIM_HZ 1000000000u
/* TIM5's period, ticks: 1 s under QEMU, 11.9 s at the chip's 84 MHz; below
 * one wrap of TIM2 (2^32 ticks) on both. */
#define PORT_BOARD_HEARTBEAT_TICKS 1000000000u

/* The two USARTs wired: board index 0 = USART1 (the bus: APB2, so 3 Mbit/s
 * is an exact divider), 1 = USART2 (telemetry). QEMU maps the n-th -serial
 * option to USART n+1 (serial_hd(0) is USART1), so the bus is the first
 * -serial and telemetry the second. */
#define PORT_BOARD_USART1_BASE 0x40011000u
#define PORT_BOARD_USART1_IRQ 37u
#define PORT_BOARD_USART2_BASE 0x40004400u
#define PORT_BOARD_USART2_IRQ 38u
#define PORT_BOARD_N_UART 2u
#define PORT_BOARD_BUS_UART 0u
#define PORT_BOARD_TELEM_UART 1u

/* RCC and GPIOA (clock enables and the USART pins' alternate function; QEMU
 * leaves both unimplemented and ignores the writes). */
#define PORT_BOARD_RCC_BASE 0x40023800u
#define PORT_BOARD_GPIOA_BASE 0x40020000u

/* External interrupts of the STM32F405 (IRQ 0..81, RM0090 table 61). */
#define PORT_BOARD_N_IRQ 82u

/* TIM5's update interrupt: the clock's heartbeat (port_clock.c). */
void TIM5_IRQHandler(void);
/* The USARTs' interrupts: each hands its board index to port_uart_irq. */
void USART1_IRQHandler(void);
void USART2_IRQHandler(void);

#endif
