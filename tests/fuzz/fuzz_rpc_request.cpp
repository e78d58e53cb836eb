// libFuzzer target: the JSON-RPC request path of the socket API without sockets. Bytes are cut
// into reads (sizes from the first byte), reassembled into lines as a connection does
// (LineReassembler, 1 KiB cap here so that oversize lines are reached), and each complete line
// goes through the RequestDispatcher: its JSON parsing, request validation, batches,
// watch/unwatch on a real WatchSubscription, and a handler with the daemon's methods and
// failure modes (unknown method/device, invalid params, a failing action, an internal error).
// Invariants, per line: at most one reply line, LF-terminated; none exactly when the line is
// blank or holds only notifications; every reply is valid JSON: a response object
// {"jsonrpc":"2.0","id":…, exactly one of "result"/"error" (integer code, string message)}
// or a non-empty array of them, one per request that is not a notification, with the
// request's id echoed when it was valid.
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "api/rpc_handler.hpp"
#include "api/server_options.hpp"
#include "line_reassembler.hpp"
#include "request_dispatcher.hpp"
#include "server_counters.hpp"
#include "watch_subscription.hpp"

namespace {

using Json = nlohmann::json;
using namespace imucal::api;

[[noreturn]] void fail(const char* what, std::string_view line, const std::string& reply) {
  std::fprintf(stderr, "fuzz_rpc_request: %s\n  line:  %s\n  reply: %s\n", what,
               nlohmann::json(std::string(line.substr(0, 2000)))
                   .dump(-1, ' ', true, nlohmann::json::error_handler_t::replace)
                   .c_str(),
               reply.c_str());
  std::abort();
}

// The daemon's methods with the ways DaemonApi answers them.
class FuzzHandler final : public RpcHandler {
 public:
  Json call(std::string_view method, const Json& params) override {
    if (method == "version") return {{"name", "imucald"}, {"version", "0.1.0"}, {"api", 1}};
    if (method == "status") return {{"uptime_s", 1.5}, {"devices", Json::array()}};
    if (method == "devices") return Json::array({{{"name", "imu0"}}, {{"name", "imu1"}}});
    if (method == "calibration" || method == "reset") {
      return {{"device", device_param(params, method == "reset")}, {"ok", true}};
    }
    if (method == "internal") throw std::runtime_error("handler failed");
    throw RpcError(rpc_code::kMethodNotFound, "unknown method \"" + std::string(method) + "\"");
  }
  // `save` is answered later, as DaemonApi does; here its reply is complete before call_later
  // returns (imu1's save fails), so that every line is answered at once.
  bool answers_later(std::string_view method) const override { return method == "save"; }
  void call_later(std::string_view, const Json& params, LateReply reply) override {
    const std::string device = device_param(params, false);
    if (device == "imu1") {
      reply(RpcError(rpc_code::kServerError, "cannot write"));
      return;
    }
    reply(Json{{"device", device}, {"ok", true}});
  }
  bool has_device(std::string_view device) const override {
    return device == "imu0" || device == "imu1";
  }

