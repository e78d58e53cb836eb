#!/usr/bin/env python3
"""imucald's benchmark harness: one command, the same table every time, baselines in the same run.

usage: tools/bench/bench.py BUILD_DIR --json OUT.json [--quick] [--live-s S]

Sections (each figure is measured here, now, next to its baseline; ratios hold across machines,
absolute times drift):
  micro     Google Benchmark: filter step per method x model, SO(3) preintegration, decoders
            (MB/s), SPSC ring push+pop, calibration JSON serialisation, a `calibration` request
            line through the server's dispatcher; 5 repetitions each, the least disturbed
            reported with the median beside it
  replay    `imucal replay --speed max` samples/s on the 400 s paper experiment as CSV, MAVLink
            and WitMotion captures, a ROS 2 bag (MCAP, zstd; needs node and the test peers), the
            same in sqlite3 storage (.db3) and a ROS 1 bag (lz4; needs python3-rosbag),
            next to `awk` summing one CSV column and `cat` of the capture
  live      imucald at 200 Hz over a pty (`imucal emulate`) with 1 device and 4 watching clients:
            CPU % of a core (per thread), RSS, context switches, worker tick rate, overruns, tick
            jitter, next to a thread that does nothing but wake at 200 Hz (tools/bench/wakeup_floor)
  socket    p50/p99 latency of `calibration` with 1, 10 and 50 watching clients, timed by a
            client that does nothing else (tools/bench/rpc_round_trip) and by the Python client,
            each next to itself against a server that answers every line at once
            (tools/bench/echo_floor); notifications/s delivered to 50 clients watching at 50 Hz
  startup   exec to READY=1 (a notify listener, as systemd) and to the first answered request
  configure exec to the first 200 Hz sample, and to the first once-a-second reading of >= 190 Hz
            in `status`, from a device that streams only when asked, in
            real time: the MAVLink autopilot (tests/daemon/mavlink_autopilot.js, needs node and
            node-mavlink) and the WitMotion sensor switched from 9600 to 115200 bit/s
            (tests/daemon/witmotion_sensor.py)
  scaling   1, 4 and 16 replay devices at 1 kHz (worker CPU per device); RSS after replaying
            10 h of samples (must not grow with capture length)
  long_log  peak RSS of `imucal replay --speed max` on a 1 kHz MAVLink log of 6 min and of 1 h
            (quick: 1.2 and 6 min), beside the files' sizes: the replay must hold memory flat
--quick runs every section briefly (under a minute) so CI can check that the harness works.
Standard library only (no numpy), so it runs with any python3.
"""
import argparse
import json
import os
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
import imucal_client  # noqa: E402  (the client library the package installs)

CLK_TCK = os.sysconf("SC_CLK_TCK")
PAGE = os.sysconf("SC_PAGE_SIZE")


# ---------------------------------------------------------------- helpers

def run(cmd, **kw):
    return subprocess.run(cmd, check=True, **kw)


