/*
 * rs_msg.h - the JACO2 actuator bus message: layout, command IDs, addresses,
 * byte-exact little-endian encode/decode and plausibility validation.
 *
 * Prefix rs_ (protocol). Freestanding C11: no OS, no malloc, no globals.
 *
 * Layout (Kinova's RS485_Message, Kinova.API.CommLayerUbuntu.h, 20 bytes):
 *   offset 0  int16 Command          little-endian
 *   offset 2  uint8 SourceAddress
 *   offset 3  uint8 DestinationAddress
 *   offset 4  16 data bytes, viewed as uint8[16], float32[4], uint32[4] or
 *             int16[8]; every multi-byte view is little-endian.
 *
 * The data bytes are kept in wire order inside rs_msg_t; the typed views are
 * reached through the rs_msg_get_* / rs_msg_set_* accessors, which assemble
 * the values byte by byte (never a struct or pointer cast onto the buffer, so
 * the code is independent of host endianness and alignment).
 */
#ifndef RS485_RS_MSG_H
#define RS485_RS_MSG_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- sizes */
#define RS_MSG_SIZE 20u      /* bytes of one message on the wire */
#define RS_MSG_DATA_SIZE 16u /* data bytes */
#define RS_MSG_WORDS 4u      /* 32-bit words (float32/uint32 views) */
#define RS_MSG_HALFWORDS 8u  /* 16-bit views (int16) */

/* ---------------------------------------------------------------- status */
/* One status enum for the whole library; every call that can fail returns it. */
typedef enum rs_status {
  RS_OK = 0,
  RS_ERR_NULL,          /* a required pointer argument was NULL */
  RS_ERR_ARG,           /* an argument is out of its documented range */
  RS_ERR_BUF_TOO_SMALL, /* output buffer cannot hold the result */
  RS_ERR_CMD_UNKNOWN,   /* command ID not in the rs_cmd table */
  RS_ERR_ADDR_SRC,      /* source address not in the allowed set */
  RS_ERR_ADDR_DST,      /* destination address not in the allowed set */
  RS_ERR_ROUTE,         /* src/dst pair implausible (not host<->actuator) */
  RS_ERR_DIRECTION,     /* command known to flow the other way */
  RS_ERR_CMD_MISMATCH,  /* typed decoder called on another command */
  RS_ERR_CONFIG,        /* configuration struct invalid */
  RS_ERR_FULL,          /* fixed-capacity container is full */
  RS_ERR_PARSE          /* text could not be parsed (text helpers) */
} rs_status_t;

/* Stable name of a status ("RS_OK", "RS_ERR_NULL", ...); never NULL. */
const char *rs_status_name(rs_status_t st);

/* ------------------------------------------------------------- addresses */
/* The allowed address set is explicit (docs/protocol.md, "Addresses and
 * validation"): the host (Kinova API and this controller) is 0x00, the six
 * joints 0x10..0x15 (base to wrist), the three finger actuators 0x16..0x18.
 * Nothing else is plausible. */
#define RS_ADDR_HOST 0x00u
#define RS_ADDR_JOINT_FIRST 0x10u
#define RS_ADDR_JOINT_LAST 0x15u
#define RS_ADDR_FINGER_FIRST 0x16u
#define RS_ADDR_FINGER_LAST 0x18u
/* Counted from the address ranges: the protocol knows its addresses, not the arm
 * (the core checks RS_NUM_JOINTS against the arm's JC_NJ at compile time). */
#define RS_NUM_JOINTS (RS_ADDR_JOINT_LAST - RS_ADDR_JOINT_FIRST + 1u)
#define RS_NUM_FINGERS (RS_ADDR_FINGER_LAST - RS_ADDR_FINGER_FIRST + 1u)

bool rs_addr_is_host(uint8_t addr);
bool rs_addr_is_joint(uint8_t addr);
bool rs_addr_is_finger(uint8_t addr);
/* Joint or finger actuator. */
bool rs_addr_is_actuator(uint8_t addr);
/* Host or actuator: the whole allowed set. */
bool rs_addr_is_valid(uint8_t addr);
/* Joint index 0..5 -> address 0x10..0x15; RS_ERR_ARG for index >= 6. */
rs_status_t rs_joint_addr(unsigned joint_index, uint8_t *addr_out);

