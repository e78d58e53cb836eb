// run_main: the exit codes and messages every program gives for what its body throws.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "imucal/core/error.hpp"
#include "core/run_main.hpp"

namespace imucal {
namespace {

struct Outcome {
  int code;
  std::string stderr_text;
};

Outcome run(const std::function<int()>& body, std::string_view usage = "usage: prog ARG\n") {
  testing::internal::CaptureStderr();
  const int code = run_main({"prog", usage, nullptr}, body);
  return {code, testing::internal::GetCapturedStderr()};
}

TEST(run_main, a_body_that_returns_gives_its_own_code_and_prints_nothing) {
  // GIVEN bodies that return 0 and 3  WHEN run  THEN those are the exit codes, with no message
  EXPECT_EQ(run([] { return 0; }).code, 0);
  const Outcome three = run([] { return 3; });
  EXPECT_EQ(three.code, 3);
  EXPECT_EQ(three.stderr_text, "");
}

TEST(run_main, what_the_user_must_change_exits_2) {
  // GIVEN a bad configuration value  WHEN it is thrown  THEN exit 2, the message, no usage
  const Outcome config = run([]() -> int { throw ConfigError("filter.method: unknown \"x\""); });
  EXPECT_EQ(config.code, 2);
  EXPECT_EQ(config.stderr_text, "prog: filter.method: unknown \"x\"\n");
  // GIVEN a capture whose protocol must be named  THEN exit 2 too
  const Outcome ambiguous = run([]() -> int { throw AmbiguousInputError("a.bin: which protocol?"); });
  EXPECT_EQ(ambiguous.code, 2);
  EXPECT_EQ(ambiguous.stderr_text, "prog: a.bin: which protocol?\n");
  // GIVEN a bad command line  THEN exit 2 and the usage after the message
  const Outcome usage = run([]() -> int { throw UsageError("--rate: must be positive"); });
  EXPECT_EQ(usage.code, 2);
  EXPECT_EQ(usage.stderr_text, "prog: --rate: must be positive\nusage: prog ARG\n");
}

TEST(run_main, failed_inputs_and_system_calls_exit_1) {
  const std::vector<std::function<int()>> bodies = {
      []() -> int { throw InputError("a.csv:3: not a number"); },
      []() -> int { throw std::system_error(std::make_error_code(std::errc::permission_denied), "bind"); },
      []() -> int { throw std::runtime_error("out of luck"); },
  };
  for (const auto& body : bodies) {
    const Outcome o = run(body);
    EXPECT_EQ(o.code, 1) << o.stderr_text;
    EXPECT_EQ(o.stderr_text.rfind("prog: ", 0), 0u) << o.stderr_text;
    EXPECT_EQ(o.stderr_text.find("usage"), std::string::npos) << o.stderr_text;
  }
}

TEST(run_main, a_reporter_receives_the_message_instead_of_stderr) {
  std::string reported;
  testing::internal::CaptureStderr();
  const int code = run_main({"prog", {}, [&](std::string_view m) { reported = m; }},
                            []() -> int { throw InputError("state_dir: read-only"); });
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(code, 1);
  EXPECT_EQ(reported, "state_dir: read-only");
}

TEST(run_main, parse_command_line_makes_configuration_errors_usage_errors) {
  // GIVEN a parser that throws a ConfigError  THEN it arrives as a UsageError
  EXPECT_THROW(parse_command_line([]() -> int { throw ConfigError("--x: unknown option"); }),
               UsageError);
  // GIVEN other errors  THEN they pass unchanged; a value passes through
  EXPECT_THROW(parse_command_line([]() -> int { throw InputError("a.csv: missing"); }), InputError);
  EXPECT_EQ(parse_command_line([] { return 7; }), 7);
}

}  // namespace
}  // namespace imucal
