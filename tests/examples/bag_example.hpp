// ROS bags of example samples: an Imu message (sensor_msgs, gyro and accel) and a
// MagneticField message on /imu and /mag for each, in chunks. Built after the formats'
// specifications, for the seeds and benchmarks; the tests also read bags that other
// implementations write (tests/protocol/mcap_vectors.js, tests/protocol/rosbag_vectors.py).
#pragma once

#include <string>
#include <vector>

#include "example_stream.hpp"

namespace imucal::examples {

inline constexpr int kBagSamplesPerChunk = 250;

// An MCAP file (a ROS 2 bag, CDR messages), its chunks compressed with `compression` ("",
// "zstd", "lz4"), or its records outside chunks when `chunked` is false.
Bytes mcap_bag(int samples, const std::string& compression, bool chunked = true);

// A ROS 1 bag (v2.0), its chunks compressed with `compression` ("none", "bz2", "lz4").
Bytes rosbag_bag(int samples, const std::string& compression);

// The doubles of the messages after their header: Imu (orientation unknown, covariance -1;
// angular velocity; linear acceleration) and MagneticField (in tesla).
std::vector<double> ros_imu_doubles(const ImuSample& s);
std::vector<double> ros_magnetic_field_doubles(const ImuSample& s);

// Compressed `data` ("zstd", "lz4" frame, "bz2"); anything else leaves it as it is.
Bytes compressed(const Bytes& data, const std::string& compression);

// The example of a bag of `samples` samples: what decoding gives, an IMU and a magnetometer
// sample for each, the values as written (the field through tesla).
ExampleStream bag_example(const char* label, Bytes bag, int samples);

}  // namespace imucal::examples
