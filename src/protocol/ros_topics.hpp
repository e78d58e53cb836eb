// The IMU and magnetometer topics of a ROS bag (MCAP channels, ROS 1 connections), and which
// of them samples come from: the topics the options name, or the bag's only topic of each kind.
// A bag with several topics of a kind and no option sets choice_needed(), naming them, so that
// the caller refuses the bag instead of guessing. Storage is sized at construction.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "protocol/bag_options.hpp"
#include "protocol/decoder_counters.hpp"
#include "protocol/ros_messages.hpp"
#include "protocol/sample_sink.hpp"

namespace imucal::protocol {

class RosTopics {
 public:
  enum class Kind : std::uint8_t { other, imu, mag };
  static constexpr std::size_t kMaxTopics = 256;
  static constexpr std::size_t kMaxTopicBytes = 255;

  struct Topic {
    std::uint32_t id = 0;
    Kind kind = Kind::other;
    std::string name;  // capacity reserved at construction
    std::uint64_t messages = 0;
    std::uint64_t first_ns = 0;
    std::uint64_t last_ns = 0;
  };

  // imu_topic, mag_topic: the options' choices, empty for "the only one".
  // type_names: how the two message types are named in this kind of bag, for messages.
  RosTopics(std::string imu_topic, std::string mag_topic, std::string_view imu_type,
            std::string_view mag_type);

  // False when the table is full or the name too long (the caller counts it). A repeated id
  // (a bag's summary repeats its topics) is ignored.
  bool add(std::uint32_t id, Kind kind, std::string_view name);
  Topic* find(std::uint32_t id) noexcept;
  // Whether samples come from this topic.
  bool chosen(const Topic& topic) const noexcept;
  // A message of the topic, at `time_ns` (the bag's record time), for describe().
  static void count(Topic& topic, std::uint64_t time_ns) noexcept;
  // A message of an Imu or MagneticField topic recorded at `record_ns`, its serialised `data`:
  // counted; for a chosen topic, its reading goes to `sink` at its header stamp (or at
  // `record_ns` by `time_source`, or when the publisher left the stamp unset). A topic not
  // chosen counts as filtered, a message that does not parse as malformed.
  void deliver(Topic& topic, std::uint64_t record_ns, std::span<const std::uint8_t> data,
               ros::Serialization serialization, BagOptions::TimeSource time_source,
               DecoderCounters& counters, SampleSink& sink) const noexcept;
  // At the end of the bag: a topic an option named that the bag does not have.
  void finish();
  void clear() noexcept;

  std::string_view choice_needed() const noexcept { return choice_needed_; }
  // Decoder::describe_sources() rows for the IMU and magnetometer topics.
  nlohmann::json describe() const;

 private:
  const std::string& wanted(Kind kind) const { return kind == Kind::imu ? imu_topic_ : mag_topic_; }
  std::string_view type_name(Kind kind) const { return kind == Kind::imu ? imu_type_ : mag_type_; }
  bool only_of_its_kind(const Topic& topic) const noexcept;

  std::string imu_topic_;
  std::string mag_topic_;
  std::string imu_type_;
  std::string mag_type_;
  std::vector<Topic> topics_;  // kMaxTopics, each name's capacity reserved
  std::size_t count_ = 0;
  std::string choice_needed_;
};

}  // namespace imucal::protocol
