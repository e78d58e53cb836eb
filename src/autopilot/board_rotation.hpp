// The board rotations of PX4's SENS_BOARD_ROT / CAL_*_ROT and ArduPilot's AHRS_ORIENTATION:
// the enumeration both share for values 0 to 40 (MAV_SENSOR_ORIENTATION; PX4's
// src/lib/conversion/rotation.h, ArduPilot's libraries/AP_Math/rotations.h), each a roll,
// pitch and yaw in degrees applied as R = Rz(yaw)·Ry(pitch)·Rx(roll), so that a vector in the
// sensor's axes becomes R·v in the body's.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "autopilot/calibration_parameters.hpp"

namespace imucal::autopilot {

// R for a rotation value; empty for a value outside 0..40 (ArduPilot's 41..43 and custom
// rotations, PX4's beyond 40).
std::optional<Eigen::Matrix3d> board_rotation(Autopilot autopilot, int value);

// Rz(yaw)·Ry(pitch)·Rx(roll), angles in degrees (PX4's level trims SENS_BOARD_X/Y/Z_OFF are a
// roll, pitch and yaw).
Eigen::Matrix3d euler_rotation_deg(double roll_deg, double pitch_deg, double yaw_deg);

}  // namespace imucal::autopilot