 private:
  std::string device_param(const Json& params, bool required) const {
    if (params.is_null() || !params.contains("device")) {
      if (required) throw RpcError(rpc_code::kInvalidParams, "'device' is required");
      return "";
    }
    const Json& d = params["device"];
    if (!d.is_string()) throw RpcError(rpc_code::kInvalidParams, "'device' must be a string");
    if (!has_device(d.get_ref<const std::string&>())) {
      throw RpcError(rpc_code::kUnknownDevice, "unknown device \"" + d.get<std::string>() + "\"");
    }
    return d.get<std::string>();
  }
};

bool is_valid_notification(const Json& r) {
  if (!r.is_object() || r.contains("id")) return false;
  const auto v = r.find("jsonrpc");
  const auto m = r.find("method");
  return v != r.end() && *v == "2.0" && m != r.end() && m->is_string();
}

bool has_valid_id(const Json& r) {
  if (!r.is_object()) return false;
  const auto id = r.find("id");
  return id != r.end() && (id->is_string() || id->is_number() || id->is_null());
}

bool is_known_code(std::int64_t code) {
  return code == rpc_code::kParseError || code == rpc_code::kInvalidRequest ||
         code == rpc_code::kMethodNotFound || code == rpc_code::kInvalidParams ||
         code == rpc_code::kInternalError || code == rpc_code::kUnknownDevice ||
         code == rpc_code::kServerError;
}

void check_response(const Json& r, std::string_view line, const std::string& reply) {
  if (!r.is_object()) fail("a response is not an object", line, reply);
  if (!r.contains("jsonrpc") || r["jsonrpc"] != "2.0") fail("jsonrpc is not \"2.0\"", line, reply);
  if (!r.contains("id")) fail("a response has no id", line, reply);
  const bool result = r.contains("result"), error = r.contains("error");
  if (result == error) fail("not exactly one of result and error", line, reply);
  if (error) {
    const Json& e = r["error"];
    if (!e.is_object() || !e.contains("code") || !e["code"].is_number_integer() ||
        !e.contains("message") || !e["message"].is_string()) {
      fail("malformed error object", line, reply);
    }
    if (!is_known_code(e["code"].get<std::int64_t>())) fail("unknown error code", line, reply);
  }
  if (r.size() != 3) fail("a response has extra members", line, reply);
}

void check_line(std::string_view line, const std::string& reply) {
  const bool blank = line.find_first_not_of(" \t\r") == std::string_view::npos;
  // What the request is, parsed independently (depth-limited as the server does).
  bool too_deep = false;
  const Json request = Json::parse(
      line,
      [&too_deep](int depth, Json::parse_event_t, Json&) {
        if (depth > 64) too_deep = true;
        return !too_deep;
      },
      false);
  // The parser stops at a NUL byte as at the end of the text: such a line is no JSON text.
  const bool parsed = !request.is_discarded() && !too_deep && line.find('\0') == std::string_view::npos;
  bool expect_reply = !blank;
  if (parsed) {
    if (request.is_array()) {
      bool all_notifications = !request.empty();
      for (const Json& r : request) all_notifications = all_notifications && is_valid_notification(r);
      expect_reply = !all_notifications;
    } else {
      expect_reply = !is_valid_notification(request);
    }
  }
  if (reply.empty()) {
    if (expect_reply) fail("no reply to a request", line, reply);
    return;
  }
  if (!expect_reply) fail("a reply to a notification or blank line", line, reply);
  if (reply.back() != '\n' || reply.find('\n') != reply.size() - 1) {
    fail("the reply is not one LF-terminated line", line, reply);
  }
  const Json r = Json::parse(reply, nullptr, false);
  if (r.is_discarded()) fail("the reply is not valid JSON", line, reply);
  if (r.is_array()) {
    if (r.empty()) fail("an empty batch reply", line, reply);
    if (!parsed || !request.is_array()) fail("a batch reply to a single request", line, reply);
    std::size_t due = 0;
    for (const Json& q : request) due += is_valid_notification(q) ? 0 : 1;
    if (r.size() != due) fail("batch reply count differs from the requests", line, reply);
    for (const Json& x : r) check_response(x, line, reply);
    return;
  }
  check_response(r, line, reply);
  if (parsed && request.is_object() && has_valid_id(request) && request.contains("jsonrpc") &&
      request["jsonrpc"] == "2.0" && r["id"] != request["id"]) {
    fail("the reply does not echo the request's id", line, reply);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  ServerOptions options;
  options.max_request_bytes = 1024;
  ServerCounters counters;
  FuzzHandler handler;
  RequestDispatcher dispatcher(handler, options, counters);
  WatchSubscription subscription;
  LineReassembler lines(options.max_request_bytes);

  const std::size_t read_bytes = 1 + data[0] % 64;
  const std::string_view bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  std::string line;
  for (std::size_t pos = 0; pos < bytes.size(); pos += read_bytes) {
    lines.append(bytes.substr(pos, read_bytes));
    for (;;) {
      const LineReassembler::Result r = lines.next(line);
      if (r == LineReassembler::Result::need_more) break;
      if (r == LineReassembler::Result::oversize) {
        if (line.size() > options.max_request_bytes + 1) fail("oversize line handed out", line, "");
        return 0;  // the server replies with an error and closes the connection
      }
      if (line.size() > options.max_request_bytes) fail("a line over the cap", line, "");
      if (line.find('\n') != std::string::npos) fail("a line with a LF in it", line, "");
      RequestDispatcher::LineReply answer = dispatcher.handle_line(line, subscription);
      if (answer.later) fail("a line answered later although every call completed", line, "");
      const std::string reply = std::move(answer.now);
      check_line(line, reply);
    }
  }
  (void)lines.take_remainder(line);
  return 0;
}