/* ----------------------------------------------------------- command IDs */
/* Every command ID in docs/protocol.md (sources there). Names follow the
 * public sources: Kinova's API header for 0x00..0x45, abr_jaco2 for 0x200+. */
typedef enum rs_cmd {
  RS_CMD_SET_ADDRESS = 0x00,
  RS_CMD_GET_ACTUALPOSITION = 0x01,
  RS_CMD_SEND_ACTUALPOSITION = 0x02,
  RS_CMD_STAR_ASSERV = 0x03,
  RS_CMD_STOP_ASSERV = 0x04,
  RS_CMD_FEEDTHROUGH = 0x09,
  RS_CMD_GET_POSITION_COMMAND = 0x10,
  RS_CMD_SEND_POSITION_CURRENT = 0x11,
  RS_CMD_GET_POSITION_COMMAND_ALL_VALUES = 0x14, /* also the position-and-torque command */
  RS_CMD_SEND_ALL_VALUES_1 = 0x15,
  RS_CMD_SEND_ALL_VALUES_2 = 0x16,
  RS_CMD_SEND_ALL_VALUES_3 = 0x17,
  RS_CMD_POSITION_MAX_MIN = 0x21,
  RS_CMD_KP_GAIN = 0x24,
  RS_CMD_KI_KD_GAIN = 0x25,
  RS_CMD_PROGRAM_JOINT_ZERO = 0x26,
  RS_CMD_GET_CODE_VERSION = 0x27,
  RS_CMD_SEND_CODE_VERSION = 0x28,
  RS_CMD_GET_DEVICE_INFO = 0x29,
  RS_CMD_SEND_DEVICE_INFO = 0x2A,
  RS_CMD_GET_TEMPERATURE = 0x2E,
  RS_CMD_SET_TEMPERATURE = 0x2F,
  RS_CMD_REPORT_ERROR = 0x30,
  RS_CMD_CLEAR_FAULT_FLAG = 0x33,
  RS_CMD_NACK = 0x3E,
  RS_CMD_ACK = 0x3F,
  RS_CMD_SET_PID_FILTERS = 0x40,
  RS_CMD_SET_ZERO_TORQUESENSOR = 0x41,
  RS_CMD_SET_GAIN_TORQUESENSOR = 0x42,
  RS_CMD_SET_CONTROL_WITH_ENCODER = 0x43,
  RS_CMD_GET_ENCODER_STATUSSES = 0x44,
  RS_CMD_SET_PID_ADVANCED_PARAMETERS = 0x45,
  RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND = 0x200, /* 0x14 alternative, fewer replies */
  RS_CMD_GET_TORQUE_VALIDATION_REQUEST = 0x201,
  RS_CMD_SEND_TORQUE_VALIDATION = 0x202,
  RS_CMD_SWITCH_CONTROL_MODE_REQUEST = 0x203,
  RS_CMD_SWITCH_CONTROL_MODE_REPLY = 0x204,
  RS_CMD_SEND_TORQUE_CONFIG_SAFETY = 0x208,
  RS_CMD_SEND_TORQUE_CONFIG_FILTERS = 0x209,
  RS_CMD_SEND_TORQUE_CONTROL_LIMITS = 0x212,
  RS_CMD_SEND_TORQUE_CONFIG_FEEDFORWARD_ADVANCED = 0x213,
  RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_1 = 0x214,
  RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_2 = 0x215
} rs_cmd_t;

/* Which way a command flows on the bus. Only directions stated or implied
 * by the sources are enforced; everything else is RS_DIR_EITHER. */
typedef enum rs_dir {
  RS_DIR_EITHER = 0,     /* not established: both accepted */
  RS_DIR_TO_ACTUATOR,    /* host -> actuator (requests, commands, settings) */
  RS_DIR_FROM_ACTUATOR   /* actuator -> host (replies, reports, ACK/NACK) */
} rs_dir_t;

