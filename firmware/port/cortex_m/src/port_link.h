/* The telemetry link's UART, for the stop input that reads it (private). */
#ifndef JACO_PORT_CORTEX_M_LINK_H
#define JACO_PORT_CORTEX_M_LINK_H

#include <stdbool.h>

/* True once port_telem_link_open succeeded; then *idx is its UART. */
bool port_telem_link_uart(unsigned *idx);

#endif
