// The one exception type for configuration, usage and input errors found at start-up or while
// reading a file. Its message names the file, key, line or byte offset it is about.
// main() turns it into exit code 2 (usage/configuration) or 1 (runtime input failure).
#pragma once

#include <stdexcept>
#include <string>

namespace imucal {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file that cannot be opened or parsed (names the file and line).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace imucal
