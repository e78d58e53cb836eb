// Runs a function on the thread that runs an io_context and waits for its result, so that a
// test thread can reach objects that live on that thread.
#pragma once

#include <future>
#include <type_traits>

#include "core/asio.hpp"

namespace imucal::test_support {

template <typename F>
auto run_on_io(asio::io_context& io, F f) -> std::invoke_result_t<F> {
  std::packaged_task<std::invoke_result_t<F>()> task(std::move(f));
  auto result = task.get_future();
  asio::post(io, [&task] { task(); });
  return result.get();
}

}  // namespace imucal::test_support
