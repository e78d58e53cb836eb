// sensor_msgs/msg/Imu and sensor_msgs/msg/MagneticField of ROS 2, as CDR (XCDR1) serialises
// them. Source: the message definitions (common_interfaces, sensor_msgs/msg/Imu.msg,
// MagneticField.msg, std_msgs/msg/Header.msg, builtin_interfaces/msg/Time.msg) and the OMG CDR
// rules: a 4-byte encapsulation header (00 01 little-endian, 00 00 big-endian, then 2 option
// bytes), then each primitive aligned to its size, counted from the end of that header.
//
//   Header:  stamp.sec int32, stamp.nanosec uint32, frame_id string (uint32 length with the
//            terminating NUL, the bytes)
//   Imu:     Header; orientation 4 double; orientation_covariance 9 double; angular_velocity
//            3 double [rad/s]; angular_velocity_covariance 9 double; linear_acceleration
//            3 double [m/s^2]; linear_acceleration_covariance 9 double
//   MagneticField: Header; magnetic_field 3 double [T]; magnetic_field_covariance 9 double
//
// By the message's own comment, element 0 of a covariance set to -1 means "this quantity is
// not provided": such a sensor is left out of the sample. A reading that is not finite, or
// beyond any real sensor (ros_imu_cdr.cpp), makes the message malformed. Axes: REP-103
// (x forward, y left, z up, FLU).
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "core/imu_sample.hpp"

namespace imucal::protocol::ros {

struct StampedReading {
  std::int64_t stamp_ns = 0;  // header.stamp; 0 when the publisher left it unset
  ImuSample sample;           // time_ns not set
};

// Empty when the data is too short, not CDR, or the frame_id string runs past the end.
std::optional<StampedReading> parse_imu_cdr(std::span<const std::uint8_t> data);
std::optional<StampedReading> parse_magnetic_field_cdr(std::span<const std::uint8_t> data);

}  // namespace imucal::protocol::ros
