// Adapts any callable `void(const ImuSample&)` to a SampleSink (tests, tools, benchmarks).
#pragma once

#include <utility>

#include "protocol/sample_sink.hpp"

namespace imucal::protocol {

template <class Callback>
class FunctionSink final : public SampleSink {
 public:
  explicit FunctionSink(Callback callback) : callback_(std::move(callback)) {}
  void on_sample(const ImuSample& sample) override { callback_(sample); }

 private:
  Callback callback_;
};

}  // namespace imucal::protocol
