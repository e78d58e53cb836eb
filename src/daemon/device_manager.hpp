// The configured devices at run time: for each, its reader (io thread), its channel (shared
// with the worker) and the newest snapshot the io thread has taken. Start-up loads state files
// as priors; SIGHUP applies a new device list, touching only devices whose configuration
// changed; save writes state files. Everything the API reports about devices comes from here.
//
// Threading: io thread only (the worker sees channels, never this object). The API's and the
// periodic saves are written by the StateWriter's thread, their outcomes handed back to the io
// thread; only shutdown and a stopping device write on the io thread (SaveWhen::now).
// Failure behaviour: a device whose reader cannot be created (bad layout file, ...) throws
// ConfigError from start()/apply() naming the device; I/O problems while running are states.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/asio.hpp"
#include "daemon/daemon_config.hpp"
#include "daemon/device_channel.hpp"
#include "daemon/worker.hpp"
#include "daemon/state_writer.hpp"
#include "transport/reader.hpp"

namespace imucal::daemon {

class DeviceManager {
 public:
  using SnapshotObserver = std::function<void(const DeviceConfig&, const DeviceSnapshot&)>;

  // `write` writes the StateWriter's jobs (tests put a stand-in here); by default
  // save_state_file.
  DeviceManager(asio::io_context& io, Worker& worker, const DaemonConfig& config,
                StateWriter::WriteFunction write = {});
  ~DeviceManager();

  // Prepares state_dir and builds every configured device: its state file loaded, its reader
  // made but not started. Throws ConfigError naming the device ("devices.NAME: ...").
  void build();
  // The built devices join the worker and their readers start.
  void start();
  // The device list of `config` replaces the current one; unchanged devices keep running
  // undisturbed, removed ones are saved and stopped, added ones start (with their state).
  void apply(const DaemonConfig& config);
  // Readers stop; every device's state is saved. The worker must be stopped first or after.
  void stop_readers();

  // Takes the worker's newest snapshots (call at up to the worker rate); `observer` sees each
  // new one. Also notices replays that ended.
  void poll(const SnapshotObserver& observer);

  bool has(std::string_view name) const;
  // Throws std::out_of_range for an unknown name.
  const DeviceSnapshot& snapshot(std::string_view name) const;
  filter::Calibration calibration(std::string_view name) const;
  std::vector<std::string> names() const;

  void reset(std::string_view name);
  // Sets the device's calibration as its autopilot's parameters (docs/autopilot_parameters.md),
  // composed with those read from it; the result names them. Throws InputError saying what
  // stands in the way: apply not allowed for the device, no PX4 or ArduPilot heard, its
  // parameters not read yet, a calibration that has not converged or cannot be composed.
  nlohmann::json apply(std::string_view name);
  // Writes the state file of one device (or all) on this thread, after any write the
  // StateWriter has under way; returns the paths written. Every device is saved on its own: one
  // that fails never keeps another from saving. Throws InputError naming each device that
  // failed, after the others are written; `status` shows per device the last save and the last
  // failure. Shutdown saves this way.
  // Saves coalesce (SaveWhen::coalesced; save_later and the periodic saves always do): a device
  // whose file already holds its latest snapshot is not written again, nor one written less
  // than kMinSaveInterval ago, so that a flood of save requests costs one write per device and
  // second. SaveWhen::now (shutdown, a device stopped) always writes.
  enum class SaveWhen { coalesced, now };
  static constexpr std::chrono::seconds kMinSaveInterval{1};
  std::vector<std::string> save(std::optional<std::string_view> name, SaveWhen when);
  // What a save did: the state files it names (written, or current already), and when any
  // device failed, the message naming each failure (what save() throws).
  struct SaveOutcome {
    std::vector<std::string> files;
    std::string error;  // empty when every device is saved
  };
  using SaveDone = std::function<void(const SaveOutcome&)>;
  // The API's save: as save(name, SaveWhen::coalesced), but the files are written by the
  // StateWriter's thread, so the io thread never waits for the disk. `done` runs on the io
  // thread once the write of every device named is done, after `status` shows it (at once
  // when no device needs a write). A device has one write queued at a time: a save that finds
  // its latest snapshot queued waits for that write. Throws std::out_of_range for an unknown
  // name.
  void save_later(std::optional<std::string_view> name, SaveDone done);
  // The periodic save: every device whose file does not hold its latest snapshot (coalesced as
  // above) is written by the StateWriter's thread, so the io thread does not wait for the disk.
  // The outcome reaches `status` when the write is done; a failure is logged.
  void save_in_background();

  nlohmann::json status_json() const;   // the "devices" array of `status`
  struct Summary {  // what the service manager's one-line STATUS= counts
    std::size_t devices = 0;
    std::size_t connected = 0;
    std::size_t converged = 0;
  };
  Summary summary() const;
  nlohmann::json devices_json() const;  // the result of `devices`

  struct SaveRecord {  // the device's state file: its last save and its last failure
    double saved_unix_s = 0.0;  // 0 = not saved since start
    double failed_unix_s = 0.0;
    std::string error;  // empty once a save succeeds again
    std::uint64_t writes = 0;           // files written since start
    std::uint64_t saved_sequence = 0;   // the snapshot the file holds
    std::uint64_t queued_sequence = 0;  // the snapshot handed to the StateWriter last
    std::chrono::steady_clock::time_point written{};
  };

 private:
  struct Device {
    DeviceConfig config;
    SaveRecord save;
    std::shared_ptr<DeviceChannel> channel;
    std::unique_ptr<transport::Reader> reader;
    DeviceSnapshot latest;
    bool end_signalled = false;
  };

  struct PendingSave {  // a save_later waiting for the StateWriter
    struct File {
      std::string device;
      std::string path;
      std::uint64_t sequence = 0;  // the snapshot whose write it waits for
      bool done = false;
      std::string error;  // empty on success
    };
    std::vector<File> files;  // in the devices' order
    SaveDone done;
  };

  std::unique_ptr<Device> make_device(const DeviceConfig& config);
  // Whether the device's file already holds its latest snapshot, or one written less than
  // kMinSaveInterval ago (then a coalesced save writes nothing).
  bool file_is_current(const Device& device) const;
  void record_save(Device& device, std::uint64_t sequence, const std::string& error);
  // Hands the device's latest snapshot to the StateWriter unless it is queued already.
  void queue_save(Device& device);
  void on_background_save(const StateWriter::Result& result);
  // The pending saves that `result` completes are taken out and answered.
  void settle_pending_saves(const StateWriter::Result& result);
  static SaveOutcome outcome_of(const PendingSave& pending);
  void stop_device(Device& device, bool save_state);
  // Writes the device's state file and records the outcome; false (and logged) on failure.
  bool save_device(Device& device, std::string& error, SaveWhen when = SaveWhen::now);
  Device& find(std::string_view name);
  const Device& find(std::string_view name) const;

  asio::io_context& io_;
  Worker& worker_;
  DaemonConfig config_;
  std::vector<std::unique_ptr<Device>> devices_;
  std::vector<PendingSave> pending_saves_;
  std::unique_ptr<StateWriter> writer_;
};

}  // namespace imucal::daemon
