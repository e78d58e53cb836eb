// Hands the latest value from one writer thread to one reader thread without either ever
// waiting for the other: three slots, the writer fills its own and swaps it with the shared
// one; the reader swaps the shared one with its own when something new is there. Values the
// reader did not pick up in time are overwritten (latest wins). No allocation after
// construction beyond what T's copy assignment does.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

namespace imucal {

template <typename T>
class TripleBuffer {
 public:
  TripleBuffer() = default;
  // Sets every slot; only before the buffer is shared between the two threads.
  void fill(const T& value) { slots_.fill(value); }

  // writer thread: the slot to fill, then publish()
  T& write_slot() { return slots_[write_]; }
  void publish() {
    const std::uint8_t previous = shared_.exchange(static_cast<std::uint8_t>(write_ | kFresh),
                                                   std::memory_order_acq_rel);
    write_ = previous & kIndexMask;
  }

  // reader thread: true when a value newer than the last one read was published; `out()` is
  // then the newest value (and stays valid until the next call)
  bool take() {
    if ((shared_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    const std::uint8_t previous = shared_.exchange(read_, std::memory_order_acq_rel);
    read_ = previous & kIndexMask;
    return true;
  }
  const T& out() const { return slots_[read_]; }

 private:
  static constexpr std::uint8_t kFresh = 0x4;
  static constexpr std::uint8_t kIndexMask = 0x3;

  std::array<T, 3> slots_{};
  std::uint8_t write_ = 0;           // writer's own slot
  std::uint8_t read_ = 1;            // reader's own slot
  std::atomic<std::uint8_t> shared_{2};  // the third slot, plus the fresh flag
};

}  // namespace imucal