def best_time(cmd, repeats, stdout=subprocess.DEVNULL):
    """Shortest wall time of `repeats` runs of cmd (the least disturbed run)."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=stdout, stderr=subprocess.DEVNULL)
        best = min(best, time.perf_counter() - t0)
    return best


def proc_cpu_s(pid):
    fields = open("/proc/%d/stat" % pid).read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK_TCK  # utime + stime


def thread_cpu_s(pid):
    """On-CPU seconds per thread name (/proc/PID/task/*/schedstat: nanosecond resolution)."""
    out = {}
    task_dir = "/proc/%d/task" % pid
    for tid in os.listdir(task_dir):
        try:
            name = open(os.path.join(task_dir, tid, "comm")).read().strip()
            ns = int(open(os.path.join(task_dir, tid, "schedstat")).read().split()[0])
        except OSError:
            continue  # the thread ended meanwhile
        out[name] = out.get(name, 0.0) + ns * 1e-9
    return out


def wakeup_floor(build, rate_hz, seconds):
    """CPU % of a core that a thread doing nothing but waking at rate_hz costs here, now."""
    program = os.path.join(build, "tools", "bench", "wakeup_floor")
    out = json.loads(run([program, str(rate_hz), str(seconds)], stdout=subprocess.PIPE).stdout)
    return 100.0 * out["cpu_s"] / out["seconds"]


def proc_status(pid):
    out = {}
    for line in open("/proc/%d/status" % pid):
        key, _, value = line.partition(":")
        out[key] = value.strip()
    return out


def rss_mb(pid):
    return int(proc_status(pid)["VmRSS"].split()[0]) / 1024.0


def percentile(values, p):
    if not values:
        return float("nan")
    ordered = sorted(values)
    k = min(len(ordered) - 1, max(0, int(round(p / 100.0 * (len(ordered) - 1)))))
    return ordered[k]


def RpcClient(path, timeout=30.0):
    """The shipped Python client (python/imucal_client.py); its drain() counts notifications."""
    return imucal_client.Client(path, timeout)


class Daemon:
    """imucald in a scratch directory with the given devices."""

    def __init__(self, build, workdir, devices, rate_hz=200, notify=None):
        self.sock_path = os.path.join(workdir, "imucald.sock")
        config = {"socket": {"path": self.sock_path, "mode": "0600", "max_clients": 128},
                  "state_dir": os.path.join(workdir, "state"), "state_save_interval_s": 0,
                  "rate_hz": rate_hz, "log_level": "warn", "devices": devices}
        self.config_path = os.path.join(workdir, "imucald.json")
        json.dump(config, open(self.config_path, "w"))
        env = dict(os.environ)
        if notify:
            env["NOTIFY_SOCKET"] = notify
        self.started = time.perf_counter()
        self.started_monotonic = time.monotonic()
        self.proc = subprocess.Popen([os.path.join(build, "src", "imucald", "imucald"), "--config",
                                      self.config_path], env=env, stderr=open(
                                          os.path.join(workdir, "imucald.log"), "ab"))
        self.pid = self.proc.pid

    def connect(self, bound_s=30.0):
        deadline = time.monotonic() + bound_s
        while True:
            try:
                return RpcClient(self.sock_path)
            except OSError:
                if time.monotonic() > deadline or self.proc.poll() is not None:
                    raise
                time.sleep(0.002)

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


# ---------------------------------------------------------------- sections

def micro(build, quick):
    """Each Google Benchmark figure from 5 repetitions (1 with --quick): the least disturbed
    one (ns_per_iter, as replay reports its best run) and the median beside it."""
    benches = ("bench_filter", "bench_decoders", "bench_pipeline", "bench_sample_csv")
    repetitions = 1 if quick else 5
    ns_per_unit = {"ns": 1, "us": 1e3, "ms": 1e6}
    results = []
    for name in benches:
        exe = os.path.join(build, "tools", "bench", name)
        if not os.path.exists(exe):
            continue
        args = [exe, "--benchmark_format=json", "--benchmark_repetitions=%d" % repetitions,
                "--benchmark_min_time=%s" % ("0.05" if quick else "0.2")]
        out = json.loads(run(args, capture_output=True, text=True).stdout)
        runs = {}
        for b in out["benchmarks"]:
            if b.get("run_type") == "aggregate":
                continue
            runs.setdefault(b["run_name"] if "run_name" in b else b["name"], []).append(b)
        for bench_name, reps in runs.items():
            times = [b["real_time"] * ns_per_unit[b["time_unit"]] for b in reps]
            best = reps[times.index(min(times))]
            entry = {"program": name, "name": bench_name, "ns_per_iter": min(times),
                     "ns_median": statistics.median(times), "repetitions": len(times)}
            if "bytes_per_second" in best:
                entry["MB_per_s"] = best["bytes_per_second"] / 1e6
            if "items_per_second" in best:
                entry["items_per_s"] = best["items_per_second"]
            results.append(entry)
    return results


def make_captures(build, workdir, quick):
    imucal = os.path.join(build, "tools", "imucal", "imucal")
    duration = "180" if quick else "400"
    paths = {"csv": os.path.join(workdir, "paper.csv")}
    run([imucal, "sim", "paper", "--duration-s", duration, "-o", paths["csv"]],
        stdout=subprocess.DEVNULL)
    for protocol in ("mavlink", "witmotion"):
        path = os.path.join(workdir, "paper." + protocol)
        try:
            run([imucal, "sim", "paper", "--duration-s", duration, "--protocol", protocol, "-o", path],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            paths[protocol] = path
        except subprocess.CalledProcessError:
            pass
    # a ROS 2 bag (MCAP, zstd chunks) of the same samples, written by @mcap/core where node and
    # the test peers (tests/package.json) are installed
    tests_dir = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests")
    bag = os.path.join(workdir, "paper.mcap")
    if shutil.which("node") and subprocess.run(
            ["node", os.path.join("protocol", "mcap_vectors.js"), paths["csv"], bag, "--compression", "zstd"],
            cwd=tests_dir, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode == 0:
        paths["mcap"] = bag
    # and a ROS 1 bag (lz4 chunks) written by ROS's rosbag (Debian's python3-rosbag)
    ros1 = os.path.join(workdir, "paper.bag")
    if subprocess.run(["/usr/bin/python3", os.path.join("protocol", "rosbag_vectors.py"), paths["csv"], ros1,
                       "--compression", "lz4"], cwd=tests_dir, stdout=subprocess.DEVNULL,
                      stderr=subprocess.DEVNULL).returncode == 0:
        paths["rosbag"] = ros1
    # and the same ROS 2 bag in sqlite3 storage (the CDR of the MCAP peer in rosbag2's tables)
    db3 = os.path.join(workdir, "paper.db3")
    if "mcap" in paths and subprocess.run(
            ["/usr/bin/python3", os.path.join("protocol", "db3_vectors.py"), paths["csv"], db3], cwd=tests_dir,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode == 0:
        paths["db3"] = db3
    return paths


def replay(build, captures, quick):
    imucal = os.path.join(build, "tools", "imucal", "imucal")
    repeats = 3 if quick else 7
    rows = sum(1 for _ in open(captures["csv"])) - 1
    results = []
    awk = best_time(["awk", "-F,", "{s+=$2} END {print s}", captures["csv"]], repeats)
    for protocol, path in captures.items():
        # (a .db3 is recognised by content: its decoder is "mcap")
        t = best_time([imucal, "replay", path, "--protocol", "auto" if protocol == "db3" else protocol,
                       "--speed", "max", "--json", "--quiet"], repeats)
        baseline_name = "awk" if protocol == "csv" else "cat"
        baseline = awk if protocol == "csv" else best_time(["cat", path], repeats)
        results.append({"input": protocol, "bytes": os.path.getsize(path), "samples": rows,
                        "replay_s": t, "samples_per_s": rows / t, "MB_per_s": os.path.getsize(path) / t / 1e6,
                        "baseline": baseline_name, "baseline_s": baseline, "ratio_to_baseline": t / baseline})
    return results


def live(build, workdir, captures, seconds, clients=4):
    imucal = os.path.join(build, "tools", "imucal", "imucal")
    capture = captures.get("witmotion")
    if capture is None:
        return {"skipped": "no WitMotion capture (imucal sim --protocol)"}
    link = os.path.join(workdir, "tty-imu")
    emulate = subprocess.Popen([imucal, "emulate", capture, "--pty", link, "--loop"],
                               stderr=subprocess.PIPE, stdout=subprocess.DEVNULL)
    emulate.stderr.readline()  # "imucal emulate: LINK -> /dev/pts/N"
    daemon = Daemon(build, workdir, [{"name": "imu0", "transport": "serial", "path": link,
                                      "baud": 921600, "protocol": "witmotion"}])
    try:
        control = daemon.connect()
        watchers = [daemon.connect() for _ in range(clients)]
        for w in watchers:
            w.call("watch", {"device": "imu0", "rate_hz": 10, "streams": ["calibration", "sample"]})
        time.sleep(1.0)  # settle: the device connected, the first ticks ran
        s0 = control.call("status")
        cpu0, t0, st0 = proc_cpu_s(daemon.pid), time.perf_counter(), proc_status(daemon.pid)
        threads0 = thread_cpu_s(daemon.pid)
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            for w in watchers:
                w.drain()
            time.sleep(0.05)
        cpu1, t1, st1 = proc_cpu_s(daemon.pid), time.perf_counter(), proc_status(daemon.pid)
        threads1 = thread_cpu_s(daemon.pid)
        s1 = control.call("status")
        wall = t1 - t0
        by_thread = {name: 100.0 * (threads1[name] - threads0.get(name, 0.0)) / wall
                     for name in threads1}
        total = sum(by_thread.values())
        w0, w1 = s0["worker"], s1["worker"]
        device = s1["devices"][0]
        result = {
            "seconds": wall, "clients": clients,
            "cpu_percent_of_core": total,
            "cpu_percent_of_core_clock_ticks": 100.0 * (cpu1 - cpu0) / wall,
            "cpu_percent_by_thread": by_thread,
            "rss_mb": rss_mb(daemon.pid),
            "voluntary_ctxt_switches_per_s": (int(st1["voluntary_ctxt_switches"]) -
                                              int(st0["voluntary_ctxt_switches"])) / wall,
            "involuntary_ctxt_switches_per_s": (int(st1["nonvoluntary_ctxt_switches"]) -
                                                int(st0["nonvoluntary_ctxt_switches"])) / wall,
            "worker_tick_rate_hz": (w1["ticks"] - w0["ticks"]) / wall,
            "worker_wakeups_per_s": (w1["wakes"] - w0["wakes"]) / wall,
            "worker_overruns": w1["overruns"] - w0["overruns"],
            "jitter_p50_us": w1["jitter_p50_us"], "jitter_p99_us": w1["jitter_p99_us"],
            "device_state": device["state"], "gyro_rate_hz": device["rates_hz"]["gyro"],
            "notifications_received": sum(w.notifications for w in watchers),
        }
        for c in watchers + [control]:
            c.close()
        # Baseline in the same run: the cheapest thread that only wakes at the worker's rate.
        floor = wakeup_floor(build, 200, min(seconds, 10.0))
        result["baseline_200hz_sleeper_cpu_percent"] = floor
        result["cpu_ratio_to_baseline"] = total / floor if floor > 0 else None
        return result
    finally:
        daemon.stop()
        emulate.send_signal(signal.SIGTERM)
        emulate.wait()


CALIBRATION_REQUEST = {"jsonrpc": "2.0", "id": 1, "method": "calibration",
                       "params": {"device": "imu0"}}


def round_trip(build, path, calls, runs, between_runs=lambda: None):
    """p50/p99 of `calibration` from tools/bench/rpc_round_trip: a client that only writes the
    request and reads the reply, so the figure is the server's, the kernel's and the
    scheduler's, not an interpreter's. `runs` runs of `calls` calls, 0.1 s apart (watchers are
    drained in between by `between_runs`); the medians of their p50s and p99s are reported (one
    pause of the host, lasting a few ms, turns the p99 of the run it falls in into that pause),
    with the worst run's p99 beside them."""
    program = os.path.join(build, "tools", "bench", "rpc_round_trip")
    per_run = []
    for i in range(runs):
        if i:
            between_runs()
            time.sleep(0.1)
        per_run.append(json.loads(run([program, path, str(calls), json.dumps(CALIBRATION_REQUEST)],
                                      stdout=subprocess.PIPE).stdout))
    return {"p50": statistics.median(r["p50_us"] for r in per_run),
            "p99": statistics.median(r["p99_us"] for r in per_run),
            "p99_worst_run": max(r["p99_us"] for r in per_run),
            "runs": runs, "calls_per_run": calls, "reply_bytes": per_run[-1]["reply_bytes"]}


def python_round_trip(client, calls, watchers=()):
    """The same figure from the Python client (json.dumps/json.loads on every call)."""
    latencies = []
    for i in range(calls):
        t0 = time.perf_counter()
        client.call("calibration", CALIBRATION_REQUEST["params"])
        latencies.append((time.perf_counter() - t0) * 1e6)
        if i % 20 == 0:
            for w in watchers:
                w.drain()
    return {"p50": percentile(latencies, 50), "p99": percentile(latencies, 99)}


def echo_floor(build, workdir, reply_bytes, calls, runs):
    """Both clients against tools/bench/echo_floor (no work per request)."""
    path = os.path.join(workdir, "echo.sock")
    server = subprocess.Popen([os.path.join(build, "tools", "bench", "echo_floor"), path,
                               str(reply_bytes)])
    try:
        deadline = time.monotonic() + 10.0
        while not os.path.exists(path) and time.monotonic() < deadline:
            time.sleep(0.01)
        floor = round_trip(build, path, calls, runs)
        client = RpcClient(path)
        python_floor = python_round_trip(client, calls)
        client.close()
        return floor, python_floor
    finally:
        server.kill()
        server.wait()


def socket_latency(build, workdir, captures, quick):
    out = {}
    n = 100 if quick else 1000
    runs = 2 if quick else 7
    python = {}
    daemon = Daemon(build, workdir, [{"name": "imu0", "transport": "replay", "path": captures["csv"],
                                      "protocol": "csv", "speed": 1.0, "loop": True}])
    try:
        control = daemon.connect()
        watchers = []
        for count in (1, 10, 50):
            while len(watchers) < count:
                w = daemon.connect()
                w.call("watch", {"device": "imu0", "rate_hz": 50, "streams": ["calibration"]})
                watchers.append(w)
            time.sleep(0.3)
            key = "calibration_us_%d_watchers" % count
            drain = lambda: [w.drain() for w in watchers]
            out[key] = round_trip(build, daemon.sock_path, n, runs, drain)
            drain()
            python[key] = python_round_trip(control, n, watchers)
        # Baseline in the same run: the same clients against a server that answers at once.
        reply_bytes = out["calibration_us_50_watchers"]["reply_bytes"]
        out["echo_floor_us"], python["echo_floor_us"] = echo_floor(build, workdir, reply_bytes, n,
                                                                   runs)
        out["python_client"] = python
        # notifications delivered to 50 clients watching at 50 Hz
        for w in watchers:
            w.drain()
            w.notifications = 0
        seconds = 2.0 if quick else 10.0
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            for w in watchers:
                w.drain()
            time.sleep(0.01)
        total = sum(w.notifications for w in watchers)
        out["notifications_per_s_50_clients_at_50_hz"] = total / seconds
        out["notifications_expected_per_s"] = 50 * 50
        for w in watchers + [control]:
            w.close()
    finally:
        daemon.stop()
    return out


def startup(build, workdir, captures, quick):
    ready, answered = [], []
    for i in range(3 if quick else 10):
        notify_path = os.path.join(workdir, "notify-%d.sock" % i)
        listener = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        listener.bind(notify_path)
        listener.settimeout(30.0)
        run_dir = os.path.join(workdir, "start-%d" % i)
        os.makedirs(run_dir)
        daemon = Daemon(build, run_dir, [{"name": "imu0", "transport": "replay",
                                          "path": captures["csv"], "protocol": "csv"}],
                        notify=notify_path)
        try:
            while True:
                message = listener.recv(4096).decode()
                if "READY=1" in message:
                    ready.append((time.perf_counter() - daemon.started) * 1e3)
                    break
            client = daemon.connect()
            client.call("version")
            answered.append((time.perf_counter() - daemon.started) * 1e3)
            client.close()
        finally:
            daemon.stop()
            listener.close()
    return {"exec_to_ready_ms": {"p50": statistics.median(ready), "max": max(ready)},
            "exec_to_first_answer_ms": {"p50": statistics.median(answered), "max": max(answered)}}


def configure_startup(build, workdir, quick):
    """Daemon exec to the first measured second of >= 190 Hz, per emulator, in real time."""
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "daemon"))
    import device_configuration as peers  # noqa: E402  (the emulators' pty launcher)
    imucal = os.path.join(build, "tools", "imucal", "imucal")
    samples = os.path.join(workdir, "still.csv")
    run([imucal, "sim", "static", "--duration-s", "60", "-o", samples], stdout=subprocess.DEVNULL)
    kinds = {
        "mavlink": (lambda link, log: peers.Autopilot(link, samples, ["--speed", "1"], log),
                    lambda link: {"name": "dev", "transport": "serial", "path": link, "protocol": "mavlink"}),
        "witmotion": (lambda link, log: peers.Sensor(link, samples, ["--baud", "9600"], log, speed=1),
                      lambda link: {"name": "dev", "transport": "serial", "path": link, "protocol": "witmotion",
                                    "baud": 9600, "configure": {"baud": 115200}}),
    }
    out = {}
    for kind, (start_peer, dev) in kinds.items():
        if kind == "mavlink" and shutil.which("node") is None:
            continue
        times, first_sample = [], []
        for i in range(1 if quick else 5):
            run_dir = os.path.join(workdir, "configure-%s-%d" % (kind, i))
            os.makedirs(run_dir)
            link = os.path.join(run_dir, "tty")
            peer = start_peer(link, os.path.join(run_dir, "peer.log"))
            daemon = Daemon(build, run_dir, [dev(link)])
            try:
                client = daemon.connect()
                deadline = time.monotonic() + 30.0
                while time.monotonic() < deadline:
                    status = client.call("status")["devices"][0]
                    if status.get("configure", {}).get("measured_rate_hz", 0.0) >= 190.0:
                        # the meter reads once a second: the first reading of >= 190 Hz
                        times.append((time.perf_counter() - daemon.started) * 1e3)
                        break
                    time.sleep(0.01)
                client.close()
                # the emulator's own record of when it began to send at 200 Hz
                started = [e for e in peer.find("streaming") if e.get("hz", 0) == 200 or e.get("interval_us") == 5000]
                if started:
                    first_sample.append((started[0]["seen_at"] - daemon.started_monotonic) * 1e3)
            finally:
                daemon.stop()
                peer.stop()
        if times:
            out[kind + "_exec_to_first_200hz_sample_ms"] = {"p50": statistics.median(first_sample),
                                                            "max": max(first_sample)}
            out[kind + "_exec_to_rate_confirmed_ms"] = {"p50": statistics.median(times), "max": max(times),
                                                               "runs": len(times)}
    return out


def scaling(build, workdir, quick):
    imucal = os.path.join(build, "tools", "imucal", "imucal")
    capture = os.path.join(workdir, "paper-1khz.csv")
    run([imucal, "sim", "tumble", "--rate-hz", "1000", "--duration-s", "60", "-o", capture],
        stdout=subprocess.DEVNULL)
    seconds = 3.0 if quick else 20.0
    out = {}
    for count in (1, 4, 16):
        run_dir = os.path.join(workdir, "scale-%d" % count)
        os.makedirs(run_dir)
        devices = [{"name": "imu%d" % i, "transport": "replay", "path": capture, "protocol": "csv",
                    "speed": 1.0, "loop": True} for i in range(count)]
        daemon = Daemon(build, run_dir, devices)
        try:
            daemon.connect().close()
            time.sleep(1.0)
            threads0, t0 = thread_cpu_s(daemon.pid), time.perf_counter()
            time.sleep(seconds)
            threads1 = thread_cpu_s(daemon.pid)
            wall = time.perf_counter() - t0
            by_thread = {name: 100.0 * (threads1[name] - threads0.get(name, 0.0)) / wall
                         for name in threads1}
            cpu = sum(by_thread.values())
            out["%d_devices_1khz" % count] = {"cpu_percent_of_core": cpu,
                                              "cpu_percent_per_device": cpu / count,
                                              "cpu_percent_by_thread": by_thread,
                                              "rss_mb": rss_mb(daemon.pid)}
        finally:
            daemon.stop()
    # RSS after 1 h and after 10 h of samples, replayed as fast as the worker drains
    run_dir = os.path.join(workdir, "long")
    os.makedirs(run_dir)
    short = os.path.join(workdir, "paper.csv")
    daemon = Daemon(build, run_dir, [{"name": "imu0", "transport": "replay", "path": short,
                                      "protocol": "csv", "speed": 0, "loop": True}])
    try:
        client = daemon.connect()
        marks = {}
        hours = (0.1, 1.0) if quick else (1.0, 10.0)
        for h in hours:
            target = h * 3600 * 200
            deadline = time.monotonic() + (120 if quick else 1200)
            while time.monotonic() < deadline:
                samples = client.call("status")["devices"][0]["samples"]
                if samples >= target:
                    break
                time.sleep(0.2)
            marks["rss_mb_after_%gh" % h] = rss_mb(daemon.pid)
            marks["samples_at_%gh" % h] = samples
        client.close()
        out["long_replay"] = marks
    finally:
        daemon.stop()
    return out


def peak_rss_mb(cmd):
    """Peak resident memory of one run of cmd, MB (the kernel's ru_maxrss of the child)."""
    child = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(child.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise RuntimeError("%s exited %d" % (cmd[0], os.waitstatus_to_exitcode(status)))
    return usage.ru_maxrss / 1024.0


def long_log(build, workdir, quick):
    imucal = os.path.join(build, "tools", "imucal", "imucal")
    out = {}
    for minutes in ((1.2, 6.0) if quick else (6.0, 60.0)):
        path = os.path.join(workdir, "long_%gmin.tlog" % minutes)
        run([imucal, "sim", "tumble", "--seed", "4", "--rate-hz", "1000", "--duration-s", str(minutes * 60),
             "--protocol", "tlog", "-o", path], stdout=subprocess.DEVNULL)
        t0 = time.perf_counter()
        rss = peak_rss_mb([imucal, "replay", path, "--speed", "max", "--json", "--quiet"])
        out["%gmin" % minutes] = {"file_mb": os.path.getsize(path) / 1e6, "peak_rss_mb": rss,
                                  "replay_s": time.perf_counter() - t0}
        os.remove(path)
    return out


# ---------------------------------------------------------------- report

def targets(results):
    """Each figure the harness has a target for, beside it: {what, figure, target, met}."""
    rows = []

    def check(what, figure, target, met):
        if figure is not None:
            rows.append({"what": what, "figure": figure, "target": target, "met": bool(met)})

    micro = {(b["program"], b["name"]): b["ns_per_iter"] for b in results.get("micro", [])}
    for model, bound in (("scale_bias", 250.0), ("full", 1500.0)):
        ns = micro.get(("bench_filter", "filter_step/robust_" + model))
        check("filter step robust %s, ns" % model, ns, "<= %g" % bound,
              ns is not None and ns <= bound)
    # the whole-IMU models against the preintegration step of the same run (ratios hold across
    # the machine's speed phases): the default model within 3x, the largest within 10x
    preintegration = micro.get(("bench_filter", "preintegration_step"))
    for what, name, bound in (
            ("default model's step / preintegration's", "whole_imu_step/robust_scale_bias_accel_bias", 3.0),
            ("largest model's step / preintegration's",
             "whole_imu_step/robust_full_accel_full_hard_iron", 10.0)):
        ns = micro.get(("bench_filter", name))
        if ns is not None and preintegration:
            check(what, ns / preintegration, "<= %g" % bound, ns / preintegration <= bound)
    for r in results.get("replay", []):
        if r["input"] == "csv":
            check("replay csv, time / awk's", r["ratio_to_baseline"], "<= 1",
                  r["ratio_to_baseline"] <= 1.0)
        elif r["input"] == "mcap":
            check("replay of a ROS 2 bag (MCAP, zstd), MB/s", r["MB_per_s"], ">= 100", r["MB_per_s"] >= 100.0)
        elif r["input"] == "rosbag":
            check("replay of a ROS 1 bag (lz4), MB/s", r["MB_per_s"], ">= 100", r["MB_per_s"] >= 100.0)
        elif r["input"] == "db3":
            check("replay of a ROS 2 bag (sqlite3), MB/s", r["MB_per_s"], ">= 100", r["MB_per_s"] >= 100.0)
        else:
            check("replay %s, samples/s" % r["input"], r["samples_per_s"], ">= 2e6",
                  r["samples_per_s"] >= 2e6)
    live = results.get("live", {})
    if "cpu_percent_of_core" in live:
        check("live CPU, % of a core", live["cpu_percent_of_core"], "<= 0.5",
              live["cpu_percent_of_core"] <= 0.5)
        check("live RSS, MB", live["rss_mb"], "<= 12", live["rss_mb"] <= 12.0)
        check("live overruns", live["worker_overruns"], "0", live["worker_overruns"] == 0)
    socket_figures = results.get("socket", {}).get("calibration_us_50_watchers")
    if socket_figures:
        check("calibration p99 with 50 watchers, us", socket_figures["p99"], "<= 200",
              socket_figures["p99"] <= 200.0)
    startup_figures = results.get("startup", {}).get("exec_to_ready_ms")
    if startup_figures:
        check("start-up to READY p50, ms", startup_figures["p50"], "<= 100",
              startup_figures["p50"] <= 100.0)
    scaling_figures = results.get("scaling", {})
    if "16_devices_1khz" in scaling_figures:
        cpu = scaling_figures["16_devices_1khz"]["cpu_percent_of_core"]
        check("16 devices x 1 kHz, % of a core", cpu, "<= 10", cpu <= 10.0)
    long_replay = scaling_figures.get("long_replay", {})
    prefix = "rss_mb_after_"
    marks = sorted((k for k in long_replay if k.startswith(prefix)),
                   key=lambda k: float(k[len(prefix):-1]))  # by hours replayed
    if len(marks) == 2:
        first, last = (long_replay[k] for k in marks)
        # one page-table or allocator step of slack; growth with the capture would be far more
        check("RSS growth from the shorter to the longer replay, MB", last - first, "<= 1",
              last - first <= 1.0)
    long_runs = sorted(results.get("long_log", {}).values(), key=lambda r: r["file_mb"])
    if len(long_runs) == 2:
        growth = long_runs[1]["peak_rss_mb"] - long_runs[0]["peak_rss_mb"]
        # the release step of the file's pages (16 MiB) and allocator slack; a replay that kept
        # the file would grow by the difference of the sizes
        check("peak RSS, 10x longer 1 kHz log, growth MB", growth, "<= 4", growth <= 4.0)
    return rows


def print_table(results):
    print("\n== micro (Google Benchmark; least disturbed of the repetitions, median beside it)")
    for b in results.get("micro", []):
        extra = ""
        if "MB_per_s" in b:
            extra = "%9.1f MB/s" % b["MB_per_s"]
        print("  %-58s %12.1f ns  (median %10.1f) %s" % (
            b["program"] + " " + b["name"], b["ns_per_iter"], b["ns_median"], extra))
    print("\n== replay --speed max (best of runs)")
    for r in results.get("replay", []):
        print("  %-10s %8.3f s  %10.0f samples/s   %s %.3f s   ratio %.2f" % (
            r["input"], r["replay_s"], r["samples_per_s"], r["baseline"], r["baseline_s"],
            r["ratio_to_baseline"]))
    for section in ("live", "socket", "startup", "configure", "scaling", "long_log"):
        if section in results:
            print("\n== " + section)
            print("  " + json.dumps(results[section], indent=2).replace("\n", "\n  "))
    print("\n== targets" + (" (--quick: short runs show that the harness works, not where the"
                             " figures stand)" if results.get("quick") else ""))
    for row in results.get("targets", []):
        print("  %-54s %12.4g   %-8s %s" % (row["what"], row["figure"], row["target"],
                                           "met" if row["met"] else "MISSED"))
    reference = [b["ns_per_iter"] for b in results.get("micro", [])
                 if b["name"] == "preintegration_step"]
    if reference:
        # The host's speed drifts (by 1.7x between runs on the development VM): this pure
        # arithmetic step shows which phase a run was in before its absolute figures are compared.
        print("  machine speed now: the preintegration step (arithmetic only) takes %.1f ns"
              % reference[0])


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("build")
    parser.add_argument("--json", required=True, help="where to write the results")
    parser.add_argument("--quick", action="store_true", help="every section briefly (< 1 min)")
    parser.add_argument("--live-s", type=float, default=None, help="live section length [60; quick 5]")
    parser.add_argument("--only", default="", help="comma-separated sections to run")
    args = parser.parse_args()
    build = os.path.abspath(args.build)
    only = set(filter(None, args.only.split(",")))
    want = lambda s: not only or s in only
    workdir = tempfile.mkdtemp(prefix="imucal_bench_")
    results = {"quick": args.quick, "machine": os.uname().nodename, "cores": os.cpu_count()}
    try:
        captures = make_captures(build, workdir, args.quick)
        if want("micro"):
            results["micro"] = micro(build, args.quick)
        if want("replay"):
            results["replay"] = replay(build, captures, args.quick)
        if want("live"):
            results["live"] = live(build, workdir, captures,
                                   args.live_s if args.live_s else (5.0 if args.quick else 60.0))
        if want("socket"):
            results["socket"] = socket_latency(build, os.path.join(workdir), captures, args.quick)
        if want("startup"):
            results["startup"] = startup(build, workdir, captures, args.quick)
        if want("configure"):
            results["configure"] = configure_startup(build, workdir, args.quick)
        if want("scaling"):
            results["scaling"] = scaling(build, workdir, args.quick)
        if want("long_log"):
            results["long_log"] = long_log(build, workdir, args.quick)
    finally:
        shutil.rmtree(workdir, ignore_errors=True)
    results["targets"] = targets(results)
    with open(args.json, "w") as f:
        json.dump(results, f, indent=2)
    print_table(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
