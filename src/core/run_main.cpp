#include "core/run_main.hpp"

#include <cstdio>
#include <exception>
#include <string>

#include "imucal/core/error.hpp"

namespace imucal {

int run_main(const MainReporting& reporting, const std::function<int()>& body) {
  const auto say = [&](std::string_view message) {
    if (reporting.report) {
      reporting.report(message);
      return;
    }
    std::fprintf(stderr, "%.*s: %.*s\n", static_cast<int>(reporting.program.size()),
                 reporting.program.data(), static_cast<int>(message.size()), message.data());
  };
  try {
    return body();
  } catch (const UsageError& e) {
    say(e.what());
    if (!reporting.usage.empty())
      std::fprintf(stderr, "%.*s", static_cast<int>(reporting.usage.size()), reporting.usage.data());
    return 2;
  } catch (const ConfigError& e) {
    say(e.what());
    return 2;
  } catch (const AmbiguousInputError& e) {
    say(e.what());
    return 2;
  } catch (const std::exception& e) {
    say(e.what());
    return 1;
  }
}

}  // namespace imucal
