/* The RUN stage: the controller and the final limit check. */
#include <string.h>

#include "runtime_internal.h"

/* Flange pose error of the measured q against the task reference: one FK
 * (the model's own trigonometry, no libm) and the angle of R_d^T R from the
 * model's angle-axis error (eq 4.5-4.6; its theta is the raw angle, before the
 * dead band and the clamp near pi). A non-finite q gives a non-finite error,
 * which the limit function faults on. */
static void task_tracking_error(jc_runtime *rt, jc_task_track *tt) {
  double T[16], R[9];
  jc_model_fk(&rt->model, &rt->mdata, rt->est.state.q_rad, T);
  for (unsigned r = 0; r < 3u; ++r) {
    for (unsigned c = 0; c < 3u; ++c) R[3u * r + c] = T[4u * r + c];
    tt->pos_err_m[r] = rt->ctl.ref.x_m[r] - T[4u * r + 3u];
  }
  double axis[3];
  double theta = 0.0;
  jc_model_angle_axis_error(&rt->mdata, R, rt->ctl.ref.R_base_ee, axis, &theta);
  tt->rot_err_rad = theta;
}

/* Stage 3 in RUN: trajectory, controller, entry blend, the final limit check
 * (joint or flange tracking). A fault here starts the stop, whose ramp then
 * computes this cycle's command instead. */
void jc_rt_run(jc_runtime *rt, jc_rt_cycle_io *io) {
  double *tau_ctrl = io->tau_ctrl_Nm;
  jc_limit_out *lim = &io->lim;
  const double t_s = (double)(rt->seq.cycle - rt->seq.run_cycle0) * (double)rt->cfg.period_ns * 1e-9;
  jc_ctrl_model cm = {&rt->model, &rt->mdata};
  if (rt->ctl.teleop_on) {
    jc_tp_step(&rt->ctl.tp, &cm, rt->ctl.tp_in_valid ? &rt->ctl.tp_in : NULL, io->t0_ns,
               (double)rt->cfg.period_ns * 1e-9, &rt->ctl.ref);
  } else {
    jc_trajectory_eval(&rt->ctl.traj, t_s, &rt->ctl.ref);
  }
  /* The fixed build clamps a result that leaves its Q range: finite, in range, and wrong, so
   * no finiteness or limit check would see it. The count moving over the controller is a
   * fault of its own (the stop's ramp then replaces this cycle's torque). */
  const uint32_t sat0 = jc_model_saturations(&rt->mdata);
  jc_ctrl_status cs = jc_controller_step(&rt->ctl.ctrl, &cm, &rt->est.state, &rt->ctl.ref, tau_ctrl);
  const bool saturated = jc_model_saturations(&rt->mdata) != sat0;
  /* Entry blend: the torque the arm entered torque mode with, minus g(q), fades out. */
  const double blend = (double)rt->cfg.entry_blend_ns;
  const double fade = blend > 0.0 ? 1.0 - t_s * 1e9 / blend : 0.0;
  if (fade > 0.0)
    for (unsigned j = 0; j < JC_NJ; ++j) tau_ctrl[j] += fade * rt->ctl.entry_offset_Nm[j];
  /* One missing reply: that joint keeps its last command (its state is stale). */
  for (unsigned j = 0; j < JC_NJ; ++j)
    if ((io->stale & (1u << j)) != 0u) tau_ctrl[j] = rt->ctl.tau_cmd_Nm[j];
  if (saturated) {
    jc_rt_fault(rt, JC_REASON_MODEL_RANGE, RT_NO_JOINT);
  } else if (cs != JC_CTRL_OK && cs != JC_CTRL_ERR_NONFINITE) {
    jc_rt_fault(rt, JC_REASON_CONTROLLER, RT_NO_JOINT);
  }
  /* Tracking: a task trajectory's q_ref is only the IK interpolation of its
   * path, and a task law may legitimately leave it (a wrist joint a full turn
   * away in the same pose), so those are checked on the flange pose; joint
   * trajectories keep the per-joint check. */
  if (rt->ctl.ref.task_valid) {
    task_tracking_error(rt, &rt->ctl.task_track);
    rt->ctl.task_track_valid = true;
    jc_limits_apply_task(&rt->cfg.limits, tau_ctrl, rt->ctl.tau_cmd_Nm, rt->est.state.q_rad, rt->est.state.qd_rad_s,
                         NULL, &rt->ctl.task_track, true, lim);
  } else {
    jc_limits_apply(&rt->cfg.limits, tau_ctrl, rt->ctl.tau_cmd_Nm, rt->est.state.q_rad, rt->est.state.qd_rad_s,
                    rt->ctl.ref.q_rad, true, lim);
  }
  if (lim->fault != JC_REASON_NONE) jc_rt_fault(rt, lim->fault, lim->fault_joint);
  if (rt->seq.phase == JC_PHASE_RUN) memcpy(rt->ctl.tau_cmd_Nm, lim->tau_cmd_Nm, sizeof(rt->ctl.tau_cmd_Nm));
}
