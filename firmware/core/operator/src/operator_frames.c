/* The profile's frames: CRC-8, counter and the signal layouts (jaco/operator.h). */
#include "jaco/operator.h"

#include "jaco/core_math.h"

/* CRC-8 SAE J1850: poly 0x1D, init 0xFF, final xor 0xFF, MSB first (AUTOSAR E2E
 * profile 1's CRC; check value of "123456789" = 0x4B). Bitwise: 8 frames a cycle
 * at most, a table would cost 256 bytes of flash for nothing measurable. */
static uint8_t crc8_step(uint8_t crc, uint8_t byte)
{
  crc = (uint8_t)(crc ^ byte);
  for (int b = 0; b < 8; b++) {
    crc = (uint8_t)((crc & 0x80u) ? ((unsigned)crc << 1) ^ 0x1Du : ((unsigned)crc << 1));
  }
  return crc;
}

uint8_t jc_op_crc8(uint32_t id, const uint8_t *data, size_t n)
{
  uint8_t crc = 0xFFu;
  crc = crc8_step(crc, (uint8_t)(id & 0xFFu));
  crc = crc8_step(crc, (uint8_t)((id >> 8) & 0xFFu));
  for (size_t i = 0; i < n && i < 8u; i++) crc = crc8_step(crc, data[i]);
  return (uint8_t)(crc ^ 0xFFu);
}

void jc_op_seal(jc_can_frame *f, uint8_t counter)
{
  f->len = 8u;
  f->data[6] = counter;
  f->data[7] = jc_op_crc8(f->id, f->data, 7u);
}

static void clear(jc_can_frame *f, uint32_t id, uint8_t len)
{
  f->id = id & 0x7FFu;
  f->len = len;
  for (int i = 0; i < 8; i++) f->data[i] = 0u;
}

static void put_i16(uint8_t *p, int16_t v)
{
  uint16_t u = (uint16_t)v;
  p[0] = (uint8_t)(u & 0xFFu);
  p[1] = (uint8_t)(u >> 8);
}

void jc_op_encode_heartbeat(jc_can_frame *f, uint8_t node, uint8_t nmt_state)
{
  clear(f, JC_OP_ID_HEARTBEAT + node, 1u);
  f->data[0] = nmt_state;
}

void jc_op_encode_pendant_safety(jc_can_frame *f, uint8_t node, const jc_op_pendant_safety *s, uint8_t counter)
{
  clear(f, JC_OP_ID_PDO1 + node, 8u);
  f->data[0] = s->enable;
  f->data[1] = s->estop;
  f->data[2] = (uint8_t)(s->buttons & 0xFFu);
  f->data[3] = (uint8_t)(s->buttons >> 8);
  jc_op_seal(f, counter);
}

static int16_t clamp_axis(int16_t v)
{
  if (v > JC_OP_AXIS_MAX) return JC_OP_AXIS_MAX;
  if (v < -JC_OP_AXIS_MAX) return -JC_OP_AXIS_MAX;
  return v;
}

void jc_op_encode_pendant_axes(jc_can_frame *f, uint8_t node, bool rotation, const int16_t axes[6], uint8_t counter)
{
  clear(f, (rotation ? JC_OP_ID_PDO3 : JC_OP_ID_PDO2) + node, 8u);
  const int16_t *a = rotation ? axes + 3 : axes;
  for (int i = 0; i < 3; i++) put_i16(f->data + 2 * i, clamp_axis(a[i]));
  jc_op_seal(f, counter);
}

void jc_op_encode_ctrl_status(jc_can_frame *f, uint8_t node, const jc_op_ctrl_status *s, uint8_t counter)
{
  clear(f, JC_OP_ID_PDO1 + node, 8u);
  f->data[0] = s->state;
  f->data[1] = s->fault;
  f->data[2] = s->op_state;
  f->data[3] = s->op_reason;
  f->data[4] = s->flags;
  f->data[5] = s->fault_joint;
  jc_op_seal(f, counter);
}

/* x / unit rounded to int16, saturated; NaN as INT16_MIN (a value no joint reports). */
static int16_t scaled(double x, double unit)
{
  if (!jcu_is_finite(x)) return INT16_MIN;
  double v = x / unit;
  if (v >= 32767.0) return INT16_MAX;
  if (v <= -32767.0) return -32767;
  return (int16_t)(v >= 0.0 ? v + 0.5 : v - 0.5);
}

