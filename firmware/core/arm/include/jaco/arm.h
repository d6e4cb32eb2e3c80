/*
 * jaco/arm.h - the JACO2 arm's constants, once for the whole project.
 *
 * Core (model, control, safety, actuator, runtime), rs485_proto, hostsim and the tools take
 * these from here; nothing else states them. Plain preprocessor constants, freestanding,
 * usable from C11 and C++ (hostsim), and from the fixed-point model (wrap a value in its
 * scalar constructor where needed). Sources are in docs/arm.md.
 *
 * Joint index 0 = joint 1 (base) .. 5 = joint 6 (wrist). Joints 1-3 carry the K-75+ actuator,
 * joints 4-6 the K-58 (thesis Appendix F).
 */
#ifndef JACO_ARM_H
#define JACO_ARM_H

/* Joints of the arm (actuator addresses 0x10..0x15 on the bus). */
#define JC_NJ 6
/* Joints 0 .. JC_NJ_BIG - 1 are the large K-75+ actuators, the others the K-58. */
#define JC_NJ_BIG 3
/* 1 for a K-75+ joint, 0 for a K-58 joint. */
#define JC_ARM_IS_BIG(j) ((j) < JC_NJ_BIG)

/* Appendix F: peak (software limit) and nominal (continuous) torques, Nm. */
#define JC_ARM_PEAK_TORQUE_BIG_NM 30.5
#define JC_ARM_PEAK_TORQUE_SMALL_NM 6.8
#define JC_ARM_NOMINAL_TORQUE_BIG_NM 12.0
#define JC_ARM_NOMINAL_TORQUE_SMALL_NM 3.6

/* Appendix F: no-load speeds, 12.2 and 20.3 rpm at the output (x 6 = deg/s). */
#define JC_ARM_NO_LOAD_SPEED_BIG_RPM 12.2
#define JC_ARM_NO_LOAD_SPEED_SMALL_RPM 20.3
#define JC_ARM_NO_LOAD_SPEED_BIG_DPS 73.2
#define JC_ARM_NO_LOAD_SPEED_SMALL_DPS 121.8

/* Joint j's (0-based) peak torque, Nm, and no-load speed, deg/s: the size picked once here. */
#define JC_ARM_PEAK_TORQUE_NM(j) (JC_ARM_IS_BIG(j) ? JC_ARM_PEAK_TORQUE_BIG_NM : JC_ARM_PEAK_TORQUE_SMALL_NM)
#define JC_ARM_NO_LOAD_SPEED_DPS(j) (JC_ARM_IS_BIG(j) ? JC_ARM_NO_LOAD_SPEED_BIG_DPS : JC_ARM_NO_LOAD_SPEED_SMALL_DPS)

/* Appendix F: harmonic-drive ratios and output position sensor resolution (counts a turn). */
#define JC_ARM_GEAR_RATIO_BIG 160.0
#define JC_ARM_GEAR_RATIO_SMALL 110.0
#define JC_ARM_COUNTS_PER_TURN_BIG 3686400.0
#define JC_ARM_COUNTS_PER_TURN_SMALL 2534400.0

/* Appendix E/F: the actuators' software position range after start-up, +-27.7 turns. */
#define JC_ARM_TURN_LIMIT 27.7
#define JC_ARM_TURN_LIMIT_DEG (JC_ARM_TURN_LIMIT * 360.0)

/* Table 3.4: q_DH = sign * q_robot + offset (degrees), joint by joint. X(sign, offset_deg)
 * is expanded once per joint, joint 1 first, so a table is written as
 *   #define ROW(s, o) s,
 *   static const double sign[JC_NJ] = {JC_ARM_TABLE_3_4(ROW)};                       */
#define JC_ARM_TABLE_3_4(X) \
  X(-1.0, 0.0)              \
  X(1.0, -90.0)             \
  X(1.0, 90.0)              \
  X(1.0, 0.0)               \
  X(1.0, -180.0)            \
  X(1.0, 90.0)

#endif /* JACO_ARM_H */
