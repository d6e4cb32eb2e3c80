/*
 * rs485.h - umbrella header of the JACO2 actuator protocol library.
 *   rs_msg.h    message layout, command table, addresses, validation
 *   rs_codec.h  typed payload codecs
 *   rs_link.h   raw / framed link framing, CRC-16, streaming decoder
 *   rs_plan.h   bus plan of one cycle and its time budget
 *   rs_text.h   the text format of a message (text line, JSON object)
 * Everything is freestanding C11 with the rs_ prefix; see docs/protocol.md.
 */
#ifndef RS485_RS485_H
#define RS485_RS485_H

#include "rs485/rs_codec.h"
#include "rs485/rs_link.h"
#include "rs485/rs_msg.h"
#include "rs485/rs_plan.h"
#include "rs485/rs_text.h"

#endif /* RS485_RS485_H */
