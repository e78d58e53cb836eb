#!/usr/bin/env python3
"""200 watching clients, half of which never read, against the real imucald.

GIVEN imucald at rate_hz 200 with one looping replay device at speed 1 (a 200 Hz capture),
a 3 s stall timeout, and room for 256 clients
WHEN 200 Unix-socket clients each `watch` both streams at 20 Hz, 100 of them read everything
and 100 never read, for about 15 s
THEN the daemon's resident memory grows by at most 10 MB over its settled start-up figure,
the tick rate is within 1 % of 200 Hz (the worker catches up on absolute deadlines), the
device's ring never drops (readers never block), every reading client keeps receiving
(a notification within the last 2 s, and at every 1 s check), and the non-reading clients,
and only they, are disconnected as stalled (the client count falls to 100 plus the test's own).
Worker overruns (wake-ups that ended past the next deadline; the target is at most 0.1 %) are
printed next to those of the idle seconds before the load, not asserted: on a shared machine
they measure how late the kernel wakes the worker, which no test here controls.

usage: load_clients.py BUILD_DIR
"""
import json
import os
import select
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import daemon_harness as h  # noqa: E402

CLIENTS = 200
READERS = CLIENTS // 2
WATCH_RATE_HZ = 20
WORKER_RATE_HZ = 200.0
STALL_TIMEOUT_S = 3.0
LOAD_S = 15.0
MAX_RSS_GROWTH_KIB = 10 * 1024
MAX_OVERRUN_FRACTION = 0.001  # the target, reported
MAX_RATE_ERROR = 0.01
RECENT_S = 2.0
IDLE_S = 3.0
DEV = "sim"


class Watcher:
    """A watching client of the shipped Python client library. A reader counts the lines that
    come without parsing them (so that 100 readers stay cheap for this one script); the
    others never read after the watch reply."""

    def __init__(self, path, reading):
        self.client = h.Client(path)
        self.sock = self.client.sock
        self.reading = reading
        self.lines = 0
        self.last_line = None
        self.closed = False

    def send_watch(self):
        self.client.call("watch", {"device": DEV, "rate_hz": WATCH_RATE_HZ,
                                   "streams": ["calibration", "sample"]})
        if self.reading:
            self.sock.setblocking(False)

    def read_available(self, now):
        try:
            while True:
                chunk = self.sock.recv(1 << 16)
                if not chunk:
                    self.closed = True
                    return
                n = chunk.count(b"\n")
                if n:
                    self.lines += n
                    self.last_line = now
        except (BlockingIOError, InterruptedError):
            return
        except OSError:
            self.closed = True

    def peer_closed(self):
        """For a non-reader, at the end: whether the daemon has closed its side."""
        try:
            self.sock.setblocking(False)
            while True:
                chunk = self.sock.recv(1 << 20)
                if not chunk:
                    return True
        except (BlockingIOError, InterruptedError):
            return False
        except OSError:
            return True

    def close(self):
        self.client.close()


