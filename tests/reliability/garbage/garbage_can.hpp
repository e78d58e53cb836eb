// CAN garbage, shared by the SocketCAN records and the candump lines: identifiers outside the
// layout, and frames as the records a socket reads.
#pragma once

#include <cstring>

#include "protocol/can_encoder.hpp"
#include "protocol/can_frame.hpp"
#include "protocol/can_layout.hpp"

#include "garbage_support.hpp"

namespace imucal::garbage {

// Our encoder of the layout both CAN cases feed (Bosch MM7.10); its layout() is the decoders'.
inline p::CanEncoder mm7_encoder() { return p::CanEncoder(p::CanLayout::load("bosch-mm7")); }

// Sample k of a case, and in `frames` what our encoder makes of it (one frame a layout message).
inline ImuSample encoded_sample(const p::CanEncoder& encoder, Rng& rng, int k, std::vector<p::CanFdFrame>& frames) {
  ImuSample s = make_sample(rng, k);
  s.present = encoder.layout().sensors;
  frames.clear();
  encoder.encode(s, static_cast<std::uint32_t>(k), frames);
  return s;
}

inline bool is_layout_id(const p::CanLayout& layout, std::uint32_t id, bool extended) {
  for (const auto& msg : layout.messages) {
    if (msg.id == id && msg.extended == extended) return true;
  }
  return false;
}

// A frame id (with EFF flag) that the layout does not know.
inline std::uint32_t foreign_can_id(Rng& rng, const p::CanLayout& layout) {
  for (;;) {
    const bool extended = rng.one_in(3);
    const auto id = static_cast<std::uint32_t>(rng.next() & (extended ? p::kCanEffMask : p::kCanSffMask));
    if (!is_layout_id(layout, id, extended)) return extended ? id | p::kCanEffFlag : id;
  }
}

inline Bytes can_record(const p::CanFdFrame& f, bool fd) {
  Bytes r;
  if (fd) {
    r.resize(p::kCanFdMtu);
    std::memcpy(r.data(), &f, p::kCanFdMtu);
  } else {
    p::CanFrame c;
    c.can_id = f.can_id;
    c.len = f.len;
    std::memcpy(c.data, f.data, p::kCanMaxDataBytes);
    r.resize(p::kCanMtu);
    std::memcpy(r.data(), &c, p::kCanMtu);
  }
  return r;
}

}  // namespace imucal::garbage
