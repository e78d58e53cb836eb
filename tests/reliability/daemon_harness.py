"""Shared pieces of the reliability scripts that drive the real imucald binary.

Standard library only (plain python3). Every wait is bounded by a generous liveness timeout
(LIVENESS_S), never by a speed expectation, so that the scripts also pass on sanitizer builds.
"""
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
import imucal_client  # noqa: E402  (the client library the package installs)

# Liveness bound only: nothing asserts how fast anything happens.
LIVENESS_S = 20.0


class Paths:
    """The programs of a build directory (same layout for every build type)."""

    def __init__(self, build_dir):
        self.build = build_dir
        self.imucald = os.path.join(build_dir, "src", "imucald", "imucald")
        self.imucal = os.path.join(build_dir, "tools", "imucal", "imucal")
        for program in (self.imucald, self.imucal):
            if not os.access(program, os.X_OK):
                raise SystemExit("missing program %s (build targets imucald and imucal)" % program)


class Checker:
    """Collects failed checks; the script's exit code is 1 when any failed."""

    def __init__(self):
        self.failures = []
        self.passed = 0

    def check(self, condition, what):
        if condition:
            self.passed += 1
        else:
            self.failures.append(what)
            print("FAIL:", what, flush=True)
        return condition

    def finish(self, extra_output=""):
        if self.failures:
            if extra_output:
                print(extra_output)
            print("%d of %d check(s) failed" % (len(self.failures), len(self.failures) + self.passed))
            return 1
        print("all %d checks passed" % self.passed)
        return 0


def scratch_dir(prefix):
    return tempfile.mkdtemp(prefix=prefix)


def remove_scratch(directory, exit_code):
    """Removes the scratch directory after a pass; keeps it (and says where) after a failure."""
    if exit_code == 0:
        shutil.rmtree(directory, ignore_errors=True)
    else:
        print("scratch files kept in", directory)
    return exit_code


def make_capture(paths, directory, duration_s=30.0, seed=7, name="tumble.csv"):
    """A simulated sample CSV at 200 Hz (gyro and accel) with magnetometer."""
    capture = os.path.join(directory, name)
    subprocess.run([paths.imucal, "sim", "tumble", "--seed", str(seed), "--duration-s",
                    str(duration_s), "-o", capture], check=True, timeout=120)
    return capture


def base_config(directory, devices, **socket_options):
    """A configuration whose socket and state live in `directory`."""
    sock = {"path": os.path.join(directory, "imucald.sock"), "mode": "0600"}
    sock.update(socket_options)
    return {
        "socket": sock,
        "state_dir": os.path.join(directory, "state"),
        "state_save_interval_s": 0,
        "devices": devices,
    }


def replay_devices(capture, names=("sim",), speed=1.0):
    """Looping replay devices of one sample CSV capture, one per name."""
    return [{"name": n, "transport": "replay", "path": capture, "protocol": "csv", "speed": speed, "loop": True}
            for n in names]


def start_daemon(paths, directory, config, name="imucald"):
    """Writes `config` as NAME.json, starts imucald on it with its log in NAME.log."""
    return Daemon(paths, write_config(directory, config, name + ".json"), os.path.join(directory, name + ".log"),
                  config["socket"]["path"])


def write_config(directory, config, name="imucald.json"):
    path = os.path.join(directory, name)
    with open(path, "w") as out:
        json.dump(config, out)
    return path


def proc_status(pid):
    """/proc/PID/status as a dict of strings (e.g. status["VmRSS"] == "12345 kB")."""
    out = {}
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            key, _, value = line.partition(":")
            out[key] = value.strip()
    return out


def rss_kib(pid):
    return int(proc_status(pid)["VmRSS"].split()[0])


def cpu_seconds(pid):
    """User plus system CPU time of the process so far (s), from /proc/PID/stat."""
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def open_fds(pid):
    return len(os.listdir("/proc/%d/fd" % pid))


class Client(imucal_client.Client):
    """The shipped Python client (python/imucal_client.py), waiting at most LIVENESS_S."""

    def __init__(self, path, timeout_s=LIVENESS_S):
        super().__init__(path, timeout_s)


def wait_for(predicate, timeout_s=LIVENESS_S, interval_s=0.05):
    """Polls predicate until it returns true; exceptions count as "not yet"."""
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            if predicate():
                return True
        except (OSError, ConnectionError, ValueError, RuntimeError):
            pass
        if time.monotonic() >= deadline:
            return False
        time.sleep(interval_s)


class Daemon:
    """One imucald process with its log in a file."""

    def __init__(self, paths, config_path, log_path, socket_path, extra_args=()):
        self.paths = paths
        self.socket_path = socket_path
        self.log_path = log_path
        self.log = open(log_path, "ab")
        self.process = subprocess.Popen(
            [paths.imucald, "--config", config_path, "--log-level", "info", *extra_args],
            stdout=self.log, stderr=self.log)

    @property
    def pid(self):
        return self.process.pid

    def alive(self):
        return self.process.poll() is None

    def connect(self, timeout_s=LIVENESS_S):
        """A connected Client once the socket answers; raises if the daemon exits first."""
        holder = {}

        def attempt():
            if not self.alive():
                raise SystemExit("imucald exited with %s before its socket answered:\n%s"
                                 % (self.process.returncode, self.log_tail()))
            holder["client"] = Client(self.socket_path)
            return True

        if not wait_for(attempt, timeout_s):
            raise SystemExit("imucald's socket did not answer within %.0f s:\n%s"
                             % (timeout_s, self.log_tail()))
        return holder["client"]

    def stop(self, timeout_s=LIVENESS_S):
        """SIGTERM, then SIGKILL after the bound; returns the exit code (negative = signal)."""
        if self.alive():
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self.log.close()
        return self.process.returncode

    def log_text(self):
        with open(self.log_path, errors="replace") as f:
            return f.read()

    def log_tail(self, chars=4000):
        return self.log_text()[-chars:]


def sanitizer_report(text):
    """Whether text holds an ASan/UBSan/TSan/LSan report."""
    return "Sanitizer" in text or "runtime error" in text


def sanitizer_of(build_dir):
    """"asan", "tsan" or None: the sanitizer the build directory was configured with."""
    try:
        with open(os.path.join(build_dir, "CMakeCache.txt")) as f:
            cache = f.read()
    except OSError:
        return None
    if "IMUCAL_TSAN:BOOL=ON" in cache:
        return "tsan"
    if "IMUCAL_SANITIZE:BOOL=ON" in cache:
        return "asan"
    return None


def build_dir_from_argv():
    if len(sys.argv) != 2:
        raise SystemExit("usage: %s BUILD_DIR" % os.path.basename(sys.argv[0]))
    return sys.argv[1]
