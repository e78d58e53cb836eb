#!/usr/bin/env python3
"""imucald asks a MAVLink autopilot for its IMU stream (docs/device_configuration.md).

The autopilot is tests/daemon/mavlink_autopilot.js, written with node-mavlink (not imucald's own
encoder), behind a pseudo-terminal. It streams an IMU message only once it is asked to.

GIVEN the simulated paper experiment with gyro scale and offset errors
WHEN imucald reads a serial MAVLink device whose autopilot
  - accepts SET_MESSAGE_INTERVAL for HIGHRES_IMU (and sends a 2 Hz SCALED_IMU by default),
  - denies SET_MESSAGE_INTERVAL but answers REQUEST_DATA_STREAM with RAW_IMU,
  - never answers, or answers with random bytes,
  - is unplugged and plugged in again,
  - or is on a link whose device has `configure: false`
THEN the stream starts only because the daemon asked; the calibration meets the robust bar
(scale 5e-4, offset 2e-4 rad/s, as in test_replay_protocols); `status` reports what was asked,
the answers and the measured rate; a device that does not answer leaves the daemon serving with
"problem":"rate_too_low" and one log line per episode; the daemon writes nothing but HEARTBEAT,
COMMAND_LONG and REQUEST_DATA_STREAM frames, and nothing at all with `configure: false`.

usage: stream_requests.py BUILD_DIR        exit 77 when node or node-mavlink is missing
"""
import json
import os
import shutil
import subprocess
import sys
import threading
import time
import tty

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "reliability"))
import daemon_harness as h  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
AUTOPILOT = os.path.join(HERE, "mavlink_autopilot.js")
# Liveness bound only: generous, so that sanitizer builds pass too.
BOUND_S = 90.0
# Device time runs this much faster than the wall clock: the 400 s experiment takes 20 s.
SPEED = 20
SCALE_BAR = 5e-4
BIAS_BAR_RADPS = 2e-4
# The companion's messages: HEARTBEAT, REQUEST_DATA_STREAM, COMMAND_LONG.
DAEMON_MESSAGES = {0, 66, 76}

checker = h.Checker()
check_lock = threading.Lock()


def check(condition, what):
    with check_lock:
        return checker.check(condition, what)


class Autopilot:
    """mavlink_autopilot.js on a fresh pty, LINK pointing at the slave."""

    def __init__(self, link, samples, args, log_path):
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        if os.path.lexists(link):
            os.unlink(link)
        os.symlink(os.ttyname(self.slave), link)
        self.events = []
        self.lock = threading.Lock()
        self.log = open(log_path, "ab")
        self.process = subprocess.Popen(
            ["node", AUTOPILOT, "--fd", str(self.master), "--samples", samples, "--speed", str(SPEED), *args],
            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=self.log, pass_fds=(self.master,))
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.process.stdout:
            try:
                e = json.loads(line)
            except ValueError:
                continue
            e["seen_at"] = time.monotonic()
            with self.lock:
                self.events.append(e)

    def find(self, kind):
        with self.lock:
            return [e for e in self.events if e.get("event") == kind]

    def wait(self, kind, timeout_s=BOUND_S):
        return h.wait_for(lambda: self.find(kind), timeout_s, 0.05)

    def stop(self):
        """SIGTERM; returns the summary event (what it received)."""
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self.reader.join(timeout=5)
        for fd in (self.master, self.slave):
            try:
                os.close(fd)
            except OSError:
                pass
        self.log.close()
        summary = self.find("summary")
        return summary[0] if summary else {}


def device(link, configure=None):
    d = {"name": "autopilot", "transport": "serial", "path": link, "protocol": "mavlink", "baud": 921600}
    if configure is not None:
        d["configure"] = configure
    return d


def status_of(client):
    return client.call("status")["devices"][0]


