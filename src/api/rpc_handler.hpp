// What the JSON-RPC server (docs/contracts.md §4) asks of the daemon. The server owns the sockets, line
// framing, limits, and the `watch`/`unwatch` subscriptions; everything else is a call here.
//
// Threading: every call is made on the io_context thread that runs the server.
// Failure behaviour: a handler reports a bad request by throwing RpcError; any other exception
// becomes a -32603 internal error reply. Neither closes the connection.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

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

class RpcHandler {
 public:
  virtual ~RpcHandler() = default;
  // Result of `method` (version, status, devices, calibration, reset, save, ...) for `params`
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
  // Whether `device` names a configured device (validates watch's "device").
  virtual bool has_device(std::string_view device) const = 0;
};

}  // namespace imucal::api
