// MCAP: a ROS 2 bag written by @mcap/core with zstd chunks (garbage_bag.hpp).
#include "garbage_bag.hpp"
#include "protocol/mcap_decoder.hpp"

namespace imucal::garbage {

namespace {

void mcap_garbage() {
  bag_garbage_test({"mcap", "node protocol/mcap_vectors.js --compression zstd", 0x89, 0x05},
                   [] { return std::make_unique<p::McapDecoder>(); });
}

const GarbageRegistration kMcapGarbage("mcap", "mcap_skips_noise_before_its_magic_and_invents_nothing_after_it", mcap_garbage);

}  // namespace

}  // namespace imucal::garbage
