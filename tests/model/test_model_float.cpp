// float32 build: every torque within 1e-4 of that joint's peak torque.
#include <gtest/gtest.h>

#include <cstdio>

#include "jaco/model.h"
#include "model_ref.hpp"

#define S f
constexpr double kTorqueFraction = 1e-4;
constexpr double kMassTol = 2e-6;     // kg m^2
constexpr double kPosTol = 5e-6;      // m
constexpr double kRotTol = 5e-6;
constexpr double kJacTol = 5e-6;
constexpr double kQddTol = 5e-2;      // rad/s^2 (cond(M) ~ 1e3 amplifies float rounding)
constexpr double kAngleTol = 1e-6;    // rad
constexpr double kPinvTol = 2e-4;  // |Jv J# - I|
#include "test_model_lowprec.inc"
