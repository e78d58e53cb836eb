// ROS 1: a bag written by ROS's rosbag with bz2 chunks (garbage_bag.hpp).
#include "garbage_bag.hpp"
#include "protocol/rosbag_decoder.hpp"

namespace imucal::garbage {

namespace {

void rosbag_garbage() {
  bag_garbage_test({"rosbag", "/usr/bin/python3 protocol/rosbag_vectors.py --compression bz2", '#', 0x02},
                   [] { return std::make_unique<p::RosbagDecoder>(); });
}

const GarbageRegistration kRosbagGarbage("rosbag", "rosbag_skips_noise_before_its_magic_and_invents_nothing_after_it", rosbag_garbage);

}  // namespace

}  // namespace imucal::garbage
