/* rs_msg.c - message layout, command table, addresses, validation. */
#include "rs485/rs_msg.h"

#include <string.h>

/* Sources named in the table (docs/protocol.md lists them in full). */
#define SRC_API "Kinova API header (kinova-ros)"
#define SRC_ABR "abr_jaco2 jaco2_rs485.{h,cpp}"

/* Sorted by id (rs_cmd_find relies on it). Directions follow Kinova's naming
 * (GET_ = the actuator gets it, SEND_ = the actuator sends it) where the
 * sources use the message that way; the rest is RS_DIR_EITHER. */
static const rs_cmd_info_t k_cmds[] = {
    {0x00, "SET_ADDRESS", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x01, "GET_ACTUALPOSITION", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x02, "SEND_ACTUALPOSITION", RS_DIR_FROM_ACTUATOR, SRC_API},
    {0x03, "STAR_ASSERV", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x04, "STOP_ASSERV", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x09, "FEEDTHROUGH", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x10, "GET_POSITION_COMMAND", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x11, "SEND_POSITION_CURRENT", RS_DIR_FROM_ACTUATOR, SRC_API},
    {0x14, "GET_POSITION_COMMAND_ALL_VALUES", RS_DIR_TO_ACTUATOR, SRC_API "; torque use: " SRC_ABR},
    {0x15, "SEND_ALL_VALUES_1", RS_DIR_FROM_ACTUATOR, SRC_API},
    {0x16, "SEND_ALL_VALUES_2", RS_DIR_FROM_ACTUATOR, SRC_API},
    {0x17, "SEND_ALL_VALUES_3", RS_DIR_FROM_ACTUATOR, SRC_API},
    {0x21, "POSITION_MAX_MIN", RS_DIR_EITHER, SRC_API},
    {0x24, "KP_GAIN", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x25, "KI_KD_GAIN", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x26, "PROGRAM_JOINT_ZERO", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x27, "GET_CODE_VERSION", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x28, "SEND_CODE_VERSION", RS_DIR_FROM_ACTUATOR, SRC_API},
    {0x29, "GET_DEVICE_INFO", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x2A, "SEND_DEVICE_INFO", RS_DIR_FROM_ACTUATOR, SRC_API},
    {0x2E, "GET_TEMPERATURE", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x2F, "SET_TEMPERATURE", RS_DIR_EITHER, SRC_API},
    {0x30, "REPORT_ERROR", RS_DIR_FROM_ACTUATOR, SRC_API "; error types: " SRC_ABR},
    {0x33, "CLEAR_FAULT_FLAG", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x3E, "NACK", RS_DIR_FROM_ACTUATOR, SRC_API},
    {0x3F, "ACK", RS_DIR_FROM_ACTUATOR, SRC_API},
    {0x40, "SET_PID_FILTERS", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x41, "SET_ZERO_TORQUESENSOR", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x42, "SET_GAIN_TORQUESENSOR", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x43, "SET_CONTROL_WITH_ENCODER", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x44, "GET_ENCODER_STATUSSES", RS_DIR_EITHER, SRC_API},
    {0x45, "SET_PID_ADVANCED_PARAMETERS", RS_DIR_TO_ACTUATOR, SRC_API},
    {0x200, "SEND_POSITION_AND_TORQUE_COMMAND", RS_DIR_TO_ACTUATOR, SRC_ABR},
    {0x201, "GET_TORQUE_VALIDATION_REQUEST", RS_DIR_TO_ACTUATOR, SRC_ABR},
    {0x202, "SEND_TORQUE_VALIDATION", RS_DIR_FROM_ACTUATOR, SRC_ABR},
    {0x203, "SWITCH_CONTROL_MODE_REQUEST", RS_DIR_TO_ACTUATOR, SRC_ABR},
    {0x204, "SWITCH_CONTROL_MODE_REPLY", RS_DIR_FROM_ACTUATOR, SRC_ABR},
    {0x208, "SEND_TORQUE_CONFIG_SAFETY", RS_DIR_TO_ACTUATOR, SRC_ABR},
    {0x209, "SEND_TORQUE_CONFIG_FILTERS", RS_DIR_TO_ACTUATOR, SRC_ABR},
    {0x212, "SEND_TORQUE_CONTROL_LIMITS", RS_DIR_TO_ACTUATOR, SRC_ABR},
    {0x213, "SEND_TORQUE_CONFIG_FEEDFORWARD_ADVANCED", RS_DIR_TO_ACTUATOR, SRC_ABR},
    {0x214, "SEND_TORQUE_CONFIG_CONTROL_PARAM_1", RS_DIR_TO_ACTUATOR, SRC_ABR},
    {0x215, "SEND_TORQUE_CONFIG_CONTROL_PARAM_2", RS_DIR_TO_ACTUATOR, SRC_ABR},
};

#define K_NCMDS (sizeof k_cmds / sizeof k_cmds[0])

