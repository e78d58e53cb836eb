// An accept loop on one listening socket (Unix or TCP) that hands each accepted connection to
// the server as a protocol-independent socket. Accept errors (e.g. out of file descriptors) are
// logged and retried after a pause rather than spinning.
//
// Lifetime: shared; pending operations hold a shared_ptr, and after close() the callback is
// never called again. Threading: io thread only.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <spdlog/spdlog.h>
#include <string>
#include <type_traits>

#include "core/asio.hpp"

namespace imucal::api {

class Listener {
 public:
  virtual ~Listener() = default;
  virtual void close() = 0;
};

template <typename Protocol>
class BasicListener final : public Listener,
                            public std::enable_shared_from_this<BasicListener<Protocol>> {
 public:
  using Acceptor = typename Protocol::acceptor;
  using OnAccept = std::function<void(asio::generic::stream_protocol::socket)>;

  BasicListener(Acceptor acceptor, std::string name, OnAccept on_accept)
      : acceptor_(std::move(acceptor)),
        retry_timer_(acceptor_.get_executor()),
        name_(std::move(name)),
        on_accept_(std::move(on_accept)) {}

  void start() { do_accept(); }

  void close() override {
    closed_ = true;
    boost::system::error_code ignored;
    acceptor_.close(ignored);
    retry_timer_.cancel();
  }

 private:
  static constexpr std::chrono::milliseconds kRetryDelay{200};

  void do_accept() {
    acceptor_.async_accept([self = this->shared_from_this()](
                               const boost::system::error_code& ec, typename Protocol::socket socket) {
      if (self->closed_) return;
      if (ec) {
        spdlog::warn("api: accept on {} failed: {}", self->name_, ec.message());
        self->retry_timer_.expires_after(kRetryDelay);
        self->retry_timer_.async_wait([self](const boost::system::error_code&) {
          if (!self->closed_) self->do_accept();
        });
        return;
      }
      if constexpr (std::is_same_v<Protocol, asio::ip::tcp>) {
        boost::system::error_code ignored;
        socket.set_option(asio::ip::tcp::no_delay(true), ignored);
      }
      self->on_accept_(asio::generic::stream_protocol::socket(std::move(socket)));
      self->do_accept();
    });
  }

  Acceptor acceptor_;
  asio::steady_timer retry_timer_;
  std::string name_;
  OnAccept on_accept_;
  bool closed_ = false;
};

}  // namespace imucal::api
