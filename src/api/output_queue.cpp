#include "output_queue.hpp"

#include <algorithm>

namespace imucal::api {

std::size_t OutputQueue::push(SharedBytes bytes, Kind kind) {
  std::size_t dropped = 0;
  const auto over = [&] {
    return messages_.size() >= max_messages_ || (bytes_ > 0 && bytes_ + bytes->size() > max_bytes_);
  };
  while (over()) {
    // Messages being written, and a partly written front message, must stay.
    const std::size_t first_free = std::max(in_flight_, front_offset_ > 0 ? std::size_t{1} : 0);
    const auto oldest = std::find_if(messages_.begin() + static_cast<std::ptrdiff_t>(
                                         std::min(first_free, messages_.size())),
                                     messages_.end(), [](const Message& m) {
                                       return m.kind == Kind::notification;
                                     });
    if (oldest == messages_.end()) {
      if (kind == Kind::notification) return dropped + 1;
      break;  // a reply always goes in: reading stops while replies_full()
    }
    bytes_ -= oldest->bytes->size();
    messages_.erase(oldest);
    ++dropped;
  }
  if (kind == Kind::reply) ++replies_;
  bytes_ += bytes->size();
  messages_.push_back(Message{std::move(bytes), kind});
  return dropped;
}

const std::vector<asio::const_buffer>& OutputQueue::prepare_write(std::size_t max_buffers) {
  buffers_.clear();
  in_flight_ = std::min(max_buffers, messages_.size());
  for (std::size_t i = 0; i < in_flight_; ++i) {
    const std::string& s = *messages_[i].bytes;
    const std::size_t skip = i == 0 ? front_offset_ : 0;
    buffers_.emplace_back(s.data() + skip, s.size() - skip);
  }
  return buffers_;
}

void OutputQueue::consume(std::size_t bytes_written) {
  in_flight_ = 0;
  while (!messages_.empty()) {
    const std::size_t remaining = messages_.front().bytes->size() - front_offset_;
    if (bytes_written < remaining) {
      front_offset_ += bytes_written;
      return;
    }
    bytes_written -= remaining;
    front_offset_ = 0;
    bytes_ -= messages_.front().bytes->size();
    if (messages_.front().kind == Kind::reply) --replies_;
    messages_.pop_front();
  }
}

}  // namespace imucal::api
