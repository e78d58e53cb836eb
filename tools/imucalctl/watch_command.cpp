#include "watch_command.hpp"

#include <signal.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <vector>

#include "guidance_view.hpp"
#include "views.hpp"

namespace imucal::ctl {
namespace {

using Clock = std::chrono::steady_clock;
using Json = nlohmann::json;

constexpr std::chrono::milliseconds kStatusPeriod{1000};
constexpr std::chrono::milliseconds kRedrawPeriod{100};

volatile sig_atomic_t g_interrupted = 0;

void on_signal(int) { g_interrupted = 1; }

void install_signal_handlers() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: poll() returns EINTR
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

void write_out(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
}

// What the terminal view shows: the latest of everything, per device.
class WatchView {
 public:
  void on_calibration(const Json& c) {
    if (c.is_object() && c.contains("device") && c["device"].is_string())
      calibrations_[c["device"].get<std::string>()] = c;
  }
  void on_sample(const Json& s) {
    if (s.is_object() && s.contains("device") && s["device"].is_string())
      samples_[s["device"].get<std::string>()] = s;
  }
  void on_status(const std::vector<Json>& devices) {
    statuses_.clear();
    for (const Json& d : devices) statuses_[d["name"].get<std::string>()] = d;
  }

  std::string render() const {
    std::map<std::string, bool> names;
    for (const auto& [name, _] : statuses_) names[name] = true;
    for (const auto& [name, _] : calibrations_) names[name] = true;
    std::string out = "imucalctl watch (Ctrl-C to quit)\n";
    if (names.empty()) out += "waiting for data...\n";
    for (const auto& [name, _] : names) {
      out += "\n";
      const auto st = statuses_.find(name);
      out += name + "  " + (st != statuses_.end() ? device_rates(st->second) : "-") + "\n";
      const auto c = calibrations_.find(name);
      if (c != calibrations_.end()) {
        out += "  " + calibration_header(c->second, false);
        out += calibration_axes(c->second, "  ");
        out += calibration_guidance(c->second, "  ");
      }
      const auto s = samples_.find(name);
      if (s != samples_.end()) out += "  " + sample_line(s->second) + "\n";
    }
    return out;
  }

 private:
  std::map<std::string, Json> calibrations_;
  std::map<std::string, Json> samples_;
  std::map<std::string, Json> statuses_;
};

// The devices of a status result that the watch is about (all, or the one named).
std::vector<Json> watched_devices(const Json& status, const std::optional<std::string>& device) {
  std::vector<Json> devices;
  if (!status.is_object() || !status.contains("devices") || !status["devices"].is_array())
    return devices;
  for (const Json& d : status["devices"]) {
    if (!d.is_object() || !d.contains("name") || !d["name"].is_string()) continue;
    if (device && d["name"].get<std::string>() != *device) continue;
    devices.push_back(d);
  }
  return devices;
}

std::size_t terminal_columns() {
  winsize size{};
  if (::ioctl(STDOUT_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 1) return size.ws_col - 1u;
  return 200;
}

// The first `columns` code points of UTF-8 text.
std::string cut_to_width(const std::string& line, std::size_t columns) {
  std::size_t seen = 0;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if ((static_cast<unsigned char>(line[i]) & 0xC0) == 0x80) continue;
    if (seen++ == columns) return line.substr(0, i);
  }
  return line;
}

// Redraws in place: back to the first line of the previous frame, each line cleared.
class TerminalPainter {
 public:
  void paint(const std::string& frame) {
    std::string out;
    if (lines_ > 0) out += "\r\x1b[" + std::to_string(lines_) + "A";
    // Lines are cut to the terminal's width so that none wraps and the count stays right.
    const std::size_t width = terminal_columns();
    std::size_t lines = 0;
    std::size_t start = 0;
    while (start < frame.size()) {
      const std::size_t end = frame.find('\n', start);
      const std::size_t stop = end == std::string::npos ? frame.size() : end;
      out += cut_to_width(frame.substr(start, stop - start), width) + "\x1b[K\n";
      ++lines;
      start = stop + 1;
    }
    out += "\x1b[J";
    lines_ = lines;
    write_out(out);
  }

 private:
  std::size_t lines_ = 0;
};

}  // namespace

int run_watch(client::Client& client, const WatchOptions& options) {
  Json params = Json::object();
  if (options.device) params["device"] = *options.device;
  if (options.rate_hz) params["rate_hz"] = *options.rate_hz;
  params["streams"] = options.samples ? Json{"calibration", "sample"} : Json{"calibration"};
  client.call("watch", params);

  install_signal_handlers();
  const bool terminal = !options.json && ::isatty(STDOUT_FILENO) == 1;
  const bool poll_status = !options.json;
  WatchView view;
  TerminalPainter painter;
  long status_id = 0;  // the status request in flight (ids start at 1)
  Clock::time_point next_status = Clock::now();
  Clock::time_point next_redraw = Clock::now();
  bool dirty = terminal;

  while (g_interrupted == 0) {
    const Clock::time_point now = Clock::now();
    if (poll_status && status_id == 0 && now >= next_status) {
      status_id = client.send_request("status");
      next_status = now + kStatusPeriod;
    }
    if (dirty && now >= next_redraw) {
      painter.paint(view.render());
      dirty = false;
      next_redraw = now + kRedrawPeriod;
    }
    Clock::time_point wake = poll_status ? next_status : now + kStatusPeriod;
    if (dirty && next_redraw < wake) wake = next_redraw;
    const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(wake - now).count();
    const std::optional<Json> message = client.next_message(static_cast<int>(std::max<long long>(wait, 0) + 1));
    if (!message) continue;
    if (message->contains("method") && (*message)["method"].is_string()) {
      const std::string method = (*message)["method"].get<std::string>();
      const Json& data = message->contains("params") ? (*message)["params"] : Json();
      if (options.json) {
        write_out(message->dump() + "\n");
      } else if (terminal) {
        if (method == "calibration") view.on_calibration(data);
        if (method == "sample") view.on_sample(data);
        dirty = true;
      } else if (method == "calibration") {
        write_out(calibration_line(data) + "\n");
      } else if (method == "sample") {
        write_out(sample_line(data) + "\n");
      }
    } else if (status_id != 0 && message->contains("id") && (*message)["id"] == status_id) {
      status_id = 0;
      const std::vector<Json> devices = watched_devices(client::result_of(*message), options.device);
      if (terminal) {
        view.on_status(devices);
        dirty = true;
      } else {
        for (const Json& d : devices) write_out(status_line(d) + "\n");
      }
    }
  }
  return 0;
}

}  // namespace imucal::ctl
