// ROS 2 bags in rosbag2's sqlite3 storage (`.db3`, one or several files of a split bag), read
// with libsqlite3 and handed on as the MCAP records the same bag has in rosbag2's MCAP storage:
// the two storages keep the same topics, type names and CDR messages (docs/reading_captures.md,
// protocols/mcap/README.md "sqlite3 storage"). So one decoder, McapDecoder, reads both.
//
// Tables read (rosbag2_storage_sqlite3, every version since Foxy):
//   topics(id INTEGER, name TEXT, type TEXT, serialization_format TEXT, ...)
//   messages(id INTEGER, topic_id INTEGER, timestamp INTEGER [ns, when recorded], data BLOB)
//
// What next() gives, one record per call: the MCAP magic; per new topic a Schema record (the
// type name, encoding "ros2msg", no text) and a Channel record (the topic, its
// serialization_format); per row of `messages` a Message record whose log and publish times
// are the row's timestamp. Rows come in timestamp order where the bag has rosbag2's index on
// it, else in the order they were recorded (id). Topics of other types than sensor_msgs Imu and
// MagneticField come with empty data, so a bag of camera images is not copied row by row.
// Across the files of a split bag a topic keeps one channel id.
//
// Opened read-only: a bag on read-only media, or one whose write-ahead log cannot be opened
// there, is read as it is on disk. Errors at opening throw InputError naming the file; an error
// while reading ends the bag (failed() is then true). Not thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace imucal::capture {

class SqliteBagSource {
 public:
  // The files of one bag, in order.
  explicit SqliteBagSource(std::vector<std::string> files);
  ~SqliteBagSource();
  SqliteBagSource(const SqliteBagSource&) = delete;
  SqliteBagSource& operator=(const SqliteBagSource&) = delete;

  // The next record; valid until the next call. time_ns: the row's timestamp for a message,
  // 0 (and timed false) for the magic and the topic records. False at the end (or on a read
  // error).
  bool next(std::span<const std::uint8_t>& bytes, std::int64_t& time_ns, bool& timed) noexcept;
  void rewind() noexcept;

  // How far through the bag, 0..1, by rows.
  double progress() const noexcept;
  // The bag ended on an error of the database (a damaged file), not at its end.
  bool failed() const noexcept { return failed_; }
  const std::string& error() const noexcept { return error_; }

 private:
  struct Topic {
    std::uint16_t channel = 0;
    bool carries_samples = false;  // Imu or MagneticField: its data is passed on
  };
  struct Pending {  // a topic record still to hand out
    std::string name, type, encoding;
    std::uint16_t channel = 0, schema = 0;
    bool new_schema = false;
  };

  void open_file(std::size_t index);
  void close_file() noexcept;
  void read_topics();
  bool next_message(std::span<const std::uint8_t>& bytes, std::int64_t& time_ns) noexcept;

  std::vector<std::string> files_;
  std::size_t file_index_ = 0;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* rows_ = nullptr;
  std::uint64_t rows_in_file_ = 0;  // max(id): a bound for progress
  std::uint64_t rows_read_in_file_ = 0;
  bool magic_sent_ = false;
  bool ended_ = false;
  bool failed_ = false;
  std::string error_;

  std::map<std::int64_t, Topic> topics_;                // this file's topic id -> channel
  std::map<std::string, std::uint16_t> channels_;       // topic name -> channel, over all files
  std::map<std::string, std::uint16_t> schemas_;        // type name -> schema id
  std::vector<Pending> pending_;                        // topic records to hand out, in order
  std::size_t pending_next_ = 0;
  std::uint32_t sequence_ = 0;
  std::vector<std::uint8_t> record_;                    // the record handed out
};

}  // namespace imucal::capture