/* One row of the command table. */
typedef struct rs_cmd_info {
  uint16_t id;        /* command ID */
  const char *name;   /* e.g. "SEND_ALL_VALUES_1" (no RS485_MSG_ prefix) */
  rs_dir_t dir;       /* enforced direction */
  const char *source; /* where the ID and its meaning are documented */
} rs_cmd_info_t;

/* Number of rows in the command table. */
size_t rs_cmd_count(void);
/* Row i (0 <= i < rs_cmd_count()), NULL otherwise. Rows are sorted by id. */
const rs_cmd_info_t *rs_cmd_at(size_t i);
/* Row for a command ID, NULL if unknown. */
const rs_cmd_info_t *rs_cmd_find(uint16_t id);
/* Name for a command ID; "UNKNOWN" if not in the table. Never NULL. */
const char *rs_cmd_name(uint16_t id);
/* Reverse lookup by exact name (case-sensitive); RS_ERR_CMD_UNKNOWN if absent. */
rs_status_t rs_cmd_from_name(const char *name, uint16_t *id_out);

/* ------------------------------------------------------------- message */
/* One decoded message. cmd is Kinova's int16 Command carried as its 16-bit
 * pattern: every known ID is positive, so unsigned avoids sign conversions;
 * patterns >= 0x8000 are simply unknown commands. data[] is in wire order. */
typedef struct rs_msg {
  uint16_t cmd;
  uint8_t src;
  uint8_t dst;
  uint8_t data[RS_MSG_DATA_SIZE];
} rs_msg_t;

/* Set header fields and zero the data. */
rs_status_t rs_msg_init(rs_msg_t *msg, uint16_t cmd, uint8_t src, uint8_t dst);

/* Serialise to exactly RS_MSG_SIZE bytes (no validation: bytes as given). */
rs_status_t rs_msg_encode(const rs_msg_t *msg, uint8_t *out, size_t out_len);
/* Parse RS_MSG_SIZE bytes (no validation: use rs_msg_validate). */
rs_status_t rs_msg_decode(const uint8_t *in, size_t in_len, rs_msg_t *msg);

/* Plausibility: known command ID, both addresses in the allowed set, exactly
 * one side is the host, and the command's direction (if established) agrees.
 * Returns RS_OK or the first failing check. Data bytes are not inspected. */
rs_status_t rs_msg_validate(const rs_msg_t *msg);

/* True if both messages are byte-identical (header and all data bytes). */
bool rs_msg_equal(const rs_msg_t *a, const rs_msg_t *b);

/* Typed views of the data, little-endian. word 0..3, half 0..7, byte 0..15;
 * out-of-range index -> RS_ERR_ARG and *out untouched. Floats travel as their
 * IEEE-754 bit pattern (memcpy to/from uint32), so NaN/inf survive intact. */
rs_status_t rs_msg_get_u32(const rs_msg_t *msg, unsigned word, uint32_t *out);
rs_status_t rs_msg_set_u32(rs_msg_t *msg, unsigned word, uint32_t value);
rs_status_t rs_msg_get_f32(const rs_msg_t *msg, unsigned word, float *out);
rs_status_t rs_msg_set_f32(rs_msg_t *msg, unsigned word, float value);
rs_status_t rs_msg_get_i16(const rs_msg_t *msg, unsigned half, int16_t *out);
rs_status_t rs_msg_set_i16(rs_msg_t *msg, unsigned half, int16_t value);

/* Bit-level float helpers (no libm). */
uint32_t rs_f32_to_bits(float value);
float rs_f32_from_bits(uint32_t bits);
/* False for NaN and +-inf (exponent all ones). */
bool rs_f32_is_finite(float value);
/* Bit i set if data word i, read as float32, is NaN or inf (only words whose
 * bit is set in words_mask are checked). */
uint8_t rs_msg_nonfinite_mask(const rs_msg_t *msg, uint8_t words_mask);

#ifdef __cplusplus
}
#endif

#endif /* RS485_RS_MSG_H */
