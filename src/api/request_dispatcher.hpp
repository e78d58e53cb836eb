// JSON-RPC 2.0 over one line: parses it, validates the request object(s), runs `watch` and
// `unwatch` on the client's subscription and every other method on the RpcHandler, and
// serialises the reply. Errors become error replies, never exceptions.
//
// Threading: io thread (the handler is called there).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "api/rpc_handler.hpp"
#include "api/server_options.hpp"
#include "server_counters.hpp"
#include "watch_subscription.hpp"

namespace imucal::api {

// The serialisation every message of the server uses: compact, one line, LF-terminated;
// invalid UTF-8 in strings is replaced rather than thrown.
std::string to_line(const nlohmann::json& message);
// The same without the line end.
std::string to_text(const nlohmann::json& message);
// {"jsonrpc":"2.0","id":id,"error":{"code":code,"message":message}}
nlohmann::json error_reply(const nlohmann::json& id, int code, const std::string& message);

class RequestDispatcher {
 public:
  RequestDispatcher(RpcHandler& handler, const ServerOptions& options, ServerCounters& counters)
      : handler_(handler), options_(options), counters_(counters) {}

  // The reply line (LF-terminated) to one request line, or empty when none is due (a
  // notification, or a batch of them).
  std::string handle_line(std::string_view line, WatchSubscription& subscription);

 private:
  // One request's reply as compact JSON text (no line end), or nothing for a notification.
  std::optional<std::string> handle_request(const nlohmann::json& request,
                                            WatchSubscription& subscription);
  // The result as compact JSON text.
  std::string invoke(const std::string& method, const nlohmann::json& params,
                     WatchSubscription& subscription);
  nlohmann::json error(const nlohmann::json& id, int code, const std::string& message);

  RpcHandler& handler_;
  const ServerOptions& options_;
  ServerCounters& counters_;
};

}  // namespace imucal::api
