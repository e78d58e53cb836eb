// Who is on a MAVLink link, and whose frames fail their checksum: verified frames and checksum
// failures per component (system id, component id), and failures per message id of each, so
// that one noisy neighbour (a companion computer sending shortened messages) is visible as what
// it is rather than as damage to the link. Fixed storage; what does not fit is counted as
// "other". A checksum failure on line noise has a random header, so noise spreads thinly over
// many entries while a real sender's failures gather in one; only verified frames make a
// component, so noise cannot take the places of real senders.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include <nlohmann/json_fwd.hpp>

namespace imucal::protocol {

class MavlinkLinkTally {
 public:
  static constexpr std::size_t kComponents = 32;
  static constexpr std::size_t kFailureKinds = 64;

  void verified(std::uint8_t sysid, std::uint8_t compid) noexcept;
  void checksum_failed(std::uint8_t sysid, std::uint8_t compid, std::uint32_t msgid) noexcept;
  void clear() noexcept { *this = MavlinkLinkTally{}; }

  // [{"sysid", "compid", "frames", "checksum_errors", "checksum_errors_by_message":
  // {"MSGID": n, ...}}]: components with verified frames, most traffic first; then headers
  // that only ever failed (frames 0), most failures first; then {"other_checksum_errors"} for
  // failures that fitted nowhere.
  nlohmann::json to_json() const;

 private:
  struct Component {
    std::uint8_t sysid = 0, compid = 0;
    std::uint64_t frames = 0;
    std::uint64_t checksum_errors = 0;
  };
  struct Failure {
    std::uint8_t sysid = 0, compid = 0;
    std::uint32_t msgid = 0;
    std::uint64_t count = 0;
  };

  Component* component(std::uint8_t sysid, std::uint8_t compid, bool create) noexcept;

  std::array<Component, kComponents> components_{};
  std::size_t component_count_ = 0;
  std::array<Failure, kFailureKinds> failures_{};
  std::size_t failure_count_ = 0;
  std::uint64_t other_failures_ = 0;
};

}  // namespace imucal::protocol