const char *rs_status_name(rs_status_t st) {
  switch (st) {
    case RS_OK: return "RS_OK";
    case RS_ERR_NULL: return "RS_ERR_NULL";
    case RS_ERR_ARG: return "RS_ERR_ARG";
    case RS_ERR_BUF_TOO_SMALL: return "RS_ERR_BUF_TOO_SMALL";
    case RS_ERR_CMD_UNKNOWN: return "RS_ERR_CMD_UNKNOWN";
    case RS_ERR_ADDR_SRC: return "RS_ERR_ADDR_SRC";
    case RS_ERR_ADDR_DST: return "RS_ERR_ADDR_DST";
    case RS_ERR_ROUTE: return "RS_ERR_ROUTE";
    case RS_ERR_DIRECTION: return "RS_ERR_DIRECTION";
    case RS_ERR_CMD_MISMATCH: return "RS_ERR_CMD_MISMATCH";
    case RS_ERR_CONFIG: return "RS_ERR_CONFIG";
    case RS_ERR_FULL: return "RS_ERR_FULL";
    case RS_ERR_PARSE: return "RS_ERR_PARSE";
  }
  return "RS_ERR_(invalid)";
}

/* ------------------------------------------------------------ addresses */
bool rs_addr_is_host(uint8_t addr) { return addr == RS_ADDR_HOST; }
bool rs_addr_is_joint(uint8_t addr) {
  return addr >= RS_ADDR_JOINT_FIRST && addr <= RS_ADDR_JOINT_LAST;
}
bool rs_addr_is_finger(uint8_t addr) {
  return addr >= RS_ADDR_FINGER_FIRST && addr <= RS_ADDR_FINGER_LAST;
}
bool rs_addr_is_actuator(uint8_t addr) { return rs_addr_is_joint(addr) || rs_addr_is_finger(addr); }
bool rs_addr_is_valid(uint8_t addr) { return rs_addr_is_host(addr) || rs_addr_is_actuator(addr); }

rs_status_t rs_joint_addr(unsigned joint_index, uint8_t *addr_out) {
  if (addr_out == NULL) return RS_ERR_NULL;
  if (joint_index >= RS_NUM_JOINTS) return RS_ERR_ARG;
  *addr_out = (uint8_t)(RS_ADDR_JOINT_FIRST + joint_index);
  return RS_OK;
}

/* -------------------------------------------------------------- commands */
size_t rs_cmd_count(void) { return K_NCMDS; }

const rs_cmd_info_t *rs_cmd_at(size_t i) { return i < K_NCMDS ? &k_cmds[i] : NULL; }

const rs_cmd_info_t *rs_cmd_find(uint16_t id) {
  /* Binary search: the raw decoder calls this once per candidate byte. */
  size_t lo = 0, hi = K_NCMDS;
  while (lo < hi) {
    size_t mid = lo + (hi - lo) / 2u;
    if (k_cmds[mid].id == id) return &k_cmds[mid];
    if (k_cmds[mid].id < id) {
      lo = mid + 1u;
    } else {
      hi = mid;
    }
  }
  return NULL;
}

const char *rs_cmd_name(uint16_t id) {
  const rs_cmd_info_t *c = rs_cmd_find(id);
  return c != NULL ? c->name : "UNKNOWN";
}

rs_status_t rs_cmd_from_name(const char *name, uint16_t *id_out) {
  if (name == NULL || id_out == NULL) return RS_ERR_NULL;
  for (size_t i = 0; i < K_NCMDS; ++i) {
    if (strcmp(k_cmds[i].name, name) == 0) {
      *id_out = k_cmds[i].id;
      return RS_OK;
    }
  }
  return RS_ERR_CMD_UNKNOWN;
}

/* --------------------------------------------------------------- message */
rs_status_t rs_msg_init(rs_msg_t *msg, uint16_t cmd, uint8_t src, uint8_t dst) {
  if (msg == NULL) return RS_ERR_NULL;
  msg->cmd = cmd;
  msg->src = src;
  msg->dst = dst;
  memset(msg->data, 0, sizeof msg->data);
  return RS_OK;
}

rs_status_t rs_msg_encode(const rs_msg_t *msg, uint8_t *out, size_t out_len) {
  if (msg == NULL || out == NULL) return RS_ERR_NULL;
  if (out_len < RS_MSG_SIZE) return RS_ERR_BUF_TOO_SMALL;
  out[0] = (uint8_t)(msg->cmd & 0xFFu);
  out[1] = (uint8_t)(msg->cmd >> 8);
  out[2] = msg->src;
  out[3] = msg->dst;
  memcpy(&out[4], msg->data, RS_MSG_DATA_SIZE);
  return RS_OK;
}

rs_status_t rs_msg_decode(const uint8_t *in, size_t in_len, rs_msg_t *msg) {
  if (msg == NULL || in == NULL) return RS_ERR_NULL;
  if (in_len < RS_MSG_SIZE) return RS_ERR_BUF_TOO_SMALL;
  msg->cmd = (uint16_t)((unsigned)in[0] | ((unsigned)in[1] << 8));
  msg->src = in[2];
  msg->dst = in[3];
  memcpy(msg->data, &in[4], RS_MSG_DATA_SIZE);
  return RS_OK;
}

