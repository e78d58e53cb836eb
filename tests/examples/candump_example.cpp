// candump -l log lines of MM7.10 frames on can0.
#include "can_example.hpp"

#include <cstring>
#include <string>

#include "protocol/candump_record.hpp"

namespace imucal::examples {

namespace {

void write_candump_lines(ExampleStream& e, const ImuSample& s, const std::vector<protocol::CanFdFrame>& frames) {
  for (const auto& f : frames) {
    protocol::CandumpRecord r;
    r.time_ns = 1'700'000'000'000'000'000LL + s.time_ns;
    std::strcpy(r.interface, "can0");
    r.frame = f;
    const std::string line = protocol::format_candump_line(r) + "\n";
    e.bytes.insert(e.bytes.end(), line.begin(), line.end());
  }
}

std::vector<ExampleStream> candump_examples(int samples) {
  return {can_layout_example("Candump", samples, write_candump_lines)};
}

const ExampleRegistration kCandumpExample("candump", candump_examples);

}  // namespace

}  // namespace imucal::examples
