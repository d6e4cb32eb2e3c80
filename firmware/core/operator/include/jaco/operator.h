/* The operator bus (prefix jc_op_): the profile's frames, and the enable / e-stop
 * state machine that decides whether the arm may be under torque control.
 *
 * Freestanding C11, no allocation, no globals, no OS. The port hands over each
 * received CAN frame with the time it arrived (port clock, ns) and the state of
 * its own CAN controller; the cycle steps the machine once per cycle and reads
 * the permit. Timeouts are measured in the port's clock, not in cycles, so the
 * machine is the same at 100 Hz and 1 kHz.
 *
 * The profile (docs/can-profile.md, tools/operator/jaco_operator.dbc) follows
 * CANopen's conventions: NMT heartbeat on 0x700 + node, process data on
 * 0x180 / 0x280 / 0x380 / 0x480 + node, emergency on 0x080 + node, classic CAN,
 * 11-bit identifiers, little-endian signals. Every safety-relevant frame ends in
 * a counter (byte 6) and a CRC-8 (byte 7) in the manner of AUTOSAR E2E profile 1:
 * CRC-8 SAE J1850 (poly 0x1D, init 0xFF, final xor 0xFF) over the identifier as
 * a 2-byte little-endian data ID, then bytes 0..6. The data ID makes a frame
 * that was valid on another identifier fail its CRC here.
 *
 * These CAN signals are the controller's reaction to the operator's devices,
 * not a safety function: the hardware e-stop and enabling device must cut the
 * actuators' power on their own. */
#ifndef JACO_OPERATOR_H
#define JACO_OPERATOR_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "jaco/safety.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- the profile */

#define JC_OP_ID_EMCY 0x080u       /* + node: emergency (controller -> bus) */
#define JC_OP_ID_PDO1 0x180u       /* + node: pendant safety / controller status */
#define JC_OP_ID_PDO2 0x280u       /* + node: pendant x y z / controller q1..q4 */
#define JC_OP_ID_PDO3 0x380u       /* + node: pendant rx ry rz / controller q5 q6 tau1 tau2 */
#define JC_OP_ID_PDO4 0x480u       /* + node: controller tau3..tau6 */
#define JC_OP_ID_HEARTBEAT 0x700u  /* + node: NMT heartbeat, one state byte */
#define JC_OP_NODE_MAX 0x7Fu       /* CANopen node ids 1..127 */

/* NMT states in a heartbeat (CiA 301). */
#define JC_OP_NMT_BOOT 0x00u
#define JC_OP_NMT_STOPPED 0x04u
#define JC_OP_NMT_OPERATIONAL 0x05u
#define JC_OP_NMT_PRE_OPERATIONAL 0x7Fu

/* Pendant safety frame, byte 0: the three-position enabling device (IEC 60204-1 10.9,
 * IEC 60947-5-8): released (position 1), enabled (middle, position 2), panic (pressed
 * through, position 3). Any other value is an invalid frame. */
typedef enum jc_op_switch {
  JC_OP_SWITCH_RELEASED = 0,
  JC_OP_SWITCH_ENABLED = 1,
  JC_OP_SWITCH_PANIC = 2
} jc_op_switch;

/* Pendant 6-axis input: the space-mouse range of thesis chapter 6 (eq 6.1). */
#define JC_OP_AXIS_MAX 350

/* One classic CAN frame as the core sees it (the port copies its own into this). */
typedef struct jc_can_frame {
  uint32_t id;      /* 11-bit identifier (no flags) */
  uint8_t len;      /* 0..8 */
  uint8_t data[8];
} jc_can_frame;

/* CRC-8 SAE J1850 of the E2E scheme above over id and data[0..n-1] (n <= 8). */
uint8_t jc_op_crc8(uint32_t id, const uint8_t *data, size_t n);

/* Fills bytes 6 (counter) and 7 (CRC over id and bytes 0..6) of an 8-byte frame. */
void jc_op_seal(jc_can_frame *f, uint8_t counter);

/* ---- pendant -> controller (jaco-pendant encodes with these; the tests too) */

typedef struct jc_op_pendant_safety {
  uint8_t enable;     /* jc_op_switch */
  uint8_t estop;      /* 0 released, 1 pressed */
  uint16_t buttons;   /* bit 0: button 1, bit 1: button 2, ... */
} jc_op_pendant_safety;

