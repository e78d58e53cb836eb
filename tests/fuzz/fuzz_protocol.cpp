// libFuzzer target built once for every stream protocol of the table that needs no layout:
// tests/fuzz/CMakeLists.txt reads their names off the rows of src/protocol/protocol_table.cpp
// and compiles this file as fuzz_NAME with IMUCAL_FUZZ_PROTOCOL="NAME". The decoder is the one
// the table makes, with one of the option objects tests/fuzz/protocol_options.json lists for
// the protocol (the input's second byte picks one; {} where it lists none), and it must keep
// the property of fuzz_stream.hpp. A new protocol needs nothing here.
#include <cstdlib>
#include <fstream>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "fuzz_stream.hpp"
#include "protocol/protocol_descriptor.hpp"

namespace {

std::vector<nlohmann::json>& option_sets() {
  static std::vector<nlohmann::json> sets;
  return sets;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (imucal::protocol::find_protocol(IMUCAL_FUZZ_PROTOCOL) == nullptr) std::abort();  // not in the table
  std::ifstream in(IMUCAL_FUZZ_OPTIONS_FILE);
  const nlohmann::json all = nlohmann::json::parse(in, nullptr, false);
  if (all.is_discarded()) std::abort();
  if (const auto it = all.find(IMUCAL_FUZZ_PROTOCOL); it != all.end()) {
    for (const nlohmann::json& options : *it) option_sets().push_back(options);
  }
  if (option_sets().empty()) option_sets().push_back(nlohmann::json::object());
  for (const nlohmann::json& options : option_sets()) {
    imucal::protocol::make_decoder(IMUCAL_FUZZ_PROTOCOL, options);  // throws on a wrong key
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<nlohmann::json>& sets = option_sets();
  const nlohmann::json& options = sets[size > 1 ? data[1] % sets.size() : 0];
  imucal::fuzz::check_stream([&] { return imucal::protocol::make_decoder(IMUCAL_FUZZ_PROTOCOL, options); }, data,
                             size);
  return 0;
}