/* A joint position in 0.01 deg wrapped to [-18000, 18000); INT16_MIN if not finite or
 * too large to carry an angle (beyond 2^52 turns a double has no fraction of a turn
 * left, and the turn count would overflow the integer conversion below). */
static int16_t centideg(double q_rad)
{
  double d = q_rad * (180.0 / JC_PI);
  if (!jcu_is_finite(d)) return INT16_MIN;
  /* Positions of a continuous joint can be any number of turns; the frame carries the
   * angle. fmod without libm: the turn count fits a double exactly. */
  double turns = d / 360.0;
  if (turns > 4503599627370496.0 || turns < -4503599627370496.0) return INT16_MIN;
  double k = (double)(int64_t)turns;
  d -= 360.0 * k;
  if (d >= 180.0) d -= 360.0;
  if (d < -180.0) d += 360.0;
  int16_t c = scaled(d, 0.01);
  /* 179.996 deg rounds up to +180.00, which is -180.00 on the circle. */
  return c >= 18000 ? (int16_t)(c - 36000) : c;
}

void jc_op_encode_joints(jc_can_frame out[3], uint8_t node, const double q_rad[6], const double tau_Nm[6])
{
  clear(&out[0], JC_OP_ID_PDO2 + node, 8u);
  clear(&out[1], JC_OP_ID_PDO3 + node, 8u);
  clear(&out[2], JC_OP_ID_PDO4 + node, 8u);
  for (int j = 0; j < 4; j++) put_i16(out[0].data + 2 * j, centideg(q_rad[j]));
  put_i16(out[1].data + 0, centideg(q_rad[4]));
  put_i16(out[1].data + 2, centideg(q_rad[5]));
  put_i16(out[1].data + 4, scaled(tau_Nm[0], 0.01));
  put_i16(out[1].data + 6, scaled(tau_Nm[1], 0.01));
  for (int j = 0; j < 4; j++) put_i16(out[2].data + 2 * j, scaled(tau_Nm[2 + j], 0.01));
}

/* CiA 301 emergency error codes: 0x8130 life guard / heartbeat error, 0x8140 recovered
 * from bus-off (the bus-off itself cannot be sent), 0x8200 protocol error (counter, CRC,
 * frame), 0x8100 communication; the operator's own actions have no standard code and use
 * the device-specific range 0xFF00 + reason. Faults of the arm: 0x1000 generic. A re-arm
 * is no error: it sends CANopen's "error reset" (0x0000), like NONE. */
uint16_t jc_op_emcy_code(jc_reason reason)
{
  switch (reason) {
    case JC_REASON_NONE:
    case JC_REASON_OP_REARMED: return 0x0000u;
    case JC_REASON_OP_HEARTBEAT_TIMEOUT:
    case JC_REASON_OP_SAFETY_TIMEOUT: return 0x8130u;
    case JC_REASON_OP_BUS_OFF: return 0x8140u;
    case JC_REASON_OP_COUNTER:
    case JC_REASON_OP_CRC:
    case JC_REASON_OP_FRAME: return 0x8200u;
    case JC_REASON_OP_PENDANT_STATE: return 0x8100u;
    case JC_REASON_OP_ENABLE_RELEASED:
    case JC_REASON_OP_PANIC:
    case JC_REASON_OP_ESTOP:
    case JC_REASON_OP_NOT_ENABLED: return (uint16_t)(0xFF00u + ((unsigned)reason & 0xFFu));
    default: return 0x1000u;
  }
}

void jc_op_encode_emcy(jc_can_frame *f, uint8_t node, jc_reason reason, uint8_t joint_1based, uint8_t state,
                       uint8_t counter)
{
  clear(f, JC_OP_ID_EMCY + node, 8u);
  uint16_t code = jc_op_emcy_code(reason);
  f->data[0] = (uint8_t)(code & 0xFFu);
  f->data[1] = (uint8_t)(code >> 8);
  uint8_t reg = 0u;
  if (code != 0u) reg |= 0x01u;
  if ((code & 0xFF00u) == 0x8100u || (code & 0xFF00u) == 0x8200u) reg |= 0x10u;
  f->data[2] = reg;
  f->data[3] = (uint8_t)((unsigned)reason & 0xFFu);
  f->data[4] = joint_1based;
  f->data[5] = state;
  jc_op_seal(f, counter);
}
