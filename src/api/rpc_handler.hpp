// What the JSON-RPC server (docs/contracts.md §4) asks of the daemon. The server owns the sockets, line
// framing, limits, and the `watch`/`unwatch` subscriptions; everything else is a call here.
//
// A method that waits for something slow (a disk) is answered later: the handler starts it in
// call_later() and returns, and the reply is sent when the handler completes its LateReply.
//
// Threading: every call is made on the io_context thread that runs the server, and a LateReply
// must be completed on that thread too.
// Failure behaviour: a handler reports a bad request by throwing RpcError; any other exception
// becomes a -32603 internal error reply. Neither closes the connection.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>

namespace imucal::api {

// JSON-RPC 2.0 error codes used by the API.
namespace rpc_code {
inline constexpr int kParseError = -32700;
inline constexpr int kInvalidRequest = -32600;
inline constexpr int kMethodNotFound = -32601;
inline constexpr int kInvalidParams = -32602;
inline constexpr int kInternalError = -32603;
inline constexpr int kUnknownDevice = -32000;  // server condition: no such device
inline constexpr int kServerError = -32001;    // server condition: the action failed (e.g. I/O)
}  // namespace rpc_code

class RpcError : public std::runtime_error {
 public:
  RpcError(int code, const std::string& message) : std::runtime_error(message), code_(code) {}
  int code() const noexcept { return code_; }

 private:
  int code_;
};

// How a call answered later ends: its result, or the error it failed with.
using CallOutcome = std::variant<nlohmann::json, RpcError>;
// Completes a call answered later (RpcHandler::call_later). Copies complete the same reply: the
// first call sends it, later ones do nothing; when every copy is gone without a call, the reply
// is a -32603 internal error. A reply whose client has gone by then is dropped.
using LateReply = std::function<void(CallOutcome outcome)>;

class RpcHandler {
 public:
  virtual ~RpcHandler() = default;
  // Result of `method` (version, status, devices, calibration, reset, ...) for `params`
  // (a JSON object, or null when the request had none). Throws RpcError(kMethodNotFound) for
  // methods it does not know.
  virtual nlohmann::json call(std::string_view method, const nlohmann::json& params) = 0;
  // The same result already written as compact JSON text, for the methods a handler serialises
  // itself (frequent replies, written without building a tree); nothing for the others, which
  // are then answered by call(). Throws as call() does.
  virtual std::optional<std::string> call_text(std::string_view method,
                                               const nlohmann::json& params) {
    (void)method;
    (void)params;
    return std::nullopt;
  }
  // Whether `method` is answered later, through call_later(), instead of by call().
  virtual bool answers_later(std::string_view method) const {
    (void)method;
    return false;
  }
  // Starts `method` (one answers_later() names) and returns without waiting for it; `reply`
  // completes the call later. Throws as call() does for a request it refuses at once. The
  // server reads no further request from that client until the reply is sent, so replies keep
  // the order of the requests.
  virtual void call_later(std::string_view method, const nlohmann::json& params, LateReply reply) {
    (void)params;
    reply(RpcError(rpc_code::kMethodNotFound, "unknown method \"" + std::string(method) + "\""));
  }
  // Whether `device` names a configured device (validates watch's "device").
  virtual bool has_device(std::string_view device) const = 0;
};

}  // namespace imucal::api
