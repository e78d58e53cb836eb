// The text of the server's messages: one JSON value per line, compact, LF-terminated.
// Threading: none (pure functions).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace imucal::api {

// The serialisation every message of the server uses: compact, one line, LF-terminated;
// invalid UTF-8 in strings is replaced rather than thrown.
std::string to_line(const nlohmann::json& message);
// The same without the line end.
std::string to_text(const nlohmann::json& message);
// {"jsonrpc":"2.0","id":id,"error":{"code":code,"message":message}}
nlohmann::json error_reply(const nlohmann::json& id, int code, const std::string& message);
// {"id":id,"jsonrpc":"2.0","result":result} as text, from `result` already written as compact
// JSON text, with room reserved for the line end.
std::string result_reply_text(const nlohmann::json& id, std::string_view result);

}  // namespace imucal::api
