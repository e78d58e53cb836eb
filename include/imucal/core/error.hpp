// The exception types for configuration, usage and input errors found at start-up or while
// reading a file. Their messages name the file, key, line or byte offset they are about.
// run_main (run_main.hpp) turns them into exit code 2 (the user must change the command, the
// configuration or what it names) or 1 (an input or the system failed).
#pragma once

#include <stdexcept>
#include <string>

namespace imucal {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A command line that cannot be run: run_main prints the program's usage after the message.
class UsageError : public ConfigError {
 public:
  using ConfigError::ConfigError;
};

// A file that cannot be opened or parsed (names the file and line).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An input that is readable but cannot be used until the user says more, as which protocol a
// capture holds: exit 2, as a configuration error.
class AmbiguousInputError : public InputError {
 public:
  using InputError::InputError;
};

}  // namespace imucal
