#include "reply_text.hpp"

namespace imucal::api {

std::string to_text(const nlohmann::json& message) {
  return message.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string to_line(const nlohmann::json& message) {
  std::string line = to_text(message);
  line.push_back('\n');
  return line;
}

nlohmann::json error_reply(const nlohmann::json& id, int code, const std::string& message) {
  return nlohmann::json{
      {"jsonrpc", "2.0"}, {"id", id}, {"error", {{"code", code}, {"message", message}}}};
}

std::string result_reply_text(const nlohmann::json& id, std::string_view result) {
  // Spliced: the result may be text already. One allocation, with room for the line end.
  const std::string id_text = to_text(id);
  constexpr std::string_view kIdKey = "{\"id\":";
  constexpr std::string_view kResultKey = ",\"jsonrpc\":\"2.0\",\"result\":";
  std::string reply;
  reply.reserve(kIdKey.size() + id_text.size() + kResultKey.size() + result.size() + 2);
  reply.append(kIdKey).append(id_text).append(kResultKey).append(result).push_back('}');
  return reply;
}

}  // namespace imucal::api