rs_status_t rs_msg_validate(const rs_msg_t *msg) {
  if (msg == NULL) return RS_ERR_NULL;
  const rs_cmd_info_t *c = rs_cmd_find(msg->cmd);
  if (c == NULL) return RS_ERR_CMD_UNKNOWN;
  if (!rs_addr_is_valid(msg->src)) return RS_ERR_ADDR_SRC;
  if (!rs_addr_is_valid(msg->dst)) return RS_ERR_ADDR_DST;
  /* Exactly one end is the host: actuators do not talk to each other, and
   * the host does not talk to itself (no such traffic is known). */
  const bool src_host = rs_addr_is_host(msg->src);
  const bool dst_host = rs_addr_is_host(msg->dst);
  if (src_host == dst_host) return RS_ERR_ROUTE;
  if (c->dir == RS_DIR_TO_ACTUATOR && !src_host) return RS_ERR_DIRECTION;
  if (c->dir == RS_DIR_FROM_ACTUATOR && !dst_host) return RS_ERR_DIRECTION;
  return RS_OK;
}

bool rs_msg_equal(const rs_msg_t *a, const rs_msg_t *b) {
  if (a == NULL || b == NULL) return false;
  return a->cmd == b->cmd && a->src == b->src && a->dst == b->dst &&
         memcmp(a->data, b->data, RS_MSG_DATA_SIZE) == 0;
}

/* ----------------------------------------------------------- typed views */
rs_status_t rs_msg_get_u32(const rs_msg_t *msg, unsigned word, uint32_t *out) {
  if (msg == NULL || out == NULL) return RS_ERR_NULL;
  if (word >= RS_MSG_WORDS) return RS_ERR_ARG;
  const uint8_t *p = &msg->data[4u * word];
  *out = (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
  return RS_OK;
}

rs_status_t rs_msg_set_u32(rs_msg_t *msg, unsigned word, uint32_t value) {
  if (msg == NULL) return RS_ERR_NULL;
  if (word >= RS_MSG_WORDS) return RS_ERR_ARG;
  uint8_t *p = &msg->data[4u * word];
  p[0] = (uint8_t)(value & 0xFFu);
  p[1] = (uint8_t)((value >> 8) & 0xFFu);
  p[2] = (uint8_t)((value >> 16) & 0xFFu);
  p[3] = (uint8_t)((value >> 24) & 0xFFu);
  return RS_OK;
}

uint32_t rs_f32_to_bits(float value) {
  uint32_t bits;
  memcpy(&bits, &value, sizeof bits);
  return bits;
}

float rs_f32_from_bits(uint32_t bits) {
  float value;
  memcpy(&value, &bits, sizeof value);
  return value;
}

bool rs_f32_is_finite(float value) {
  return (rs_f32_to_bits(value) & 0x7F800000u) != 0x7F800000u;
}

rs_status_t rs_msg_get_f32(const rs_msg_t *msg, unsigned word, float *out) {
  if (out == NULL) return RS_ERR_NULL;
  uint32_t bits = 0;
  rs_status_t st = rs_msg_get_u32(msg, word, &bits);
  if (st != RS_OK) return st;
  *out = rs_f32_from_bits(bits);
  return RS_OK;
}

rs_status_t rs_msg_set_f32(rs_msg_t *msg, unsigned word, float value) {
  return rs_msg_set_u32(msg, word, rs_f32_to_bits(value));
}

rs_status_t rs_msg_get_i16(const rs_msg_t *msg, unsigned half, int16_t *out) {
  if (msg == NULL || out == NULL) return RS_ERR_NULL;
  if (half >= RS_MSG_HALFWORDS) return RS_ERR_ARG;
  const uint8_t *p = &msg->data[2u * half];
  const uint16_t u = (uint16_t)((unsigned)p[0] | ((unsigned)p[1] << 8));
  /* Two's complement reinterpretation without implementation-defined casts. */
  int16_t v;
  memcpy(&v, &u, sizeof v);
  *out = v;
  return RS_OK;
}

rs_status_t rs_msg_set_i16(rs_msg_t *msg, unsigned half, int16_t value) {
  if (msg == NULL) return RS_ERR_NULL;
  if (half >= RS_MSG_HALFWORDS) return RS_ERR_ARG;
  uint16_t u;
  memcpy(&u, &value, sizeof u);
  uint8_t *p = &msg->data[2u * half];
  p[0] = (uint8_t)(u & 0xFFu);
  p[1] = (uint8_t)(u >> 8);
  return RS_OK;
}

uint8_t rs_msg_nonfinite_mask(const rs_msg_t *msg, uint8_t words_mask) {
  uint8_t mask = 0;
  if (msg == NULL) return 0;
  for (unsigned w = 0; w < RS_MSG_WORDS; ++w) {
    if ((words_mask & (1u << w)) == 0u) continue;
    uint32_t bits = 0;
    (void)rs_msg_get_u32(msg, w, &bits);
    if ((bits & 0x7F800000u) == 0x7F800000u) mask = (uint8_t)(mask | (1u << w));
  }
  return mask;
}
