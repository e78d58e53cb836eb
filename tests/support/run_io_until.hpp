// Runs an io_context in short slices until a condition holds. The bound only keeps a broken
// component from hanging the suite; no test depends on how fast the machine is.
#pragma once

#include <chrono>
#include <functional>

#include "core/asio.hpp"

namespace imucal::test_support {

inline bool run_io_until(asio::io_context& io, const std::function<bool()>& done,
                         std::chrono::seconds bound = std::chrono::seconds(20)) {
  const auto give_up = std::chrono::steady_clock::now() + bound;
  while (!done()) {
    if (std::chrono::steady_clock::now() > give_up) return false;
    io.restart();
    io.run_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace imucal::test_support
