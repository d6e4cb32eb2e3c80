/* Shared between the runtime sources (not installed). */
#ifndef JACO_RUNTIME_INTERNAL_H
#define JACO_RUNTIME_INTERNAL_H

#include "jaco/core_math.h"
#include "jaco/runtime.h"

#define RT_ALL_JOINTS 0x3Fu
#define RT_NO_JOINT 0xFFu


/* Latches a fault (first reason kept) and starts the stop sequence if any
 * actuator may be in torque mode, else releases. */
void jc_rt_fault(jc_runtime *rt, jc_reason reason, uint8_t joint);
/* Normal transition (logged). */
void jc_rt_goto(jc_runtime *rt, jc_state to, jc_reason reason, uint8_t joint);
/* Reads 0x15 / 0x02 of the joints in mask into rt->state. Returns the first
 * joint whose reply carried NaN/inf, or RT_NO_JOINT. */
uint8_t jc_rt_update_state(jc_runtime *rt, uint8_t mask, uint16_t motion_cmd);
/* Motion words within physical bounds: |v| and the position step since the
 * last sample within 3x the no-load speed (+1 deg), |torque| within 3x peak. */
bool jc_rt_plausible(const jc_runtime *rt, unsigned j, const rs_motion_state_t *ms);
/* Encodes 0x14 with tau_dh_Nm (already limited) to every joint and opens the
 * exchange. */
jc_act_status jc_rt_send_torque(jc_runtime *rt, const double tau_dh_Nm[JC_NJ]);
/* g(q) of the current state into rt->g_last_Nm if q is finite. */
void jc_rt_update_gravity(jc_runtime *rt);
/* Fills a telemetry record from the runtime's current state. */
void jc_rt_fill_record(jc_runtime *rt, jc_cycle_record *r, int64_t t0, int64_t compute_ns, uint8_t replied,
                       uint8_t stale, const double *tau_ctrl, uint32_t flags);
/* Reacts to 0x30 / unsolicited 0x204 seen by the bus master; true if a fault fired. */
bool jc_rt_check_events(jc_runtime *rt);

#endif
