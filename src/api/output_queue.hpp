// One client's outgoing messages: replies and watch notifications waiting to be written.
// Bounded for notifications: when `max_messages` are queued, the oldest notification that is
// not being written is dropped to make room (or the new one, if none can be). Replies are never
// dropped; the connection stops reading requests while `replies_full()`, which bounds them.
// Messages are shared, immutable byte strings (one serialisation serves every client).
//
// Threading: one connection's io-thread handlers only.
#pragma once

#include <cstddef>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "imucal/core/asio.hpp"

namespace imucal::api {

using SharedBytes = std::shared_ptr<const std::string>;

class OutputQueue {
 public:
  enum class Kind { reply, notification };

  explicit OutputQueue(std::size_t max_messages) : max_messages_(max_messages) {}

  // Queues `bytes`. Returns the number of notifications dropped to respect the bound (0 or 1).
  std::size_t push(SharedBytes bytes, Kind kind);

  bool empty() const { return messages_.empty(); }
  std::size_t size() const { return messages_.size(); }
  bool replies_full() const { return replies_ >= max_messages_; }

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
  std::deque<Message> messages_;
  std::size_t replies_ = 0;
  std::size_t front_offset_ = 0;  // bytes of the front message already written
  std::size_t in_flight_ = 0;     // messages referenced by the pending write
  std::vector<asio::const_buffer> buffers_;
};

}  // namespace imucal::api
