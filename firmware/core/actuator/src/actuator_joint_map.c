/* Joint map: actuator degrees / Nm <-> DH radians / Nm (see jaco/actuator.h). */
#include <string.h>

#include "jaco/actuator.h"
#include "jaco/core_math.h"

/* The bus's joint addresses (rs485_proto) and the arm's joints are the same six. */
_Static_assert(JC_NJ == RS_NUM_JOINTS, "one actuator address per joint");

const char *jc_act_status_name(jc_act_status s) {
  switch (s) {
    case JC_ACT_OK: return "OK";
    case JC_ACT_ERR_NULL: return "ERR_NULL";
    case JC_ACT_ERR_CONFIG: return "ERR_CONFIG";
    case JC_ACT_ERR_ENCODE: return "ERR_ENCODE";
    case JC_ACT_ERR_IO: return "ERR_IO";
    case JC_ACT_ERR_STATE: return "ERR_STATE";
  }
  return "?";
}

void jc_joint_map_cfg_default(jc_joint_map_cfg *cfg) {
  for (unsigned j = 0; j < JC_NJ; ++j) {
    cfg->sign[j] = 1;
    cfg->zero_offset_deg[j] = 0.0;
    cfg->torque_meas_sign[j] = 1;
  }
}

jc_act_status jc_joint_map_init(jc_joint_map *jm, const jc_joint_map_cfg *cfg,
                                jc_model_data_t *d) {
  if (jm == NULL || cfg == NULL || d == NULL) return JC_ACT_ERR_NULL;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if ((cfg->sign[j] != 1 && cfg->sign[j] != -1) ||
        (cfg->torque_meas_sign[j] != 1 && cfg->torque_meas_sign[j] != -1) ||
        !jcu_is_finite(cfg->zero_offset_deg[j]) || cfg->zero_offset_deg[j] > 3600.0 ||
        cfg->zero_offset_deg[j] < -3600.0)
      return JC_ACT_ERR_CONFIG;
  }
  /* Table 3.4 is affine per joint: q_dh = sigma * robot + c. Read sigma and c
   * off the model's own conversion (its output is wrapped; differences of
   * 10 deg are unambiguous). */
  static const double zero[JC_NJ] = {0, 0, 0, 0, 0, 0};
  static const double ten[JC_NJ] = {10, 10, 10, 10, 10, 10};
  double q0[JC_NJ], q10[JC_NJ];
  jc_model_robot_deg_to_dh_rad(d, zero, q0);
  jc_model_robot_deg_to_dh_rad(d, ten, q10);
  for (unsigned j = 0; j < JC_NJ; ++j) {
    double sigma = jcu_wrap_pi(q10[j] - q0[j]) > 0.0 ? 1.0 : -1.0;
    double s = (double)cfg->sign[j] * sigma;
    jm->pos_scale_rad_per_deg[j] = s * JC_DEG2RAD;
    jm->pos_offset_rad[j] = q0[j] + sigma * cfg->zero_offset_deg[j] * JC_DEG2RAD;
    jm->tau_cmd_scale[j] = s;
    jm->tau_meas_scale[j] = s * (double)cfg->torque_meas_sign[j];
    jm->sigma[j] = sigma;
    jm->robot0_rad[j] = q0[j];
  }
  return JC_ACT_OK;
}

double jc_joint_map_q_rad(const jc_joint_map *jm, unsigned j, double actuator_deg) {
  return jm->pos_scale_rad_per_deg[j] * actuator_deg + jm->pos_offset_rad[j];
}

double jc_joint_map_actuator_deg(const jc_joint_map *jm, unsigned j, double q_rad) {
  return (q_rad - jm->pos_offset_rad[j]) / jm->pos_scale_rad_per_deg[j];
}

double jc_joint_map_qd_rad_s(const jc_joint_map *jm, unsigned j, double actuator_deg_s) {
  return jm->pos_scale_rad_per_deg[j] * actuator_deg_s;
}

double jc_joint_map_tau_meas_Nm(const jc_joint_map *jm, unsigned j, double actuator_Nm) {
  return jm->tau_meas_scale[j] * actuator_Nm;
}

double jc_joint_map_tau_cmd_actuator_Nm(const jc_joint_map *jm, unsigned j, double tau_dh_Nm) {
  return jm->tau_cmd_scale[j] * tau_dh_Nm;
}

double jc_joint_map_robot_deg_to_q_rad(const jc_joint_map *jm, unsigned j, double robot_deg) {
  return jm->sigma[j] * robot_deg * JC_DEG2RAD + jm->robot0_rad[j];
}
