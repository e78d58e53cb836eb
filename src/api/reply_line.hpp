// The reply to one request line, gathered from its requests' replies: the replies of a batch
// in request order, some of them known at once and some completed later (RpcHandler::
// call_later). The line is complete once the last is in; then it is one message, a batch's
// replies one JSON array, as JSON-RPC 2.0 asks.
//
// Lifetime: held by shared_ptr, by the dispatcher while it handles the line and then by the
// connection while it waits; the late replies reach it through weak references only, so a
// connection that stops takes it along and what comes later for it is dropped.
// Threading: io thread.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "api/rpc_handler.hpp"
#include "server_counters.hpp"

namespace imucal::api {

class ReplyLine : public std::enable_shared_from_this<ReplyLine> {
 public:
  ReplyLine(bool batch, ServerCounters& counters) : batch_(batch), counters_(counters) {}
  ReplyLine(const ReplyLine&) = delete;
  ReplyLine& operator=(const ReplyLine&) = delete;

  // A reply known now (compact JSON text).
  void add(std::string reply);
  // The place of a reply that comes later, to the request with `id` (a notification's is
  // awaited but sends nothing): completing the returned LateReply fills it.
  LateReply add_later(const nlohmann::json& id, bool notification);

  bool complete() const { return outstanding_ == 0; }
  // The reply line, LF-terminated; empty when no reply is due (only notifications).
  std::string text() const;
  // `send` is called with text() when the last late reply comes in (not before this call).
  void on_complete(std::function<void(std::string line)> send) { send_ = std::move(send); }

 private:
  class LateSlot;  // what the copies of one LateReply share
  struct Slot {
    std::string reply;
    nlohmann::json id;
    bool awaited = false;  // a late reply not in yet
    bool sends = true;     // false for a notification
  };
  void fill(std::size_t slot, const CallOutcome& outcome);

  bool batch_;
  ServerCounters& counters_;
  std::vector<Slot> slots_;
  std::size_t outstanding_ = 0;
  std::function<void(std::string line)> send_;
};

}  // namespace imucal::api
