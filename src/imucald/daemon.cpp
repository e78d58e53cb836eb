#include "daemon.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <optional>

#include "api/rpc_server.hpp"
#include "core/asio.hpp"
#include "daemon/daemon_api.hpp"
#include "daemon/device_manager.hpp"
#include "daemon/state_dir_lock.hpp"
#include "daemon/worker.hpp"
#include "imucal/core/error.hpp"
#include "imucal/filter/calibration.hpp"
#include "service/listen_fds.hpp"
#include "service/service_notifier.hpp"
#include "service/watchdog_feeder.hpp"
#include "transport/wake_grid.hpp"

namespace imucal::imucald {

namespace {
// Without watching clients, snapshots are still taken this often (ended replays, status).
constexpr std::chrono::milliseconds kIdlePollPeriod{100};
constexpr std::chrono::seconds kStatusLinePeriod{10};

std::chrono::steady_clock::duration period_of(double rate_hz) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / rate_hz));
}
}  // namespace

class Daemon::Impl {
 public:
  Impl(std::filesystem::path config_path, daemon::DaemonConfig config)
      : config_path_(std::move(config_path)),
        config_(std::move(config)),
        signals_(io_, SIGTERM, SIGINT, SIGHUP),
        worker_(config_.rate_hz),
        devices_(io_, worker_, config_),
        api_(devices_, worker_, [this] { return server_ ? server_->stats() : api::ServerStats{}; }),
        poll_timer_(io_),
        save_timer_(io_),
        status_timer_(io_) {}

  // The set-up steps of daemon.hpp, in order; shut_down() takes them down in reverse.
  int run() {
    state_lock_.emplace(config_.state_dir);  // 1: before anything another daemon could disturb
    devices_.build();                        // 2: a device that cannot be made fails here
    set_up_server();                         // 3: clients can connect from here on
    watchdog_.emplace(notifier_);            // 4
    worker_.set_tick_observer([this](bool met) { watchdog_->tick(met); });
    follow_watchers();
    worker_.follow_wake_grid();
    worker_.start();                         // 5
    devices_.start();                        // 6
    wait_for_signal();                       // 7
    schedule_poll();
    schedule_save();
    schedule_status_line();
    notifier_.ready(status_line());
    spdlog::info("imucald ready: {} device(s), worker at {} Hz, socket {}", config_.devices.size(),
                 config_.rate_hz, socket_description_);
    io_.run();
    return exit_code_;
  }

 private:
  void set_up_server() {
    api::ServerOptions options;
    options.max_clients = config_.socket.max_clients;
    options.max_queued_messages = config_.socket.max_queued_messages;
    options.stall_timeout = std::chrono::milliseconds(
        static_cast<std::int64_t>(config_.socket.stall_timeout_s * 1000.0));
    options.max_watch_rate_hz = config_.rate_hz;
    server_ = std::make_unique<api::RpcServer>(io_, api_, options);

    auto passed = service::listen_fds_by_name();
    if (const auto it = passed.find(service::kUnixSocketFdName); it != passed.end()) {
      server_->adopt_unix_listener(it->second);
      socket_description_ = "(socket activation)";
      passed.erase(it);
    } else {
      std::error_code ec;
      std::filesystem::create_directories(std::filesystem::path(config_.socket.path).parent_path(), ec);
      server_->listen_unix(config_.socket.path, config_.socket.mode);
      socket_description_ = config_.socket.path;
    }
    if (const auto it = passed.find(service::kTcpSocketFdName); it != passed.end()) {
      ::close(it->second);  // TCP is configured in the file, not by a socket unit
      passed.erase(it);
    }
    for (const auto& [name, fd] : passed) {
      spdlog::warn("ignoring a passed socket named \"{}\"", name);
      ::close(fd);
    }
    if (!config_.socket.tcp.empty()) {
      server_->listen_tcp(config_.socket.tcp);
      socket_description_ += " and tcp " + config_.socket.tcp;
    }
  }

  void wait_for_signal() {
    signals_.async_wait([this](const asio_error_code& ec, int signal) {
      if (ec) return;
      if (signal == SIGHUP) {
        reload();
        wait_for_signal();
        return;
      }
      spdlog::info("{}: shutting down", signal == SIGTERM ? "SIGTERM" : "SIGINT");
      shut_down();
    });
  }

  void reload() {
    spdlog::info("SIGHUP: reloading {}", config_path_.string());
    try {
      daemon::DaemonConfig fresh = daemon::load_daemon_config(config_path_);
      if (daemon::to_json(fresh.socket) != daemon::to_json(config_.socket) || fresh.rate_hz != config_.rate_hz)
        spdlog::warn("socket and rate_hz changes take effect at the next start");
      devices_.apply(fresh);
      config_.devices = fresh.devices;
      config_.state_save_interval_s = fresh.state_save_interval_s;
      spdlog::set_level(spdlog::level::from_str(fresh.log_level));
      notifier_.status(status_line());
    } catch (const std::exception& e) {
      spdlog::error("reload failed, the running configuration stays: {}", e.what());
    }
  }