def meets_bar(name, client, truth):
    served = client.call("calibration", {"device": "autopilot"})
    for i in range(3):
        check(abs(served["scale"][i] - truth["scale"][i]) <= SCALE_BAR,
              "%s: scale[%d] %.6f within %g of %.6f" % (name, i, served["scale"][i], SCALE_BAR, truth["scale"][i]))
        check(abs(served["bias_radps"][i] - truth["bias_radps"][i]) <= BIAS_BAR_RADPS,
              "%s: offset[%d] %.6f within %g of %.6f" % (name, i, served["bias_radps"][i], BIAS_BAR_RADPS,
                                                          truth["bias_radps"][i]))
    return served


def only_companion_frames(name, summary):
    received = {int(k) for k in summary.get("received", {})}
    check(received <= DAEMON_MESSAGES, "%s: the daemon sent only HEARTBEAT, REQUEST_DATA_STREAM and "
          "COMMAND_LONG (got %s)" % (name, sorted(received)))
    check(summary.get("bad_crc", -1) == 0 and summary.get("invalid_packets", -1) == 0,
          "%s: every frame the daemon wrote is valid MAVLink (%s)" % (name, summary))


def run_to_end(name, work, paths, samples, truth, autopilot_args, expect):
    """One autopilot, one daemon, the whole experiment; `expect(status, autopilot, daemon)`."""
    directory = os.path.join(work, name)
    os.makedirs(directory)
    link = os.path.join(directory, "ttyAUTOPILOT")
    pilot = Autopilot(link, samples, autopilot_args, os.path.join(directory, "autopilot.log"))
    daemon = h.start_daemon(paths, directory, h.base_config(directory, [device(link)]))
    started = time.monotonic()
    try:
        client = daemon.connect(BOUND_S)
        client.call("status")
        check(pilot.wait("streaming"), "%s: the autopilot was asked to stream" % name)
        streaming = pilot.find("streaming")
        if streaming:
            print("%s: streaming %.2f s after the daemon started" % (name, streaming[0]["seen_at"] - started),
                  flush=True)
        check(pilot.wait("end"), "%s: the autopilot sent the whole experiment" % name)
        # every sample sent has reached the filter once the sample count stops growing
        last = {"samples": -1}

        def settled():
            s = status_of(client)
            done = s["samples"] == last["samples"] and s["samples"] > 0
            last["samples"] = s["samples"]
            return done
        h.wait_for(settled, BOUND_S, 0.5)
        status = status_of(client)
        served = meets_bar(name, client, truth)
        expect(status, pilot, daemon)
        print("%s: scale %s offset %s; configure %s" % (
            name, ["%.5f" % v for v in served["scale"]], ["%.6f" % v for v in served["bias_radps"]],
            json.dumps(status.get("configure"))), flush=True)
        client.close()
    finally:
        daemon.stop()
        only_companion_frames(name, pilot.stop())
    print("%s: %.1f s" % (name, time.monotonic() - started), flush=True)


def accepting(work, paths, samples, truth):
    def expect(status, pilot, daemon):
        c = status.get("configure", {})
        check(c.get("stage") == "accepted", "accept: stage accepted (%s)" % c.get("stage"))
        check((c.get("requested") or {}).get("message") == "HIGHRES_IMU", "accept: HIGHRES_IMU requested")
        check(c.get("acks", {}).get("MAV_RESULT_ACCEPTED", 0) >= 1, "accept: the ACCEPTED answer is counted")
        check(c.get("own") == {"sysid": 1, "compid": 194}, "accept: the daemon is component 1/194 (%s)" % c.get("own"))
        check((c.get("autopilot") or {}).get("autopilot") == 12, "accept: PX4 heard")
        # the 2 Hz default SCALED_IMU does not repeat samples: it is filtered
        check(status["decoder"]["filtered"] > 0, "accept: the default SCALED_IMU stream is filtered")
        commands = [e for e in pilot.find("command") if e["command"] == 511]
        check(len(commands) >= 1 and commands[0]["param1"] == 105 and commands[0]["param2"] == 5000,
              "accept: SET_MESSAGE_INTERVAL(HIGHRES_IMU, 5000 us) (%s)" % commands[:1])
        check(commands and commands[0]["target"] == [1, 1], "accept: addressed to the autopilot 1/1")
        check("problem" not in status, "accept: no problem (%s)" % status.get("problem_text"))
    run_to_end("accept", work, paths, samples, truth, ["--autopilot", "px4", "--supports", "105",
                                                       "--default-scaled-imu-hz", "2"], expect)


