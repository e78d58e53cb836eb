// sensor_msgs Imu and MagneticField as the ROS bags store them. Sources: the message
// definitions (common_msgs for ROS 1, common_interfaces for ROS 2: Imu.msg, MagneticField.msg,
// std_msgs Header.msg, builtin_interfaces Time.msg), the ROS 1 serialization (roscpp: fields
// packed in order, little-endian, no padding) and the OMG CDR rules of ROS 2 (a 4-byte
// encapsulation header, 00 01 little-endian, 00 00 big-endian, then 2 option bytes; then each
// primitive aligned to its size, counted from the end of that header).
//
//   Header:  ROS 2 (CDR): stamp.sec int32, stamp.nanosec uint32, frame_id string (uint32 length
//            with the terminating NUL, the bytes)
//            ROS 1: seq uint32, stamp.secs uint32, stamp.nsecs uint32, frame_id string (uint32
//            length, the bytes)
//   Imu:     Header; orientation 4 double; orientation_covariance 9 double; angular_velocity
//            3 double [rad/s]; angular_velocity_covariance 9 double; linear_acceleration
//            3 double [m/s^2]; linear_acceleration_covariance 9 double
//   MagneticField: Header; magnetic_field 3 double [T]; magnetic_field_covariance 9 double
//
// By the message's own comment, element 0 of a covariance set to -1 means "this quantity is
// not provided": such a sensor is left out of the sample. A reading that is not finite, or
// beyond any real sensor (ros_messages.cpp), makes the message malformed. Axes: REP-103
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

enum class Serialization : std::uint8_t { cdr, ros1 };

// Empty when the data is too short, not CDR (for cdr), or the frame_id string runs past the end.
std::optional<StampedReading> parse_imu(std::span<const std::uint8_t> data, Serialization serialization);
std::optional<StampedReading> parse_magnetic_field(std::span<const std::uint8_t> data,
                                                   Serialization serialization);

}  // namespace imucal::protocol::ros
