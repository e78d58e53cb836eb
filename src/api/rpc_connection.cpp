#include "rpc_connection.hpp"

#include <algorithm>
#include <spdlog/spdlog.h>

#include "connection_manager.hpp"

namespace imucal::api {
namespace {

using ErrorCode = boost::system::error_code;

// Messages gathered into one write.
constexpr std::size_t kMaxMessagesPerWrite = 64;
// After an oversize line, how long the client gets to read the error reply before the close.
constexpr std::chrono::milliseconds kOversizeLinger{2000};

}  // namespace

RpcConnection::RpcConnection(Socket socket, ServerContext& context)
    : socket_(std::move(socket)),
      context_(context),
      reassembler_(context.options.max_request_bytes),
      queue_(context.options.max_queued_messages),
      stall_timer_(socket_.get_executor()),
      flush_timer_(socket_.get_executor()) {}

void RpcConnection::start() { do_read(); }

void RpcConnection::stop() {
  if (stopped_) return;
  stopped_ = true;
  ErrorCode ignored;
  socket_.close(ignored);
  stall_timer_.cancel();
  flush_timer_.cancel();
  subscription_.stop();
  late_.reset();  // a reply completed from now on is dropped
}

void RpcConnection::disconnect() {
  if (!stopped_) context_.manager.stop(shared_from_this());
}

void RpcConnection::do_read() {
  if (reading_ || stopped_ || peer_done_ || late_) return;
  // Back-pressure: a client that does not read its replies is not read from either.
  if (!closing_ && queue_.replies_full()) return;
  reading_ = true;
  socket_.async_read_some(asio::buffer(read_buffer_),
                          [self = shared_from_this()](const ErrorCode& ec, std::size_t bytes) {
                            self->on_read(ec, bytes);
                          });
}

void RpcConnection::on_read(const ErrorCode& ec, std::size_t bytes) {
  reading_ = false;
  if (stopped_) return;
  if (ec == asio::error::eof) {
    peer_done_ = true;
    // A last request without its LF is still answered.
    if (!closing_) {
      const auto rest = reassembler_.take_remainder(line_);
      if (rest == LineReassembler::Result::oversize) {
        on_oversize();
      } else if (rest == LineReassembler::Result::line) {
        handle_line(line_);
      }
    }
    if (!stopped_ && queue_.empty() && !writing_ && !late_) disconnect();
    return;
  }
  if (ec) {
    disconnect();
    return;
  }
  if (closing_) {
    do_read();
    return;
  }
  reassembler_.append(std::string_view(read_buffer_.data(), bytes));
  if (handle_received_lines()) do_read();
}

bool RpcConnection::handle_received_lines() {
  for (;;) {
    const auto result = reassembler_.next(line_);
    if (result == LineReassembler::Result::need_more) return true;
    if (result == LineReassembler::Result::oversize) {
      on_oversize();
      return false;
    }
    handle_line(line_);
    if (stopped_ || late_) return false;
  }
}

void RpcConnection::handle_line(const std::string& line) {
  last_request_ = Clock::now();
  RequestDispatcher::LineReply reply = context_.dispatcher.handle_line(line, subscription_);
  if (reply.later) {
    late_ = std::move(reply.later);
    // `this` outlives the line's completion: only late_ holds the line (ReplyLine's lifetime)
    late_->on_complete([this](std::string late_line) { on_late_reply(std::move(late_line)); });
    return;
  }
  if (!reply.now.empty())
    enqueue(std::make_shared<const std::string>(std::move(reply.now)), OutputQueue::Kind::reply);
}

void RpcConnection::on_late_reply(std::string line) {
  if (!line.empty())
    enqueue(std::make_shared<const std::string>(std::move(line)), OutputQueue::Kind::reply);
  // The lines that waited are answered from a handler of their own: this runs inside the
  // RpcHandler's completion, which must not be called into again from here. Until then late_
  // stays, so that nothing is read before them.
  asio::post(socket_.get_executor(), [self = shared_from_this()] { self->resume_reading(); });
}

void RpcConnection::resume_reading() {
  if (stopped_) return;
  late_.reset();
  if (!handle_received_lines()) return;
  if (peer_done_) {
    if (queue_.empty() && !writing_) disconnect();
    return;
  }
  do_read();
}

void RpcConnection::on_oversize() {
  count(context_.counters.disconnected_oversize);
  count(context_.counters.errors);
  spdlog::info("api: closing a client that sent a request line over {} bytes",
               context_.options.max_request_bytes);
  closing_ = true;
  subscription_.stop();
  enqueue(std::make_shared<const std::string>(to_line(error_reply(
              nullptr, rpc_code::kInvalidRequest,
              "request line longer than " + std::to_string(context_.options.max_request_bytes) +
                  " bytes; closing the connection"))),
          OutputQueue::Kind::reply);
  // The close happens once the reply is out and the client has finished, or after the linger.
  arm_stall_timer(Clock::now() + std::min<Clock::duration>(kOversizeLinger,
                                                           context_.options.stall_timeout));
  do_read();
}

void RpcConnection::offer(std::string_view stream, std::string_view device,
                          const SharedBytes& bytes, Clock::time_point now) {
  if (stopped_ || closing_) return;
  if (SharedBytes due = subscription_.offer(stream, device, bytes, now)) {
    count(context_.counters.notifications_sent);
    enqueue(std::move(due), OutputQueue::Kind::notification);
  } else {
    arm_flush_timer();
  }
}

void RpcConnection::enqueue(SharedBytes bytes, OutputQueue::Kind kind) {
  if (queue_.empty()) last_progress_ = Clock::now();
  if (const std::size_t dropped = queue_.push(std::move(bytes), kind); dropped > 0)
    count(context_.counters.notifications_dropped, std::uint64_t{dropped});
  if (!stall_armed_) arm_stall_timer(last_progress_ + context_.options.stall_timeout);
  do_write();
}

void RpcConnection::do_write() {
  if (writing_ || stopped_ || queue_.empty()) return;
  writing_ = true;
  socket_.async_write_some(queue_.prepare_write(kMaxMessagesPerWrite),
                           [self = shared_from_this()](const ErrorCode& ec, std::size_t bytes) {
                             self->on_write(ec, bytes);
                           });
}

void RpcConnection::on_write(const ErrorCode& ec, std::size_t bytes) {
  writing_ = false;
  if (stopped_) return;
  if (ec) {
    disconnect();
    return;
  }
  queue_.consume(bytes);
  last_progress_ = Clock::now();
  if (queue_.empty()) {
    if (closing_) {
      finish_closing();
      return;
    }
    if (peer_done_ && !late_) {
      disconnect();
      return;
    }
  }
  do_write();
  do_read();
}

void RpcConnection::finish_closing() {
  // The client sees the error reply, then end of stream; input is discarded until it closes.
  ErrorCode ignored;
  socket_.shutdown(Socket::shutdown_send, ignored);
  if (peer_done_) disconnect();
}

void RpcConnection::arm_stall_timer(Clock::time_point deadline) {
  stall_armed_ = true;
  stall_timer_.expires_at(deadline);
  stall_timer_.async_wait([self = shared_from_this()](const ErrorCode& ec) {
    if (ec == asio::error::operation_aborted || self->stopped_) return;
    self->on_stall_timer();
  });
}

void RpcConnection::on_stall_timer() {
  stall_armed_ = false;
  if (closing_) {
    disconnect();
    return;
  }
  if (queue_.empty()) return;
  const Clock::time_point deadline = last_progress_ + context_.options.stall_timeout;
  if (Clock::now() < deadline) {
    arm_stall_timer(deadline);
    return;
  }
  count(context_.counters.disconnected_stalled);
  spdlog::info("api: disconnecting a client that read nothing for {} ms ({} messages queued)",
               context_.options.stall_timeout.count(), queue_.size());
  disconnect();
}

void RpcConnection::arm_flush_timer() {
  const auto due = subscription_.next_due();
  if (!due || (flush_armed_ && flush_at_ <= *due)) return;
  flush_armed_ = true;
  flush_at_ = *due;
  flush_timer_.expires_at(*due);
  flush_timer_.async_wait([self = shared_from_this()](const ErrorCode& ec) {
    if (ec == asio::error::operation_aborted || self->stopped_) return;
    self->on_flush_timer();
  });
}

void RpcConnection::on_flush_timer() {
  flush_armed_ = false;
  std::vector<SharedBytes> due;
  subscription_.take_due(Clock::now(), due);
  for (SharedBytes& bytes : due) {
    count(context_.counters.notifications_sent);
    enqueue(std::move(bytes), OutputQueue::Kind::notification);
  }
  arm_flush_timer();
}

}  // namespace imucal::api
