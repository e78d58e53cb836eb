// Left-aligned text columns for imucalctl's human output.
#pragma once

#include <string>
#include <vector>

namespace imucal::ctl {

class TextTable {
 public:
  explicit TextTable(std::vector<std::string> headers) { rows_.push_back(std::move(headers)); }
  void add_row(std::vector<std::string> cells) { rows_.push_back(std::move(cells)); }
  // Every row on its own line, columns separated by two spaces, no trailing blanks.
  std::string render(const std::string& indent = {}) const;

 private:
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace imucal::ctl