  void shut_down() {
    notifier_.stopping("shutting down, saving state");  // 7: no more signals and timers
    signals_.cancel();
    poll_timer_.cancel();
    save_timer_.cancel();
    status_timer_.cancel();
    devices_.stop_readers();  // 6
    worker_.stop();           // 5, then the last snapshots and the state files
    devices_.poll({});
    try {
      const auto files = devices_.save(std::nullopt, daemon::DeviceManager::SaveWhen::now);
      spdlog::info("state saved: {} file(s)", files.size());
    } catch (const std::exception& e) {
      spdlog::error("state not saved: {}", e.what());
      exit_code_ = 1;
    }
    if (server_) server_->close();  // 3; the devices (2) and the lock (1) go with the daemon
    io_.stop();
  }

  // Snapshots are taken at the highest rate a client watches at (at most the worker rate), or
  // at kIdlePollPeriod when nobody watches; notifications are built only for watched streams.
  double watched_rate_hz() const {
    double rate = 0.0;
    for (const auto& name : devices_.names())
      rate = std::max({rate, server_->watch_rate_hz("calibration", name),
                       server_->watch_rate_hz("sample", name)});
    return std::min(rate, config_.rate_hz);
  }

  // The wake grid's period (transport/wake_grid.hpp) is the period of the fastest watched
  // stream: serial reads, replay pacing and the worker then wake no more often than some
  // client needs fresh data (clamped to [one tick, kMaxWakeGridPeriod]).
  void follow_watchers() {
    const double rate_hz = watched_rate_hz();
    transport::set_wake_grid_period(rate_hz > 0.0 ? std::chrono::nanoseconds(period_of(rate_hz))
                                                  : transport::kMaxWakeGridPeriod);
  }

  void schedule_poll() {
    follow_watchers();
    const double rate_hz = watched_rate_hz();
    const std::chrono::steady_clock::duration idle = kIdlePollPeriod;
    const auto period = rate_hz > 0.0 ? std::min(period_of(rate_hz), idle) : idle;
    // On an absolute schedule, and on the wake grid, which the readers' wake-ups fall on too.
    const auto now = std::chrono::steady_clock::now();
    next_poll_ = std::max(next_poll_ + period, now);
    poll_timer_.expires_at(period >= transport::wake_grid_period()
                               ? transport::wake_point_at_or_after(next_poll_)
                               : next_poll_);
    poll_timer_.async_wait([this](const asio_error_code& ec) {
      if (ec) return;
      publish_snapshots();
      schedule_poll();
    });
  }

  void publish_snapshots() {
    devices_.poll([&](const transport::DeviceConfig& device, const daemon::DeviceSnapshot& snapshot) {
      if (server_->watch_rate_hz("calibration", device.name) > 0.0)
        server_->publish_text("calibration", device.name,
                              filter::to_json_text(snapshot.calibration));
      if (snapshot.last_sample.present != 0 && server_->watch_rate_hz("sample", device.name) > 0.0)
        server_->publish("sample", device.name, daemon::sample_notification(device.name, snapshot));
    });
  }

  void schedule_save() {
    if (config_.state_save_interval_s <= 0.0) return;
    save_timer_.expires_after(period_of(1.0 / config_.state_save_interval_s));
    save_timer_.async_wait([this](const asio_error_code& ec) {
      if (ec) return;
      devices_.save_in_background();  // outcomes reach `status` and the log when written
      schedule_save();
    });
  }

  void schedule_status_line() {
    status_timer_.expires_after(kStatusLinePeriod);
    status_timer_.async_wait([this](const asio_error_code& ec) {
      if (ec) return;
      notifier_.status(status_line());
      schedule_status_line();
    });
  }

  std::string status_line() const {
    const auto stats = worker_.stats();
    const auto devices = devices_.summary();
    return std::to_string(devices.connected) + "/" + std::to_string(devices.devices) +
           " devices connected, " + std::to_string(devices.converged) + " converged, worker " +
           std::to_string(static_cast<int>(stats.rate_hz + 0.5)) + " Hz, " +
           std::to_string(stats.overruns) + " overruns";
  }

  std::filesystem::path config_path_;
  daemon::DaemonConfig config_;
  service::ServiceNotifier notifier_;
  std::optional<service::WatchdogFeeder> watchdog_;
  std::optional<daemon::StateDirLock> state_lock_;
  asio::io_context io_;
  asio::signal_set signals_;
  daemon::Worker worker_;
  daemon::DeviceManager devices_;
  daemon::DaemonApi api_;
  std::unique_ptr<api::RpcServer> server_;
  asio::steady_timer poll_timer_;
  std::chrono::steady_clock::time_point next_poll_{};
  asio::steady_timer save_timer_;
  asio::steady_timer status_timer_;
  std::string socket_description_;
  int exit_code_ = 0;
};

Daemon::Daemon(std::filesystem::path config_path, daemon::DaemonConfig config)
    : impl_(std::make_unique<Impl>(std::move(config_path), std::move(config))) {}

Daemon::~Daemon() = default;

int Daemon::run() { return impl_->run(); }

}  // namespace imucal::imucald
