// The shared half of the readers whose device delivers one record per read — a hidraw report,
// a struct can_frame/canfd_frame — through a file descriptor: either one they open (open_fd)
// or one inherited from the parent process (`fd` in the configuration), which cannot be
// reopened once it reaches EOF. See reader.hpp for the lifecycle.
#pragma once

#include <array>

#include "transport/reader.hpp"

namespace imucal::transport {

class RecordReader : public Reader {
 public:
  using Reader::Reader;
  ~RecordReader() override;

 protected:
  // Opens the device; returns the descriptor (non-blocking) or -1 with `what` set.
  virtual int open_fd(std::string& what, std::error_code& ec) = 0;
  // Called with a freshly opened or inherited descriptor before reading starts.
  virtual void prepare(int /*fd*/) {}
  // How the device is named in messages ("/dev/hidraw3", "can0", "fd 5").
  const std::string& source() const { return source_; }
  void set_source(std::string source) { source_ = std::move(source); }

 private:
  std::error_code open(std::string& what) final;
  void start_reading() final;
  void close() final;
  bool can_reopen() const final { return device().fd < 0; }
  void read_more();

  asio::posix::stream_descriptor descriptor_{io()};
  std::string source_;
  bool inherited_used_ = false;
  std::array<std::uint8_t, 4096> buffer_{};  // larger than any report or canfd_frame (72)
};

}  // namespace imucal::transport
