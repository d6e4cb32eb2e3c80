/* Names of states and reasons, for logs and telemetry. */
#include "jaco/safety.h"

const char *jc_state_name(jc_state s) {
  switch (s) {
    case JC_STATE_INIT: return "INIT";
    case JC_STATE_DISCOVERY: return "DISCOVERY";
    case JC_STATE_POSITION_HOLD: return "POSITION_HOLD";
    case JC_STATE_TORQUE_ENTRY: return "TORQUE_ENTRY";
    case JC_STATE_RUNNING: return "RUNNING";
    case JC_STATE_STOPPING: return "STOPPING";
    case JC_STATE_SAFE: return "SAFE";
    case JC_STATE_FAULT: return "FAULT";
  }
  return "?";
}

const char *jc_reason_name(jc_reason r) {
  switch (r) {
    case JC_REASON_NONE: return "NONE";
    case JC_REASON_START: return "START";
    case JC_REASON_DISCOVERED: return "DISCOVERED";
    case JC_REASON_POSE_OK: return "POSE_OK";
    case JC_REASON_TORQUE_MODE: return "TORQUE_MODE";
    case JC_REASON_STOP_REQUEST: return "STOP_REQUEST";
    case JC_REASON_STOP_DONE: return "STOP_DONE";
    case JC_REASON_DISCOVERY_TIMEOUT: return "DISCOVERY_TIMEOUT";
    case JC_REASON_POSE_LIMIT: return "POSE_LIMIT";
    case JC_REASON_POSE_MISMATCH: return "POSE_MISMATCH";
    case JC_REASON_GRAVITY_MISMATCH: return "GRAVITY_MISMATCH";
    case JC_REASON_SAFETY_CONFIG_TIMEOUT: return "SAFETY_CONFIG_TIMEOUT";
    case JC_REASON_INACTIVITY_CONFIG_TIMEOUT: return "INACTIVITY_CONFIG_TIMEOUT";
    case JC_REASON_VALIDATION_TIMEOUT: return "VALIDATION_TIMEOUT";
    case JC_REASON_VALIDATION_REFUSED: return "VALIDATION_REFUSED";
    case JC_REASON_SWITCH_TIMEOUT: return "SWITCH_TIMEOUT";
    case JC_REASON_SWITCH_REFUSED: return "SWITCH_REFUSED";
    case JC_REASON_GRAVITY_PHASE_MISS: return "GRAVITY_PHASE_MISS";
    case JC_REASON_GRAVITY_LIMIT: return "GRAVITY_LIMIT";
    case JC_REASON_IMPLAUSIBLE: return "IMPLAUSIBLE";
    case JC_REASON_COMM_LOSS: return "COMM_LOSS";
    case JC_REASON_ACTUATOR_ERROR: return "ACTUATOR_ERROR";
    case JC_REASON_MODE_FALLBACK: return "MODE_FALLBACK";
    case JC_REASON_NONFINITE: return "NONFINITE";
    case JC_REASON_VELOCITY_LIMIT: return "VELOCITY_LIMIT";
    case JC_REASON_POSITION_LIMIT: return "POSITION_LIMIT";
    case JC_REASON_TRACKING_LIMIT: return "TRACKING_LIMIT";
    case JC_REASON_CONTROLLER: return "CONTROLLER";
    case JC_REASON_BUS_IO: return "BUS_IO";
    case JC_REASON_STOP_INCOMPLETE: return "STOP_INCOMPLETE";
    case JC_REASON_TASK_TRACKING_LIMIT: return "TASK_TRACKING_LIMIT";
    case JC_REASON_ENCODE: return "ENCODE";
    case JC_REASON_CONFIG_NACK: return "CONFIG_NACK";
    case JC_REASON_CONFIG_TIMEOUT: return "CONFIG_TIMEOUT";
    case JC_REASON_ACK_MISMATCH: return "ACK_MISMATCH";
    case JC_REASON_SWITCH_STAYED_POSITION: return "SWITCH_STAYED_POSITION";
    case JC_REASON_SWITCH_UNKNOWN_REPLY: return "SWITCH_UNKNOWN_REPLY";
    case JC_REASON_MONITOR_REFUSED: return "MONITOR_REFUSED";
  }
  return "?";
}
