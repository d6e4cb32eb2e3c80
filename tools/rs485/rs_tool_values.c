/* rs_tool_values.c - the physical range of what a message asks of the arm
 * (rs_tool.h, "value checks"): a text line can say f:nan or 1000 Nm as easily
 * as 1.5 Nm, and the actuator would be handed it. */
#include <stdarg.h>
#include <string.h>

#include "jaco/arm.h"
#include "rs_tool.h"

static bool fail(char *err, size_t cap, const char *fmt, ...) {
  if (err != NULL && cap > 0) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, cap, fmt, ap);
    va_end(ap);
  }
  return false;
}

/* Which data words of a command to an actuator hold what (docs/protocol.md). */
enum { W_NONE = 0, W_FLOAT, W_POSITION, W_TORQUE };
typedef struct {
  uint16_t cmd;
  unsigned char kind[RS_MSG_WORDS];
  const char *name[RS_MSG_WORDS];
} field_row_t;

/* 0x14's word 1 is 0 or the reply flag in torque use and the position again in
 * position use: both fit the position check. 0x200's word 1 is raw (an integer
 * torque in abr_jaco2's entry test) and its word 3, like 0x14's, packs Kp, mode
 * and damping: neither is a float. */
static const field_row_t kFields[] = {
    {RS_CMD_GET_POSITION_COMMAND, {W_POSITION, W_POSITION, W_NONE, W_NONE}, {"position_deg", "position_deg", 0, 0}},
    {RS_CMD_GET_POSITION_COMMAND_ALL_VALUES,
     {W_POSITION, W_POSITION, W_TORQUE, W_NONE},
     {"position_deg", "word 1 (position_deg in position use)", "torque_Nm", 0}},
    {RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND, {W_POSITION, W_NONE, W_TORQUE, W_NONE}, {"position_deg", 0, "torque_Nm", 0}},
    {RS_CMD_SEND_TORQUE_CONFIG_SAFETY, {W_FLOAT, W_FLOAT, W_NONE, W_NONE}, {"max_torque_Nm", "safety_factor", 0, 0}},
    {RS_CMD_SEND_TORQUE_CONFIG_FILTERS,
     {W_FLOAT, W_FLOAT, W_FLOAT, W_FLOAT},
     {"velocity_filter", "torque_measured_filter", "torque_error_filter", "control_effort_filter"}},
    {RS_CMD_SEND_TORQUE_CONTROL_LIMITS, {W_FLOAT, W_FLOAT, W_NONE, W_NONE}, {"control_gain_max", "torque_error_rate_Nm", 0, 0}},
    {RS_CMD_SEND_TORQUE_CONFIG_FEEDFORWARD_ADVANCED,
     {W_FLOAT, W_FLOAT, W_FLOAT, W_FLOAT},
     {"velocity_under_gain", "current_voltage_conversion", "static_friction", "max_static_friction"}},
    {RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_1,
     {W_FLOAT, W_FLOAT, W_FLOAT, W_FLOAT},
     {"velocity_limit_filter", "feedforward_filter", "inactivity_time_ms", "error_resend_time_ms"}},
    {RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_2,
     {W_FLOAT, W_FLOAT, W_FLOAT, W_FLOAT},
     {"switch_threshold", "position_limit_distance", "error_deadband", "torque_brake"}},
};

bool rs_tool_check_values(const rs_msg_t *m, const rs_tool_parse_info_t *info, char *err, size_t errcap) {
  const bool command = rs_addr_is_host(m->src) && rs_addr_is_actuator(m->dst); /* else a reply: measurements */
  const field_row_t *row = NULL;
  for (size_t i = 0; command && i < sizeof kFields / sizeof kFields[0]; ++i)
    if (kFields[i].cmd == m->cmd) row = &kFields[i];
  if (info != NULL && info->nonfinite_byte >= 0) {
    const unsigned b = (unsigned)info->nonfinite_byte, w = b / 4u;
    if (row != NULL && b % 4u == 0u && row->kind[w] != W_NONE)
      return fail(err, errcap, "%s (word %u) of %s is '%s': NaN and inf are never sent", row->name[w], w,
                  rs_cmd_name(m->cmd), info->nonfinite_tok);
    return fail(err, errcap, "data byte %u (word %u) is '%s': NaN and inf are never sent", b, w, info->nonfinite_tok);
  }
  if (row == NULL) return true;
  const bool joint = rs_addr_is_joint(m->dst);
  const unsigned j = joint ? (unsigned)(m->dst - RS_ADDR_JOINT_FIRST) : 0u;
  for (unsigned w = 0; w < RS_MSG_WORDS; ++w) {
    if (row->kind[w] == W_NONE) continue;
    float f = 0.0f;
    (void)rs_msg_get_f32(m, w, &f);
    if (!rs_f32_is_finite(f))
      return fail(err, errcap, "%s (word %u) of %s is NaN or inf", row->name[w], w, rs_cmd_name(m->cmd));
    if (!joint) continue; /* the fingers' ranges are not in jaco/arm.h */
    /* Compared as float32, the type on the wire: 6.8f is a little above 6.8 and must pass. */
    const double v = (double)f;
    const float q_lim = (float)JC_ARM_TURN_LIMIT_DEG, tau_lim = (float)JC_ARM_PEAK_TORQUE_NM(j);
    if (row->kind[w] == W_POSITION && (f > q_lim || f < -q_lim))
      return fail(err, errcap, "%s (word %u) = %g deg is outside the actuators' range +-%g deg (+-%g turns, jaco/arm.h)",
                  row->name[w], w, v, JC_ARM_TURN_LIMIT_DEG, JC_ARM_TURN_LIMIT);
    if (row->kind[w] == W_TORQUE && (f > tau_lim || f < -tau_lim))
      return fail(err, errcap, "%s (word %u) = %g Nm is beyond joint %u's peak torque %g Nm (jaco/arm.h)", row->name[w],
                  w, v, j + 1u, JC_ARM_PEAK_TORQUE_NM(j));
  }
  return true;
}
