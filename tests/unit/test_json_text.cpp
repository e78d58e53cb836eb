// Strict JSON text parsing for configuration files and requests: what the JSON parser alone
// would accept wrongly (a NUL byte and what follows it), cannot represent (1e400) or would
// build into a value too deep to copy safely is refused, with where it happened.
#include <gtest/gtest.h>

#include <string>

#include "core/json_text.hpp"

namespace {
using imucal::JsonTextError;
using imucal::parse_json_text;

JsonTextError error_of(const std::string& text, int max_depth = 8) {
  try {
    (void)parse_json_text(text, max_depth);
  } catch (const JsonTextError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted: " << text;
  return JsonTextError(JsonTextError::Kind::syntax, 0, "");
}

std::string nested_arrays(int depth) { return std::string(depth, '[') + std::string(depth, ']'); }
}  // namespace

TEST(json_text, a_valid_document_within_the_depth_parses_unchanged) {
  const auto value = parse_json_text(R"({"a": [1, {"b": [2.5, "x"]}], "c": null})", 4);
  EXPECT_EQ(value["a"][1]["b"][0], 2.5);
  EXPECT_EQ(parse_json_text(nested_arrays(8), 8).dump(), nested_arrays(8));
}

TEST(json_text, a_nul_byte_is_refused_at_its_offset_even_after_a_complete_value) {
  const auto e = error_of(std::string("{\"a\": 1}\0{", 10));
  EXPECT_EQ(e.kind(), JsonTextError::Kind::syntax);
  EXPECT_EQ(e.byte(), 9u);
}

TEST(json_text, syntax_errors_carry_the_byte_and_numbers_beyond_a_double_are_refused) {
  EXPECT_EQ(error_of(R"({"a": })").byte(), 7u);
  const auto huge = error_of(R"({"a": 1e400})");
  EXPECT_EQ(huge.kind(), JsonTextError::Kind::syntax);
  EXPECT_NE(std::string(huge.what()).find("out of range"), std::string::npos) << huge.what();
}

TEST(json_text, too_deep_a_value_is_refused_naming_where_the_limit_was_crossed) {
  const auto in_member = error_of(R"({"devices": [{"name": "a"}, {"options": )" +
                                  nested_arrays(100) + "}]}");
  EXPECT_EQ(in_member.kind(), JsonTextError::Kind::too_deep);
  EXPECT_EQ(std::string(in_member.what()).rfind("devices[1].options[0]", 0), 0u) << in_member.what();
  const auto at_top = error_of(nested_arrays(100000));
  EXPECT_EQ(std::string(at_top.what()).rfind("top level", 0), 0u) << at_top.what();
}

TEST(json_text, brackets_inside_strings_do_not_count_towards_the_depth) {
  const auto value = parse_json_text(R"({"a": "[[[[{{{{\"[[[[", "b": ["]]]]"]})", 2);
  EXPECT_EQ(value["a"], "[[[[{{{{\"[[[[");
  EXPECT_EQ(value["b"][0], "]]]]");
}

TEST(json_text, a_syntax_error_is_reported_at_its_byte_whether_or_not_the_text_is_too_deep) {
  for (const int depth : {4, 20}) {
    const auto e = error_of(nested_arrays(depth) + "x", 8);
    EXPECT_EQ(e.kind(), JsonTextError::Kind::syntax) << depth;
    EXPECT_EQ(e.byte(), static_cast<std::size_t>(2 * depth + 1)) << depth;
  }
}
