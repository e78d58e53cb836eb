// One client of the JSON-RPC server: reads and reassembles request lines, answers them through
// the dispatcher, and writes replies and watch notifications from its bounded output queue with
// asynchronous writes, so that a slow client only ever delays itself. While the reply to a
// line comes later (a request the handler answers later), the client's further lines wait
// unread, so that its replies keep the order of its requests and at most one line's replies
// are pending.
//
// Lifetime: owned by the ConnectionManager; pending operations hold a shared_ptr. After stop()
// no handler touches the server again.
// Threading: io thread only.
#pragma once

#include <array>
#include <chrono>
#include <memory>
#include <string_view>

#include "api/server_options.hpp"
#include "core/asio.hpp"
#include "line_reassembler.hpp"
#include "output_queue.hpp"
#include "request_dispatcher.hpp"
#include "server_counters.hpp"
#include "watch_subscription.hpp"

namespace imucal::api {

class ConnectionManager;

// What every connection shares with the server.
struct ServerContext {
  const ServerOptions& options;
  RequestDispatcher& dispatcher;
  ServerCounters& counters;
  ConnectionManager& manager;
};

class RpcConnection : public std::enable_shared_from_this<RpcConnection> {
 public:
  using Socket = asio::generic::stream_protocol::socket;
  using Clock = std::chrono::steady_clock;

  RpcConnection(Socket socket, ServerContext& context);
  RpcConnection(const RpcConnection&) = delete;
  RpcConnection& operator=(const RpcConnection&) = delete;

  void start();
  // Closes the socket and cancels every pending operation (ConnectionManager::stop calls it).
  void stop();

  bool wants(std::string_view stream, std::string_view device) const {
    return !stopped_ && subscription_.wants(stream, device);
  }
  double watch_rate_hz(std::string_view stream, std::string_view device) const {
    return stopped_ ? 0.0 : subscription_.rate_hz(stream, device);
  }
  // Idle: no request since `since` and no watch; such a connection may yield its place.
  bool idle_since(Clock::time_point since) const {
    return !stopped_ && !subscription_.active() && !late_ && last_request_ <= since;
  }
  Clock::time_point last_request() const { return last_request_; }
  // A notification for (stream, device), queued now or held until its pacing allows.
  void offer(std::string_view stream, std::string_view device, const SharedBytes& bytes,
             Clock::time_point now);

 private:
  void do_read();
  void on_read(const boost::system::error_code& ec, std::size_t bytes);
  // Answers the complete lines received; false when that stopped at a line answered later,
  // at an oversize line or at the connection's end.
  bool handle_received_lines();
  void handle_line(const std::string& line);
  void on_late_reply(std::string line);
  void resume_reading();
  void on_oversize();
  void enqueue(SharedBytes bytes, OutputQueue::Kind kind);
  void do_write();
  void on_write(const boost::system::error_code& ec, std::size_t bytes);
  void finish_closing();
  void arm_stall_timer(Clock::time_point deadline);
  void on_stall_timer();
  void arm_flush_timer();
  void on_flush_timer();
  void disconnect();

  Socket socket_;
  ServerContext& context_;
  LineReassembler reassembler_;
  OutputQueue queue_;
  WatchSubscription subscription_;
  // The line whose reply comes later, from its request until the lines after it are read on.
  std::shared_ptr<ReplyLine> late_;
  std::array<char, 8192> read_buffer_{};
  std::string line_;
  asio::steady_timer stall_timer_;
  asio::steady_timer flush_timer_;
  Clock::time_point last_progress_{};  // last write progress, or when the queue filled
  Clock::time_point flush_at_{};
  Clock::time_point last_request_ = Clock::now();  // the connection's start, then each line
  bool reading_ = false;
  bool writing_ = false;
  bool stall_armed_ = false;
  bool flush_armed_ = false;
  bool peer_done_ = false;  // end of stream from the client: answer what was asked, then close
  bool closing_ = false;    // after an oversize line: send the error, discard input, then close
  bool stopped_ = false;
};

}  // namespace imucal::api
