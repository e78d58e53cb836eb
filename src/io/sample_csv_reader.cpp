#include "io/sample_csv_reader.hpp"

#include <cstring>

#include "imucal/core/error.hpp"
#include "io/csv_column_map.hpp"

namespace imucal::io {

SampleCsvReader::SampleCsvReader(const std::string& path, FileAccess access)
    : path_(path), file_(path, access) {
  data_ = file_.data();
  ready_ = file_.ready(kUtf8Bom.size());
  if (std::string_view(data_, ready_).substr(0, kUtf8Bom.size()) == kUtf8Bom) {
    offset_ = kUtf8Bom.size();
  }
  std::string_view header;
  if (!next_line(header)) {
    throw InputError(path + ": empty file, expected a header line");
  }
  columns_ = CsvColumnMap::from_header(header, path + ":" + std::to_string(line_number_));
  first_row_offset_ = offset_;
  first_row_line_ = line_number_;
}

void SampleCsvReader::rewind() {
  offset_ = first_row_offset_;
  line_number_ = first_row_line_;
}

bool SampleCsvReader::wait_beyond(std::size_t offset) {
  if (offset < ready_) return true;
  if (file_.complete()) return false;
  ready_ = file_.ready(offset + 1);
  return offset < ready_;
}

bool SampleCsvReader::next_line(std::string_view& line) {
  while (wait_beyond(offset_)) {
    const char* const start = data_ + offset_;
    const std::size_t left = ready_ - offset_;
    const void* newline = std::memchr(start, '\n', left);
    if (newline == nullptr && !file_.complete()) {
      // the line goes on beyond what is read so far
      ready_ = file_.ready(ready_ + 1);
      continue;
    }
    const std::size_t length =
        newline != nullptr ? static_cast<std::size_t>(static_cast<const char*>(newline) - start)
                           : left;
    offset_ += newline != nullptr ? length + 1 : length;
    ++line_number_;

    std::size_t content = length;
    if (content > 0 && start[content - 1] == '\r') --content;
    // Blank lines, also those holding only spaces, are skipped.
    std::size_t i = 0;
    while (i < content && (start[i] == ' ' || start[i] == '\t')) ++i;
    if (i == content) continue;
    line = std::string_view(start, content);
    return true;
  }
  return false;
}

bool SampleCsvReader::next(ImuSample& out) {
  std::string_view line;
  if (!next_line(line)) return false;
  if (!columns_.parse_row(line, out, error_)) {
    throw InputError(path_ + ":" + std::to_string(line_number_) + ": " + error_);
  }
  return true;
}

SampleCsvReader::Row SampleCsvReader::try_next(ImuSample& out) {
  std::string_view line;
  if (!next_line(line)) return Row::kEnd;
  if (columns_.parse_row(line, out, error_)) return Row::kSample;
  last_error_ = path_ + ":" + std::to_string(line_number_) + ": " + error_;
  return Row::kMalformed;
}

double SampleCsvReader::progress() const {
  const std::size_t size = file_.expected_size();
  if (size == 0) return 1.0;
  return static_cast<double>(offset_) / static_cast<double>(size);
}

}  // namespace imucal::io