def main():
    build_dir = h.build_dir_from_argv()
    paths = h.Paths(build_dir)
    # Under a sanitizer the daemon runs several times slower and ASan's quarantine holds freed
    # memory: the time and memory bars are then measured and printed, not asserted, and
    # "keeps receiving" is judged over a longer window.
    sanitizer = h.sanitizer_of(build_dir)
    recent_s = RECENT_S if sanitizer is None else 5 * RECENT_S
    checker = h.Checker()
    check = checker.check
    tmp = h.scratch_dir("imucald_load_")
    capture = h.make_capture(paths, tmp, duration_s=30)
    config = h.base_config(tmp, [{"name": DEV, "transport": "replay", "path": capture,
                                  "protocol": "csv", "speed": 1.0, "loop": True}],
                           stall_timeout_s=STALL_TIMEOUT_S, max_clients=CLIENTS + 16)
    config["rate_hz"] = WORKER_RATE_HZ
    sock_path = config["socket"]["path"]
    daemon = h.Daemon(paths, h.write_config(tmp, config), os.path.join(tmp, "imucald.log"),
                      sock_path)
    control = daemon.connect()

    def device_status(status):
        return [d for d in status["devices"] if d["name"] == DEV][0]

    check(h.wait_for(lambda: device_status(control.call("status"))["samples"] > 200),
          "the replay device delivers samples")
    time.sleep(2.0)  # start-up settles: the filter and the allocator reach their steady state
    rss_start = h.rss_kib(daemon.pid)
    fds_start = h.open_fds(daemon.pid)
    # the same machine without the clients, for comparison (other processes share the cores)
    idle0 = control.call("status")["worker"]
    time.sleep(IDLE_S)
    before = control.call("status")
    idle1 = before["worker"]
    cpu_before = h.cpu_seconds(daemon.pid)

    watchers = [Watcher(sock_path, reading=i % 2 == 0) for i in range(CLIENTS)]
    for w in watchers:
        w.send_watch()
    readers = [w for w in watchers if w.reading]
    silent = [w for w in watchers if not w.reading]
    by_fd = {w.sock.fileno(): w for w in readers}
    load_started = time.monotonic()

    # read everything the readers get; once a second, check that every reader got something
    gaps = []
    samples = []
    next_check = load_started + RECENT_S + 1.0
    stalled_at = None
    while True:
        now = time.monotonic()
        if now - load_started >= LOAD_S and stalled_at is not None:
            break
        if now - load_started >= LOAD_S + 2 * h.LIVENESS_S:
            break  # liveness bound: the non-readers were never disconnected
        ready, _, _ = select.select(list(by_fd), [], [], 0.05)
        now = time.monotonic()
        for fd in ready:
            by_fd[fd].read_available(now)
        if now >= next_check:
            next_check = now + 1.0
            quiet = [i for i, w in enumerate(readers)
                     if w.closed or w.last_line is None or now - w.last_line > recent_s]
            if quiet:
                gaps.append((round(now - load_started, 1), len(quiet)))
            status = control.call("status")
            samples.append((round(now - load_started, 1), status["clients"], h.rss_kib(daemon.pid),
                            status["worker"]["overruns"]))
            if stalled_at is None and status["clients"] == READERS + 1:
                stalled_at = now - load_started
    now = time.monotonic()
    for w in readers:
        w.read_available(now)
    load_s = now - load_started

    after = control.call("status")
    rss_end = h.rss_kib(daemon.pid)
    cpu_load = h.cpu_seconds(daemon.pid) - cpu_before
    worker0, worker1 = before["worker"], after["worker"]
    ticks = worker1["ticks"]
    overruns = worker1["overruns"]
    load_ticks = worker1["ticks"] - worker0["ticks"]
    load_overruns = worker1["overruns"] - worker0["overruns"]
    device = device_status(after)
    print("load: %d clients (%d reading) for %.1f s; non-readers all disconnected at %s s"
          % (CLIENTS, READERS, load_s, "%.1f" % stalled_at if stalled_at is not None else "never"))
    print("RSS: %d KiB settled, %d KiB at the end (growth %+d KiB); fds %d before the load"
          % (rss_start, rss_end, rss_end - rss_start, fds_start))
    wakes = worker1["wakes"]
    print("worker: %d ticks in %d wake-ups, %d overruns (%.3f %% of wake-ups, target <= %.1f %%); "
          "during the load %d ticks, %d wake-ups, %d overruns; tick rate %.2f Hz, %.1f wake-ups/s; "
          "jitter p50 %.0f us, p99 %.0f us, max %.0f us"
          % (ticks, wakes, overruns, 100.0 * overruns / max(wakes, 1),
             100.0 * MAX_OVERRUN_FRACTION, load_ticks, wakes - worker0["wakes"], load_overruns,
             worker1["rate_hz"], worker1["wake_rate_hz"], worker1["jitter_p50_us"],
             worker1["jitter_p99_us"], worker1["jitter_max_us"]))
    print("idle (no clients, %.0f s before the load): %d ticks, %d overruns; daemon CPU during "
          "the load %.0f %% of one core" % (IDLE_S, idle1["ticks"] - idle0["ticks"],
                                            idle1["overruns"] - idle0["overruns"],
                                            100.0 * cpu_load / load_s))
    print("server: %s" % json.dumps(after["server"]))
    print("device: dropped %d, samples %d; reader lines min %d / max %d"
          % (device["counters"]["dropped"], device["samples"],
             min(w.lines for w in readers), max(w.lines for w in readers)))
    print("per second (t_s, clients, RSS KiB, overruns): %s" % samples)

    if sanitizer is None:
        check(rss_end - rss_start <= MAX_RSS_GROWTH_KIB,
              "RSS grows by at most 10 MB (%d -> %d KiB)" % (rss_start, rss_end))
        check(abs(worker1["rate_hz"] - WORKER_RATE_HZ) <= MAX_RATE_ERROR * WORKER_RATE_HZ,
              "tick rate within 1 %% of 200 Hz (%.2f)" % worker1["rate_hz"])
    else:
        print("%s build: the memory and tick-rate bars are measured above, not asserted"
              % sanitizer)
    check(device["counters"]["dropped"] == 0, "no ring drops on the device (readers never block)")
    check(device["state"] == "connected", "the device stays connected: %s" % device["state"])
    check(not gaps, "every reading client received within every %.0f s window (gaps: %s)"
          % (recent_s, gaps))
    check(all(not w.closed for w in readers), "no reading client was disconnected")
    check(all(w.last_line is not None and now - w.last_line <= recent_s for w in readers),
          "every reading client received in the last %.0f s" % recent_s)
    # 20 Hz per stream for the whole load, less a generous margin for start and end
    least = int((0.5 if sanitizer is None else 0.1) * WATCH_RATE_HZ * load_s)
    check(min(w.lines for w in readers) >= least,
          "every reading client received at least %d lines (min %d)"
          % (least, min(w.lines for w in readers)))
    check(stalled_at is not None, "the non-reading clients were disconnected")
    check(after["clients"] == READERS + 1,
          "client count falls to %d readers + this test's own (%d)" % (READERS, after["clients"]))
    check(after["server"]["disconnected_stalled"] == len(silent),
          "exactly the %d non-readers were disconnected as stalled (%d)"
          % (len(silent), after["server"]["disconnected_stalled"]))
    check(after["server"]["refused_full"] == 0, "no client refused")
    check(all(w.peer_closed() for w in silent), "each non-reader's connection was closed")
    check(control.call("version")["name"] == "imucald", "the daemon still answers")

    for w in watchers:
        w.close()
    control.close()
    fds_wait = h.wait_for(lambda: h.open_fds(daemon.pid) <= fds_start)
    check(fds_wait, "open fds return to their baseline (%d, now %d)"
          % (fds_start, h.open_fds(daemon.pid)))
    code = daemon.stop()
    log = daemon.log_text()
    check(code == 0, "SIGTERM exits 0 (got %s)" % code)
    check(not h.sanitizer_report(log), "no sanitizer report in the daemon's log")
    return h.remove_scratch(tmp, checker.finish("daemon log:\n" + log[-3000:]))


if __name__ == "__main__":
    sys.exit(main())
