#include "protocol/ros_topics.hpp"

#include <nlohmann/json.hpp>

#include "protocol/decoder.hpp"

namespace imucal::protocol {

namespace {
// A Decoder's helper for the record columns, reached through a subclass (it is protected).
struct RecordColumns : Decoder {
  using Decoder::describe_records;
};
}  // namespace

RosTopics::RosTopics(std::string imu_topic, std::string mag_topic, std::string_view imu_type,
                     std::string_view mag_type)
    : imu_topic_(std::move(imu_topic)), mag_topic_(std::move(mag_topic)), imu_type_(imu_type), mag_type_(mag_type) {
  topics_.resize(kMaxTopics);
  for (Topic& t : topics_) t.name.reserve(kMaxTopicBytes);
}

void RosTopics::clear() noexcept {
  count_ = 0;
  choice_needed_.clear();
}

RosTopics::Topic* RosTopics::find(std::uint32_t id) noexcept {
  for (std::size_t i = 0; i < count_; ++i)
    if (topics_[i].id == id) return &topics_[i];
  return nullptr;
}

bool RosTopics::add(std::uint32_t id, Kind kind, std::string_view name) {
  if (find(id) != nullptr) return true;
  if (count_ == kMaxTopics || name.size() > kMaxTopicBytes) return false;
  Topic& t = topics_[count_++];
  t.id = id;
  t.kind = kind;
  t.name.assign(name.data(), name.size());
  t.messages = 0;
  t.first_ns = t.last_ns = 0;
  if (kind == Kind::other || !wanted(kind).empty() || !choice_needed_.empty()) return true;
  // several topics of one kind and no option to choose: refuse rather than guess
  std::string names;
  int same_kind = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    if (topics_[i].kind != kind) continue;
    ++same_kind;
    names += (names.empty() ? "" : ", ") + topics_[i].name;
  }
  if (same_kind > 1)
    choice_needed_ = "several " + std::string(type_name(kind)) + " topics (" + names + "): choose one with options " +
                     (kind == Kind::imu ? "imu_topic" : "mag_topic");
  return true;
}

bool RosTopics::only_of_its_kind(const Topic& topic) const noexcept {
  for (std::size_t i = 0; i < count_; ++i)
    if (topics_[i].kind == topic.kind && &topics_[i] != &topic) return false;
  return true;
}

bool RosTopics::chosen(const Topic& topic) const noexcept {
  if (topic.kind == Kind::other) return false;
  const std::string& w = wanted(topic.kind);
  return w.empty() ? only_of_its_kind(topic) : topic.name == w;
}

void RosTopics::count(Topic& topic, std::uint64_t time_ns) noexcept {
  if (topic.messages == 0) topic.first_ns = time_ns;
  topic.last_ns = time_ns;
  ++topic.messages;
}

void RosTopics::deliver(Topic& topic, std::uint64_t record_ns, std::span<const std::uint8_t> data,
                        ros::Serialization serialization, BagOptions::TimeSource time_source,
                        DecoderCounters& counters, SampleSink& sink) const noexcept {
  count(topic, record_ns);
  if (!chosen(topic)) return (void)++counters.filtered;
  const std::optional<ros::StampedReading> reading = topic.kind == Kind::imu
                                                         ? ros::parse_imu(data, serialization)
                                                         : ros::parse_magnetic_field(data, serialization);
  if (!reading) return (void)++counters.malformed;
  if (reading->sample.present == 0) return;
  ImuSample s = reading->sample;
  const bool use_stamp = time_source == BagOptions::TimeSource::kHeader && reading->stamp_ns != 0;
  s.time_ns = use_stamp ? reading->stamp_ns : static_cast<std::int64_t>(record_ns);
  ++counters.samples;
  sink.on_sample(s);
}

void RosTopics::finish() {
  if (imu_topic_.empty() || !choice_needed_.empty()) return;
  std::string names;
  for (std::size_t i = 0; i < count_; ++i) {
    if (topics_[i].kind != Kind::imu) continue;
    if (topics_[i].name == imu_topic_) return;
    names += (names.empty() ? "" : ", ") + topics_[i].name;
  }
  choice_needed_ = "no " + imu_type_ + " topic \"" + imu_topic_ + "\" (the bag has " +
                   (names.empty() ? std::string("none") : names) + ")";
}

nlohmann::json RosTopics::describe() const {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = 0; i < count_; ++i) {
    const Topic& t = topics_[i];
    if (t.kind == Kind::other) continue;
    nlohmann::json row = {{"topic", t.name}, {"type", type_name(t.kind)}};
    RecordColumns::describe_records(row, t.messages, t.first_ns / 1000, t.last_ns / 1000);
    row["used"] = chosen(t);
    out.push_back(row);
  }
  return out;
}

}  // namespace imucal::protocol
