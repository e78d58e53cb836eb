// libFuzzer target: CSV-line decoder, header from the stream or configured without a time
// column (see fuzz_stream.hpp for the property checked).
#include <memory>

#include "fuzz_stream.hpp"
#include "protocol/csv_line_decoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  imucal::protocol::CsvLineOptions o;
  o.max_line_bytes = 256;
  if (size > 1 && (data[1] & 1)) o.header = "gyr_x_dps,gyr_y_dps,gyr_z_dps,acc_x_g,acc_y_g,acc_z_g";
  imucal::fuzz::check_stream([&] { return std::make_unique<imucal::protocol::CsvLineDecoder>(o); }, data, size);
  return 0;
}
