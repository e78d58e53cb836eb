// Running the imucal program from integration tests: the command line, its exit code, and the
// files it wrote.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

namespace imucal::test_support {

inline const std::string kImucal = std::string(IMUCAL_BINARY_DIR) + "/tools/imucal/imucal";

// Runs `imucal ARGS` through the shell; returns its exit code (-1 if it did not exit).
inline int imucal(const std::string& args) {
  const int status = std::system((kImucal + " " + args).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline int count_lines(const std::string& path) {
  std::ifstream in(path);
  int n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

// The last line of a file, parsed as JSON (null if it is not JSON).
inline nlohmann::json last_json_line(const std::string& path) {
  std::ifstream in(path);
  std::string last;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) last = line;
  }
  return nlohmann::json::parse(last, nullptr, false);
}

}  // namespace imucal::test_support