void jc_op_encode_heartbeat(jc_can_frame *f, uint8_t node, uint8_t nmt_state);
void jc_op_encode_pendant_safety(jc_can_frame *f, uint8_t node, const jc_op_pendant_safety *s,
                                 uint8_t counter);
/* axes[0..2] into PDO2 (rotation = false: x y z) or axes[3..5] into PDO3 (rx ry rz);
 * values are clamped to +-JC_OP_AXIS_MAX. */
void jc_op_encode_pendant_axes(jc_can_frame *f, uint8_t node, bool rotation, const int16_t axes[6],
                               uint8_t counter);

/* ---- controller -> bus */

/* Controller status (PDO1 + controller node). */
typedef struct jc_op_ctrl_status {
  uint8_t state;        /* jc_state */
  uint8_t fault;        /* jc_reason latched (low byte), 0 none */
  uint8_t op_state;     /* jc_op_state */
  uint8_t op_reason;    /* jc_reason of the operator's last stop (low byte), 0 none */
  uint8_t flags;        /* JC_OP_CTRL_* */
  uint8_t fault_joint;  /* 1..6, 0 none */
} jc_op_ctrl_status;
#define JC_OP_CTRL_PERMIT 0x01u        /* the operator permits torque control now */
#define JC_OP_CTRL_TORQUE 0x02u        /* some actuator may be in torque mode */
#define JC_OP_CTRL_ESTOP_LATCHED 0x04u
#define JC_OP_CTRL_BUS_PASSIVE 0x08u   /* the controller's CAN controller is error passive */

void jc_op_encode_ctrl_status(jc_can_frame *f, uint8_t node, const jc_op_ctrl_status *s, uint8_t counter);

/* Joint positions (0.01 deg, wrapped to [-180, 180)) and torques (0.01 Nm, saturated
 * to +-32767) in three frames: PDO2 q1..q4, PDO3 q5 q6 tau1 tau2, PDO4 tau3..tau6 (no
 * counter or CRC: information, not a safety signal). A value that is not finite (or a
 * position beyond 2^52 turns) is sent as INT16_MIN. */
void jc_op_encode_joints(jc_can_frame out[3], uint8_t node, const double q_rad[6], const double tau_Nm[6]);

/* Emergency (0x080 + node): bytes 0-1 CANopen error code (jc_op_emcy_code), byte 2
 * the error register (bit 0 generic, bit 4 communication), byte 3 the reason (low
 * byte), byte 4 the joint (1..6, 0 none), byte 5 jc_state, counter, CRC. reason NONE
 * (and OP_REARMED) gives error code 0x0000, CANopen's "error reset" (sent on re-arm). */
void jc_op_encode_emcy(jc_can_frame *f, uint8_t node, jc_reason reason, uint8_t joint_1based,
                       uint8_t state, uint8_t counter);
uint16_t jc_op_emcy_code(jc_reason reason);

/* ---- the state machine */

typedef enum jc_op_state {
  JC_OP_STATE_OFF = 0,       /* no operator bus configured (never entered by the machine) */
  JC_OP_STATE_WAIT = 1,      /* no live pendant: no heartbeat or safety frame yet, a timeout,
                                a pendant not OPERATIONAL, or the bus off */
  JC_OP_STATE_DISARMED = 2,  /* pendant alive; the switch must be seen released first */
  JC_OP_STATE_ARMED = 3,     /* released seen, e-stop clear: the next "enabled" permits */
  JC_OP_STATE_ENABLED = 4,   /* permit: torque control allowed */
  JC_OP_STATE_LATCHED = 5    /* e-stop seen: stays here until it reads released, then DISARMED */
} jc_op_state;

const char *jc_op_state_name(jc_op_state s);  /* "ENABLED"...; "?" for unknown values */

/* The port's own CAN controller (error frames). */
typedef enum jc_op_bus_state {
  JC_OP_BUS_ACTIVE = 0,
  JC_OP_BUS_WARNING = 1,
  JC_OP_BUS_PASSIVE = 2,
  JC_OP_BUS_OFF = 3
} jc_op_bus_state;