def denying(work, paths, samples, truth):
    def expect(status, pilot, daemon):
        c = status.get("configure", {})
        check(c.get("stage") == "data_stream_requested", "deny: fell back to REQUEST_DATA_STREAM (%s)" % c.get("stage"))
        check(c.get("acks", {}).get("MAV_RESULT_DENIED", 0) == 3,
              "deny: HIGHRES_IMU, SCALED_IMU and RAW_IMU denied (%s)" % c.get("acks"))
        asked = [e["param1"] for e in pilot.find("command") if e["command"] == 511]
        check(asked == [105, 26, 27], "deny: asked for 105, 26, 27 in order (%s)" % asked)
        requests = pilot.find("request_data_stream")
        check(requests and requests[0]["stream"] == 1 and requests[0]["rate_hz"] == 200,
              "deny: REQUEST_DATA_STREAM RAW_SENSORS at 200 Hz (%s)" % requests[:1])
        denied_lines = [line for line in daemon.log_text().splitlines() if "MAV_RESULT_DENIED" in line]
        check(len(denied_lines) == 1, "deny: one log line for the episode (%d)" % len(denied_lines))
    run_to_end("deny", work, paths, samples, truth, ["--autopilot", "ardupilot", "--answer", "deny",
                                                     "--data-stream"], expect)


def garbage(work, paths, samples, truth):
    def expect(status, pilot, daemon):
        c = status.get("configure", {})
        check(c.get("ack_timeouts") == 1, "garbage: no COMMAND_ACK counted as a timeout (%s)" % c)
        check(c.get("stage") == "data_stream_requested", "garbage: fell back (%s)" % c.get("stage"))
        confirmations = [e["confirmation"] for e in pilot.find("command")]
        check(confirmations == [0, 1, 2, 3], "garbage: four attempts, confirmation 0..3 (%s)" % confirmations)
        check(status["counters"]["decode_errors"] + status["counters"]["resyncs"] > 0,
              "garbage: the random answers are counted by the decoder")
    run_to_end("garbage", work, paths, samples, truth, ["--autopilot", "ardupilot", "--answer", "garbage",
                                                        "--data-stream"], expect)


def silent(work, paths, samples):
    directory = os.path.join(work, "silent")
    os.makedirs(directory)
    link = os.path.join(directory, "ttyAUTOPILOT")
    pilot = Autopilot(link, samples, ["--answer", "silent"], os.path.join(directory, "autopilot.log"))
    daemon = h.start_daemon(paths, directory, h.base_config(directory, [device(link)]))
    try:
        client = daemon.connect(BOUND_S)
        check(h.wait_for(lambda: status_of(client).get("configure", {}).get("stage") == "not_streaming",
                         BOUND_S, 0.2), "silent: the daemon gives up asking")
        status = status_of(client)
        check(status.get("problem") == "rate_too_low", "silent: problem rate_too_low (%s)" % status.get("problem"))
        check("keeps listening" in status.get("problem_text", ""), "silent: the text says it keeps listening")
        check(daemon.alive() and client.call("status") is not None, "silent: the daemon keeps serving")
        check(pilot.find("streaming") == [], "silent: nothing streamed")
        lines = [line for line in daemon.log_text().splitlines() if "did not answer" in line]
        check(len(lines) == 1, "silent: one log line for the episode (%d)" % len(lines))
        client.close()
    finally:
        daemon.stop()
        only_companion_frames("silent", pilot.stop())


