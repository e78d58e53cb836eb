#include "request_dispatcher.hpp"

#include <exception>

#include "core/json_text.hpp"

namespace imucal::api {
namespace {

// Deeper requests are refused before anything recurses over them.
constexpr int kMaxNestingDepth = 64;
// Larger batches are refused whole (-32600).
constexpr std::size_t kMaxBatchRequests = 64;

using Json = nlohmann::json;

// Runs `call`; what it throws is handed to `failed` as the RpcError it stands for (any exception
// but RpcError is a -32603 internal error), and what `failed` returns is returned.
template <typename Call, typename Failed>
auto catching_rpc_errors(Call&& call, Failed&& failed) -> decltype(call()) {
  try {
    return call();
  } catch (const RpcError& e) {
    return failed(e);
  } catch (const std::exception& e) {
    return failed(RpcError(rpc_code::kInternalError, std::string("internal error: ") + e.what()));
  }
}

// The line's reply now when every reply is in, else later.
RequestDispatcher::LineReply reply_when_complete(std::shared_ptr<ReplyLine> line) {
  if (line->complete()) return line->text();
  return RequestDispatcher::LineReply(std::move(line));
}

}  // namespace

Json RequestDispatcher::error(const Json& id, int code, const std::string& message) {
  count(counters_.errors);
  return error_reply(id, code, message);
}

RequestDispatcher::LineReply RequestDispatcher::handle_line(std::string_view line,
                                                            WatchSubscription& subscription) {
  if (line.find_first_not_of(" \t\r") == std::string_view::npos) return {};
  Json message;
  try {
    message = imucal::parse_json_text(line, kMaxNestingDepth);
  } catch (const imucal::JsonTextError& e) {
    count(counters_.requests);
    if (e.kind() == imucal::JsonTextError::Kind::too_deep)
      return {to_line(error(nullptr, rpc_code::kInvalidRequest,
                            "request nested deeper than " + std::to_string(kMaxNestingDepth) +
                                " levels"))};
    return {to_line(error(nullptr, rpc_code::kParseError,
                          e.byte() != 0 ? "parse error at byte " + std::to_string(e.byte()) +
                                              " of the request"
                                        : "parse error: a number in the request is out of range"))};
  }
  std::shared_ptr<ReplyLine> replies;
  if (!message.is_array()) {
    auto reply = handle_request(message, subscription, replies);
    if (replies) return reply_when_complete(std::move(replies));
    if (!reply) return {};
    reply->push_back('\n');
    return {std::move(*reply)};
  }
  if (message.empty()) {
    count(counters_.requests);
    return {to_line(error(nullptr, rpc_code::kInvalidRequest, "empty batch"))};
  }
  // a batch's reply is one message: bounded in count here, so that one request line cannot
  // ask for megabytes of replies (1,500 status calls fit in 64 KiB)
  if (message.size() > kMaxBatchRequests) {
    count(counters_.requests);
    return {to_line(error(nullptr, rpc_code::kInvalidRequest,
                          "batch of " + std::to_string(message.size()) + " requests; at most " +
                              std::to_string(kMaxBatchRequests)))};
  }
  replies = std::make_shared<ReplyLine>(true, counters_);
  for (const Json& request : message)
    if (auto reply = handle_request(request, subscription, replies)) replies->add(std::move(*reply));
  return reply_when_complete(std::move(replies));
}

std::optional<std::string> RequestDispatcher::handle_request(const Json& request,
                                                             WatchSubscription& subscription,
                                                             std::shared_ptr<ReplyLine>& line) {
  count(counters_.requests);
  if (!request.is_object())
    return to_text(error(nullptr, rpc_code::kInvalidRequest, "a request must be a JSON object"));
  const auto id_it = request.find("id");
  const bool is_notification = id_it == request.end();
  Json id = nullptr;
  if (!is_notification) {
    if (!id_it->is_string() && !id_it->is_number() && !id_it->is_null())
      return to_text(
          error(nullptr, rpc_code::kInvalidRequest, "'id' must be a string, number or null"));
    id = *id_it;
  }
  const auto version = request.find("jsonrpc");
  if (version == request.end() || *version != "2.0")
    return to_text(error(id, rpc_code::kInvalidRequest, "'jsonrpc' must be \"2.0\""));
  const auto method = request.find("method");
  if (method == request.end() || !method->is_string())
    return to_text(error(id, rpc_code::kInvalidRequest, "'method' must be a string"));

  std::string reply;
  const auto params = request.find("params");
  if (params != request.end() && !params->is_object()) {
    reply = to_text(error(id, rpc_code::kInvalidParams, "'params' must be an object"));
  } else {
    const std::string& name = method->get_ref<const std::string&>();
    const Json no_params;
    const Json& arguments = params == request.end() ? no_params : *params;
    if (handler_.answers_later(name)) {
      if (!line) line = std::make_shared<ReplyLine>(false, counters_);
      const LateReply late = line->add_later(id, is_notification);
      catching_rpc_errors([&] { handler_.call_later(name, arguments, late); },
                          [&](const RpcError& e) { late(e); });
      return std::nullopt;
    }
    reply = catching_rpc_errors(
        [&] { return result_reply_text(id, invoke(name, arguments, subscription)); },
        [&](const RpcError& e) { return to_text(error(id, e.code(), e.what())); });
  }
  if (is_notification) return std::nullopt;
  return reply;
}

std::string RequestDispatcher::invoke(const std::string& method, const Json& params,
                                      WatchSubscription& subscription) {
  if (method == "watch") {
    subscription.start(parse_watch_params(params, handler_, options_));
    return to_text(Json{{"watching", true}});
  }
  if (method == "unwatch") {
    subscription.stop();
    return to_text(Json{{"watching", false}});
  }
  if (auto text = handler_.call_text(method, params)) return std::move(*text);
  return to_text(handler_.call(method, params));
}

}  // namespace imucal::api
