// JSON-RPC 2.0 over one line: parses it, validates the request object(s), runs `watch` and
// `unwatch` on the client's subscription and every other method on the RpcHandler, and
// serialises the reply. Errors become error replies, never exceptions. A request the handler
// answers later (RpcHandler::call_later) makes the whole line's reply come later, as one line.
//
// Threading: io thread (the handler is called there).
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "api/rpc_handler.hpp"
#include "api/server_options.hpp"
#include "reply_line.hpp"
#include "reply_text.hpp"
#include "server_counters.hpp"
#include "watch_subscription.hpp"

namespace imucal::api {

class RequestDispatcher {
 public:
  RequestDispatcher(RpcHandler& handler, const ServerOptions& options, ServerCounters& counters)
      : handler_(handler), options_(options), counters_(counters) {}

  // What a request line is answered with: `now`, the reply line (LF-terminated, empty when
  // none is due: a notification, or a batch of them); or, when `later` is set, nothing yet:
  // the line's reply is complete when `later` is (ReplyLine::on_complete).
  struct LineReply {
    LineReply() = default;
    LineReply(std::string reply) : now(std::move(reply)) {}  // implicit: `return {line};`
    explicit LineReply(std::shared_ptr<ReplyLine> line) : later(std::move(line)) {}
    std::string now;
    std::shared_ptr<ReplyLine> later;
  };
  LineReply handle_line(std::string_view line, WatchSubscription& subscription);

 private:
  // One request's reply as compact JSON text, or nothing: for a notification, and for a call
  // answered later, whose place is then added to `line` (made here if there is none yet).
  std::optional<std::string> handle_request(const nlohmann::json& request,
                                            WatchSubscription& subscription,
                                            std::shared_ptr<ReplyLine>& line);
  // The result as compact JSON text.
  std::string invoke(const std::string& method, const nlohmann::json& params,
                     WatchSubscription& subscription);
  nlohmann::json error(const nlohmann::json& id, int code, const std::string& message);

  RpcHandler& handler_;
  const ServerOptions& options_;
  ServerCounters& counters_;
};

}  // namespace imucal::api