def silent_link(work, paths, samples):
    """configure: false: not one byte goes to the device, and so nothing streams."""
    directory = os.path.join(work, "off")
    os.makedirs(directory)
    link = os.path.join(directory, "ttyAUTOPILOT")
    pilot = Autopilot(link, samples, [], os.path.join(directory, "autopilot.log"))
    daemon = h.start_daemon(paths, directory, h.base_config(directory, [device(link, configure=False)]))
    try:
        client = daemon.connect(BOUND_S)
        check(h.wait_for(lambda: status_of(client)["counters"]["frames"] >= 3, BOUND_S, 0.2),
              "off: the autopilot's heartbeats are read")
        status = status_of(client)
        check("configure" not in status, "off: no configurer in status")
        check(status["samples"] == 0, "off: no sample, since nothing was asked")
        client.close()
    finally:
        daemon.stop()
        summary = pilot.stop()
        check(summary.get("bytes_received") == 0, "off: the daemon wrote nothing (%s)" % summary)


def replug(work, paths, samples):
    """Unplugged and plugged in again: the new autopilot is asked again."""
    directory = os.path.join(work, "replug")
    os.makedirs(directory)
    link = os.path.join(directory, "ttyAUTOPILOT")
    first = Autopilot(link, samples, [], os.path.join(directory, "autopilot1.log"))
    daemon = h.start_daemon(paths, directory, h.base_config(directory, [device(link)]))
    try:
        client = daemon.connect(BOUND_S)
        check(first.wait("streaming"), "replug: the first autopilot was asked")
        only_companion_frames("replug", first.stop())
        second = Autopilot(link, samples, [], os.path.join(directory, "autopilot2.log"))
        check(second.wait("streaming"), "replug: the autopilot plugged in again was asked again")
        status = status_of(client)
        check(status["reconnects"] >= 1, "replug: the reader reconnected")
        check(status["configure"]["request_cycles"] >= 2, "replug: two request cycles (%s)" % status["configure"])
        client.close()
        only_companion_frames("replug", second.stop())
    finally:
        daemon.stop()


def main():
    build = h.build_dir_from_argv()
    paths = h.Paths(build)
    if shutil.which("node") is None:
        print("node is not installed")
        return 77
    probe = subprocess.run(["node", "-e", "require('node-mavlink')"], cwd=HERE, capture_output=True)
    if probe.returncode != 0:
        print("the npm package node-mavlink is not installed (tools/setup.sh test installs it)")
        return 77
    work = h.scratch_dir("imucal-stream-requests-")
    samples = os.path.join(work, "paper.csv")
    truth_path = os.path.join(work, "truth.json")
    subprocess.run([paths.imucal, "sim", "paper", "--seed", "7", "--scale", "1.05,0.93,1.08",
                    "--bias-radps", "0.03,-0.02,0.04", "-o", samples, "--truth", truth_path],
                   check=True, timeout=120)
    with open(truth_path) as f:
        truth = json.load(f)
    short = os.path.join(work, "static.csv")
    subprocess.run([paths.imucal, "sim", "static", "--duration-s", "60", "-o", short], check=True, timeout=120)

    scenarios = [
        threading.Thread(target=accepting, args=(work, paths, samples, truth)),
        threading.Thread(target=denying, args=(work, paths, samples, truth)),
        threading.Thread(target=garbage, args=(work, paths, samples, truth)),
        threading.Thread(target=silent, args=(work, paths, short)),
        threading.Thread(target=silent_link, args=(work, paths, short)),
        threading.Thread(target=replug, args=(work, paths, short)),
    ]
    for t in scenarios:
        t.start()
    for t in scenarios:
        t.join()
    return h.remove_scratch(work, checker.finish())


if __name__ == "__main__":
    sys.exit(main())