typedef struct jc_op_cfg {
  uint8_t controller_node;        /* 1..127, default 1 */
  uint8_t pendant_node;           /* 1..127, not the controller's, default 0x10 */
  int64_t heartbeat_timeout_ns;   /* pendant heartbeat older than this: OP_HEARTBEAT_TIMEOUT
                                     (default 25 ms: 2.5x the pendant's 10 ms) */
  int64_t safety_timeout_ns;      /* pendant safety frame older than this: OP_SAFETY_TIMEOUT
                                     (default 25 ms) */
  int64_t input_max_age_ns;       /* 6-axis sample older than this reads as zero (default 50 ms) */
  uint8_t max_counter_step;       /* accepted counter increments 1..this (default 1: CAN
                                     retransmits by itself, so a gap is a lost or stale frame) */
} jc_op_cfg;

void jc_op_cfg_default(jc_op_cfg *c);
/* NULL if valid, else the name of the first bad field. */
const char *jc_op_cfg_check(const jc_op_cfg *c);

/* The 6-axis input with its age. */
typedef struct jc_op_input {
  int16_t axes[6];     /* x y z rx ry rz, +-JC_OP_AXIS_MAX; zero when stale or not fresh */
  uint16_t buttons;
  int64_t age_ns;      /* now minus the older of the two axes frames; INT64_MAX: never */
  bool fresh;          /* both axes frames within input_max_age_ns */
} jc_op_input;

/* Counters (cumulative). */
typedef struct jc_op_counters {
  uint32_t frames;          /* frames handed in */
  uint32_t ignored;         /* not the pendant's, not a profile id, or handed in while bus-off */
  uint32_t crc_errors;
  uint32_t counter_errors;
  uint32_t frame_errors;    /* wrong length, invalid value */
  uint32_t timeouts;        /* heartbeat or safety timeouts */
  uint32_t bus_off;         /* entries into bus-off */
  uint32_t stops;           /* times the permit was withdrawn */
} jc_op_counters;

typedef struct jc_operator {
  jc_op_cfg cfg;
  jc_op_state state;
  jc_reason reason;             /* why the permit was last withdrawn (NONE: never) */
  jc_reason pending;            /* withdrawn since the last jc_op_take_stop (NONE: no) */
  int64_t pending_t_ns;         /* when its cause happened: the frame's arrival, the bus
                                   report, or the timeout's deadline (the reaction's start) */
  int64_t latched_t_ns;         /* arrival of the frame that last latched the e-stop */
  jc_op_bus_state bus;
  uint8_t pendant_nmt;          /* last heartbeat state byte */
  uint8_t sw;                   /* last valid jc_op_switch */
  bool estop;                   /* last valid e-stop bit */
  bool have_hb, have_safety;
  int64_t hb_t_ns, safety_t_ns;
  bool have_counter[3];         /* per counted pendant id: PDO1, PDO2, PDO3 */
  uint8_t last_counter[3];
  int64_t axes_t_ns[2];         /* PDO2, PDO3 arrival; have_axes below */
  bool have_axes[2];
  int16_t axes[6];
  uint16_t buttons;
  jc_op_counters counters;
} jc_operator;

/* State WAIT, nothing seen. cfg must have passed jc_op_cfg_check. */
void jc_op_init(jc_operator *op, const jc_op_cfg *cfg);

/* One received frame, t_ns its arrival (port clock). Frames of other ids are counted
 * and ignored. A bad CRC, counter or value withdraws the permit at once. */
void jc_op_frame(jc_operator *op, const jc_can_frame *f, int64_t t_ns);

/* The controller's CAN state changed (the port's error frames). BUS_OFF withdraws the
 * permit (OP_BUS_OFF); frames handed in while it lasts are ignored, and once the state
 * is anything but BUS_OFF the pendant must be heard alive again. */
void jc_op_bus(jc_operator *op, jc_op_bus_state s, int64_t t_ns);

/* Once per cycle after the frames: the timeouts at now_ns. */
void jc_op_update(jc_operator *op, int64_t now_ns);

/* True while ENABLED. */
bool jc_op_permit(const jc_operator *op);

/* The reason the permit was withdrawn since the last call (JC_REASON_NONE: it was not),
 * and clears it: the cycle turns it into the stop. */
jc_reason jc_op_take_stop(jc_operator *op);

/* The 6-axis sample at now_ns (zeros unless fresh). */
void jc_op_input_at(const jc_operator *op, int64_t now_ns, jc_op_input *out);

#ifdef __cplusplus
}
#endif
#endif /* JACO_OPERATOR_H */
