// One client's outgoing messages: replies and watch notifications waiting to be written.
// Bounded in messages and in bytes: when `max_messages` are queued, or `max_bytes` would be
// exceeded, the oldest notifications that are not being written are dropped to make room (or
// the new one, if none can be). Replies are never dropped; the connection stops reading
// requests while `replies_full()` (as many replies as max_messages, or max_bytes queued), which
// bounds them to max_bytes plus the one reply that crossed it.
// Messages are shared, immutable byte strings (one serialisation serves every client).
//
// Threading: one connection's io-thread handlers only.
#pragma once

#include <cstddef>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "core/asio.hpp"

namespace imucal::api {

using SharedBytes = std::shared_ptr<const std::string>;

class OutputQueue {
 public:
  enum class Kind { reply, notification };

  explicit OutputQueue(std::size_t max_messages, std::size_t max_bytes = kDefaultMaxBytes)
      : max_messages_(max_messages), max_bytes_(max_bytes) {}
  static constexpr std::size_t kDefaultMaxBytes = 1 << 20;

  // Queues `bytes`. Returns the number of notifications dropped to respect the bounds.
  std::size_t push(SharedBytes bytes, Kind kind);

  bool empty() const { return messages_.empty(); }
  std::size_t size() const { return messages_.size(); }
  bool replies_full() const { return replies_ >= max_messages_ || bytes_ >= max_bytes_; }
  std::size_t bytes() const { return bytes_; }  // queued, including the written part of the front

  // Buffers for the next write, from the unwritten part of the oldest message, at most
  // `max_buffers` messages. They stay valid (and are never dropped) until consume().
  const std::vector<asio::const_buffer>& prepare_write(std::size_t max_buffers);
  // After a write of `bytes_written` bytes (any partial amount): forgets what was written.
  void consume(std::size_t bytes_written);

 private:
  struct Message {
    SharedBytes bytes;
    Kind kind;
  };
  std::size_t max_messages_;
  std::size_t max_bytes_;
  std::size_t bytes_ = 0;
  std::deque<Message> messages_;
  std::size_t replies_ = 0;
  std::size_t front_offset_ = 0;  // bytes of the front message already written
  std::size_t in_flight_ = 0;     // messages referenced by the pending write
  std::vector<asio::const_buffer> buffers_;
};

}  // namespace imucal::api
