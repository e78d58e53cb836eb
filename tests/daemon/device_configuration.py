#!/usr/bin/env python3
"""imucald asks each device for the stream calibration needs (docs/device_configuration.md).

The peers run behind pseudo-terminals and are not imucald's own encoders: a MAVLink autopilot
(tests/daemon/mavlink_autopilot.js, written with node-mavlink) that streams an IMU message only
once it is asked to, and a WitMotion WT901 (tests/daemon/witmotion_sensor.py, written from the
datasheet) that starts at 10 Hz and 9600 bit/s and takes settings only after the unlock.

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
COMMAND_LONG, REQUEST_DATA_STREAM and PARAM_REQUEST_READ frames, and nothing at all with
`configure: false`; `imucalctl apply` is refused where `allow_apply` is off.

AND WHEN the autopilot corrects its sensors with calibration parameters of its own (60 % of the
true offsets) and the device has `allow_apply: true`
THEN the daemon reads those parameters; `imucalctl export --format px4` writes offsets that are
the true ones within the bar; that file loads back into the emulator with the same values; and
`imucalctl apply` sets exactly them, each confirmed by the autopilot's PARAM_VALUE.

AND WHEN it reads the WitMotion sensor
  - at 9600 bit/s with `configure.baud` 115200,
  - with `options.persist`, unplugged and plugged in again,
  - as a clone that ignores the unlock,
  - or with `configure: false`
THEN the daemon unlocks, switches the bit rate (the sensor checks the port's speed), sets the
content and 200 Hz, saves only with `persist`, reads the registers back, and meets the same bar;
the clone is reported as "rate_too_low" naming the ignored unlock, logged once.

usage: device_configuration.py BUILD_DIR        exit 77 when node or node-mavlink is missing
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
SENSOR = os.path.join(HERE, "witmotion_sensor.py")
# Liveness bound only: generous, so that sanitizer builds pass too.
BOUND_S = 90.0
# Device time runs this much faster than the wall clock: the 400 s experiment takes 20 s.
SPEED = 20
SCALE_BAR = 5e-4
BIAS_BAR_RADPS = 2e-4
# The companion's messages: HEARTBEAT, PARAM_REQUEST_READ, REQUEST_DATA_STREAM, COMMAND_LONG;
# PARAM_SET (23) only when a client applies a calibration.
DAEMON_MESSAGES = {0, 20, 66, 76}

checker = h.Checker()
check_lock = threading.Lock()


def check(condition, what):
    with check_lock:
        return checker.check(condition, what)


class Peer:
    """A device emulator on a fresh pty, LINK pointing at the slave; `command` gets --fd N."""

    def __init__(self, link, command, log_path):
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        if os.path.lexists(link):
            os.unlink(link)
        os.symlink(os.ttyname(self.slave), link)
        self.events = []
        self.lock = threading.Lock()
        self.log = open(log_path, "ab")
        self.process = subprocess.Popen(
            [*command, "--fd", str(self.master)],
            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=self.log, pass_fds=(self.master,))
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()
        # a device listens from the moment it is plugged in: no byte may wait for it
        if not self.wait("ready"):
            raise SystemExit("the emulator %s did not start" % command[1])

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


def Autopilot(link, samples, args, log_path):
    return Peer(link, ["node", AUTOPILOT, "--samples", samples, "--speed", str(SPEED), *args], log_path)


def Sensor(link, samples, args, log_path, speed=SPEED):
    return Peer(link, [sys.executable, SENSOR, "--samples", samples, "--speed", str(speed), *args], log_path)


def device(link, configure=None):
    d = {"name": "dev", "transport": "serial", "path": link, "protocol": "mavlink", "baud": 921600}
    if configure is not None:
        d["configure"] = configure
    return d


def status_of(client):
    return client.call("status")["devices"][0]


def meets_bar(name, client, truth):
    served = client.call("calibration", {"device": "dev"})
    for i in range(3):
        check(abs(served["scale"][i] - truth["scale"][i]) <= SCALE_BAR,
              "%s: scale[%d] %.6f within %g of %.6f" % (name, i, served["scale"][i], SCALE_BAR, truth["scale"][i]))
        check(abs(served["bias_radps"][i] - truth["bias_radps"][i]) <= BIAS_BAR_RADPS,
              "%s: offset[%d] %.6f within %g of %.6f" % (name, i, served["bias_radps"][i], BIAS_BAR_RADPS,
                                                          truth["bias_radps"][i]))
    return served


def only_companion_frames(name, summary):
    received = {int(k) for k in summary.get("received", {})}
    check(received <= DAEMON_MESSAGES, "%s: the daemon sent only HEARTBEAT, PARAM_REQUEST_READ, "
          "REQUEST_DATA_STREAM and COMMAND_LONG (got %s)" % (name, sorted(received)))
    check(summary.get("bad_crc", -1) == 0 and summary.get("invalid_packets", -1) == 0,
          "%s: every frame the daemon wrote is valid MAVLink (%s)" % (name, summary))


def run_to_end(name, work, paths, truth, start_peer, dev, expect, frames_check=None):
    """One emulator, one daemon, the whole experiment; then `expect(streaming, status, peer,
    daemon)` with `streaming` the status once the rate asked for arrived and `status` the one at
    the end. (At the end the stream has stopped, and the daemon rightly reports that and asks
    again: the stage and the problem are judged while it streams.)

    start_peer(link, log_path) starts the emulator; dev(link) is the daemon's device entry;
    frames_check(name, summary) judges what the emulator received."""
    frames_check = frames_check or only_companion_frames
    peer, daemon, _, _ = start(work, paths, name, start_peer, dev)
    started = time.monotonic()
    try:
        client = daemon.connect(BOUND_S)
        client.call("status")
        check(peer.wait("streaming"), "%s: the device was asked to stream" % name)
        streaming = peer.find("streaming")
        if streaming:
            print("%s: streaming %.2f s after the daemon started" % (name, streaming[-1]["seen_at"] - started),
                  flush=True)
        at_rate = {"status": {}}

        def rate_arrived():
            # both once-a-second meters past the start: the configurer's, by the samples' clock,
            # and the worker's, by the wall clock (whose last window may still hold the slow
            # stream of before the request); and the configurer done judging
            s = status_of(client)
            c = s.get("configure", {})
            if (c.get("measured_rate_hz", 0.0) >= 190.0 and s["rates_hz"]["gyro"] >= 190.0 and
                    c.get("stage") not in ("requesting", "sending", "verifying")):
                at_rate["status"] = s
                return True
            return False
        check(h.wait_for(rate_arrived, BOUND_S, 0.1), "%s: the rate asked for arrives" % name)
        check(peer.wait("end"), "%s: the device sent the whole experiment" % name)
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
        expect(at_rate["status"], status, peer, daemon)
        print("%s: scale %s offset %s; configure %s" % (
            name, ["%.5f" % v for v in served["scale"]], ["%.6f" % v for v in served["bias_radps"]],
            json.dumps(status.get("configure"))), flush=True)
        client.close()
    finally:
        daemon.stop()
        frames_check(name, peer.stop())
    print("%s: %.1f s" % (name, time.monotonic() - started), flush=True)


def start(work, paths, name, start_peer, dev):
    """A scratch directory, the emulator on a pty there, and imucald reading it."""
    directory = os.path.join(work, name)
    os.makedirs(directory)
    link = os.path.join(directory, "ttyDEVICE")
    peer = start_peer(link, os.path.join(directory, "peer.log"))
    daemon = h.start_daemon(paths, directory, h.base_config(directory, [dev(link)]))
    return peer, daemon, link, directory


def autopilot_run(name, work, paths, samples, truth, args, expect):
    run_to_end(name, work, paths, truth, lambda link, log: Autopilot(link, samples, args, log), device, expect)


def accepting(work, paths, samples, truth):
    def expect(streaming, status, pilot, daemon):
        during = streaming.get("configure", {})
        check(during.get("stage") == "accepted", "accept: stage accepted (%s)" % during.get("stage"))
        check((during.get("requested") or {}).get("message") == "HIGHRES_IMU", "accept: HIGHRES_IMU requested")
        check("problem" not in streaming, "accept: no problem while it streams (%s)" % streaming.get("problem_text"))
        c = status.get("configure", {})
        check(c.get("acks", {}).get("MAV_RESULT_ACCEPTED", 0) >= 1, "accept: the ACCEPTED answer is counted")
        check(c.get("own") == {"sysid": 1, "compid": 194}, "accept: the daemon is component 1/194 (%s)" % c.get("own"))
        check((c.get("autopilot") or {}).get("autopilot") == 12, "accept: PX4 heard")
        # the 2 Hz default SCALED_IMU does not repeat samples: it is filtered
        check(status["decoder"]["filtered"] > 0, "accept: the default SCALED_IMU stream is filtered")
        commands = [e for e in pilot.find("command") if e["command"] == 511]
        check(len(commands) >= 1 and commands[0]["param1"] == 105 and commands[0]["param2"] == 5000,
              "accept: SET_MESSAGE_INTERVAL(HIGHRES_IMU, 5000 us) (%s)" % commands[:1])
        check(commands and commands[0]["target"] == [1, 1], "accept: addressed to the autopilot 1/1")
        # apply is off unless the configuration allows it: refused, and nothing is set
        refused = imucalctl(daemon, "apply", "dev")
        check(refused.returncode == 1 and "allow_apply" in refused.stderr,
              "accept: apply refused without allow_apply (%d, %s)" % (refused.returncode, refused.stderr.strip()))
    autopilot_run("accept", work, paths, samples, truth, ["--autopilot", "px4", "--supports", "105",
                                                       "--default-scaled-imu-hz", "2"], expect)


def imucalctl(daemon, *args):
    program = os.path.join(daemon.paths.build, "tools", "imucalctl", "imucalctl")
    return subprocess.run([program, "--socket", daemon.socket_path, *args], capture_output=True, text=True,
                          timeout=BOUND_S)


def parameter_file(path):
    """A QGroundControl .params file's values, read after its format (5 tab-separated fields)."""
    values = {}
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            vehicle, component, name, value, kind = line.rstrip("\n").split("\t")
            values[name] = float(value)
    return values


def applying(work, paths, samples, truth):
    """PX4 with its own offsets, 60 % of the true ones: export, load back, apply."""
    directory = os.path.join(work, "apply-input")
    os.makedirs(directory)
    initial = os.path.join(directory, "initial.params")
    own = [0.6 * b for b in truth["bias_radps"]]
    with open(initial, "w") as f:
        f.write("# Onboard parameters for Vehicle 1\n")
        for axis, value in zip("XYZ", own):
            f.write("1\t1\tCAL_GYRO0_%sOFF\t%.9g\t9\n" % (axis, value))
    residual = dict(truth, bias_radps=[b - o for b, o in zip(truth["bias_radps"], own)])
    exported = {}

    def expect(streaming, status, pilot, daemon):
        parameters = status.get("configure", {}).get("parameters", {})
        check(parameters.get("read") == parameters.get("asked") and parameters.get("asked", 0) >= 20,
              "apply: every calibration parameter read (%s of %s)" % (parameters.get("read"), parameters.get("asked")))
        check(abs(parameters.get("values", {}).get("CAL_GYRO0_XOFF", 0) - own[0]) < 1e-7,
              "apply: CAL_GYRO0_XOFF read as the autopilot holds it")
        out = os.path.join(work, "apply", "exported.params")
        run = imucalctl(daemon, "export", "dev", "--format", "px4", "-o", out)
        check(run.returncode == 0, "apply: export (%s)" % run.stderr.strip())
        check("no gyro scale parameter" in run.stderr, "apply: export says the gyro scale is not held")
        if run.returncode != 0:
            return
        exported.update(parameter_file(out))
        for i, axis in enumerate("XYZ"):
            value = exported.get("CAL_GYRO0_%sOFF" % axis, float("nan"))
            check(abs(value - truth["bias_radps"][i]) <= BIAS_BAR_RADPS,
                  "apply: exported CAL_GYRO0_%sOFF %.6f within %g of the true offset %.6f" % (
                      axis, value, BIAS_BAR_RADPS, truth["bias_radps"][i]))
        # the file loads back into the autopilot with the same values
        loaded = subprocess.run(["node", AUTOPILOT, "--autopilot", "px4", "--params", out, "--print-params"],
                                capture_output=True, text=True, timeout=BOUND_S)
        values = json.loads(loaded.stdout or "{}").get("values", {})
        check(all(abs(values.get(k, float("nan")) - v) <= 1e-6 * max(1.0, abs(v)) for k, v in exported.items()),
              "apply: the exported file loads back with the same values")
        run = imucalctl(daemon, "apply", "dev")
        check(run.returncode == 0 and "confirmed" in run.stdout, "apply: every parameter confirmed (%s %s)" % (
            run.stdout.strip(), run.stderr.strip()))
        check(len(pilot.find("param_set")) == len(exported),
              "apply: one PARAM_SET per parameter (%d for %d)" % (len(pilot.find("param_set")), len(exported)))

    def frames(name, summary):
        received = {int(k) for k in summary.get("received", {})}
        check(received <= DAEMON_MESSAGES | {23}, "apply: only the companion's frames and PARAM_SET (%s)" % sorted(received))
        held = summary.get("params", {})
        check(exported and all(abs(held.get(k, float("nan")) - v) <= 1e-6 * max(1.0, abs(v))
                               for k, v in exported.items()),
              "apply: the autopilot holds the exported values")

    dev = lambda link: dict(device(link), allow_apply=True)
    run_to_end("apply", work, paths, residual, lambda link, log: Autopilot(link, samples, ["--params", initial], log),
               dev, expect, frames)


def denying(work, paths, samples, truth):
    def expect(streaming, status, pilot, daemon):
        stage = streaming.get("configure", {}).get("stage")
        check(stage == "data_stream_requested", "deny: fell back to REQUEST_DATA_STREAM (%s)" % stage)
        c = status.get("configure", {})
        denied = c.get("acks", {}).get("MAV_RESULT_DENIED", 0)
        check(denied >= 3 and denied % 3 == 0,  # a slow build may reach the next round, 30 s later
              "deny: HIGHRES_IMU, SCALED_IMU and RAW_IMU denied, each round (%s)" % c.get("acks"))
        asked = [e["param1"] for e in pilot.find("command") if e["command"] == 511]
        check(asked[:3] == [105, 26, 27], "deny: asked for 105, 26, 27 in order (%s)" % asked)
        requests = pilot.find("request_data_stream")
        check(requests and requests[0]["stream"] == 1 and requests[0]["rate_hz"] == 200,
              "deny: REQUEST_DATA_STREAM RAW_SENSORS at 200 Hz (%s)" % requests[:1])
        denied_lines = [line for line in daemon.log_text().splitlines() if "MAV_RESULT_DENIED" in line]
        # one line for the episode; a slow build may log the round 30 s later once more
        check(1 <= len(denied_lines) <= 2, "deny: one log line for the episode (%d)" % len(denied_lines))
    autopilot_run("deny", work, paths, samples, truth, ["--autopilot", "ardupilot", "--answer", "deny",
                                                     "--data-stream"], expect)


def garbage(work, paths, samples, truth):
    def expect(streaming, status, pilot, daemon):
        stage = streaming.get("configure", {}).get("stage")
        check(stage == "data_stream_requested", "garbage: fell back (%s)" % stage)
        c = status.get("configure", {})
        check(c.get("ack_timeouts", 0) >= 1, "garbage: no COMMAND_ACK counted as a timeout (%s)" % c)
        # the first round: four attempts (a slow build may reach the next round, 30 s later)
        confirmations = [e["confirmation"] for e in pilot.find("command")]
        check(confirmations[:4] == [0, 1, 2, 3] and len(confirmations) % 4 == 0,
              "garbage: four attempts a round, confirmation 0..3 (%s)" % confirmations)
        check(status["counters"]["decode_errors"] + status["counters"]["resyncs"] > 0,
              "garbage: the random answers are counted by the decoder")
    autopilot_run("garbage", work, paths, samples, truth, ["--autopilot", "ardupilot", "--answer", "garbage",
                                                        "--data-stream"], expect)


def silent(work, paths, samples):
    pilot, daemon, _, _ = start(work, paths, "silent",
                                lambda link, log: Autopilot(link, samples, ["--answer", "silent"], log), device)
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
        check(1 <= len(lines) <= 2, "silent: one log line for the episode (%d)" % len(lines))
        client.close()
    finally:
        daemon.stop()
        only_companion_frames("silent", pilot.stop())


def silent_link(work, paths, samples):
    """configure: false: not one byte goes to the device, and so nothing streams."""
    pilot, daemon, _, _ = start(work, paths, "off", lambda link, log: Autopilot(link, samples, [], log),
                                lambda link: device(link, configure=False))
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
    first, daemon, link, directory = start(work, paths, "replug",
                                           lambda link, log: Autopilot(link, samples, [], log), device)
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


def witmotion_device(baud, options=None, configure=None):
    def make(link):
        d = {"name": "dev", "transport": "serial", "path": link, "protocol": "witmotion", "baud": baud,
             "options": {"time_source": "device", **(options or {})}}
        if configure is not None:
            d["configure"] = configure
        return d
    return make


def only_commands(name, summary):
    """The daemon wrote whole WitMotion commands and nothing else."""
    check(summary.get("noise_bytes", -1) == 0 and summary.get("bytes_received", -1) == 5 * summary.get("commands", 0),
          "%s: the daemon wrote only whole commands (%s)" % (name, summary))


def writes(peer):
    return [(e["reg"], e["value"], e["taken"]) for e in peer.find("command")]


def witmotion_switching(work, paths, samples, truth):
    """A WT901 at its factory 9600 bit/s, switched to 115200 and 200 Hz; not saved."""
    def expect(streaming, status, peer, daemon):
        unlock = (0x69, 0xB588, True)
        check(writes(peer) == [unlock, (0x04, 0x06, True), unlock, (0x02, 0x17, True), (0x03, 0x0B, True)],
              "witmotion: unlock, BAUD 115200, unlock at 115200, RSW time+acc+gyro+mag, RRATE 200 Hz, no SAVE "
              "(%s)" % writes(peer))
        check([e["reg"] for e in peer.find("read")] == [0x02], "witmotion: RSW, RRATE and BAUD read back")
        during = streaming.get("configure", {})
        check(during.get("stage") == "streaming" and during.get("baud") == 115200,
              "witmotion: streaming at 115200 bit/s (%s)" % during)
        check("problem" not in streaming, "witmotion: no problem while it streams (%s)" % streaming.get("problem_text"))
        c = status.get("configure", {})
        check(c.get("registers") == {"RSW": 0x17, "RRATE": 0x0B, "BAUD": 0x06},
              "witmotion: the registers read back as written (%s)" % c.get("registers"))
    run_to_end("witmotion", work, paths, truth,
               lambda link, log: Sensor(link, samples, ["--baud", "9600"], log),
               witmotion_device(9600, configure={"baud": 115200}), expect, only_commands)


def witmotion_persist_replug(work, paths, samples):
    """options.persist: SAVE follows the settings; a sensor plugged in again is set up again."""
    first, daemon, link, directory = start(work, paths, "witmotion_replug",
                                           lambda link, log: Sensor(link, samples, ["--baud", "115200"], log),
                                           witmotion_device(115200, options={"persist": True}))
    try:
        client = daemon.connect(BOUND_S)
        check(first.wait("streaming"), "witmotion_replug: the first sensor was set up")
        check(h.wait_for(lambda: (0x00, 0, True) in writes(first), BOUND_S), "witmotion_replug: SAVE sent and taken")
        check(writes(first)[-1] == (0x00, 0, True), "witmotion_replug: SAVE after the settings (%s)" % writes(first))
        only_commands("witmotion_replug", first.stop())
        second = Sensor(link, samples, ["--baud", "115200"], os.path.join(directory, "sensor2.log"))
        check(second.wait("streaming"), "witmotion_replug: the sensor plugged in again was set up again")
        check(h.wait_for(lambda: status_of(client)["configure"]["stage"] == "streaming", BOUND_S, 0.2),
              "witmotion_replug: streaming again")
        status = status_of(client)
        check(status["configure"]["request_cycles"] >= 2, "witmotion_replug: two cycles (%s)" % status["configure"])
        client.close()
        only_commands("witmotion_replug", second.stop())
    finally:
        daemon.stop()


def witmotion_clone(work, paths, samples):
    """A clone that ignores the unlock stays at 10 Hz: reported, logged once, still served."""
    # at its own content (no time frames) samples carry their arrival time: real time, then
    peer, daemon, _, _ = start(
        work, paths, "witmotion_clone",
        lambda link, log: Sensor(link, samples, ["--baud", "115200", "--ignore-unlock"], log, speed=1),
        witmotion_device(115200))
    try:
        client = daemon.connect(BOUND_S)
        check(h.wait_for(lambda: status_of(client).get("configure", {}).get("stage") == "not_streaming",
                         BOUND_S, 0.2), "witmotion_clone: the daemon gives up asking")
        status = status_of(client)
        check(status.get("problem") == "rate_too_low", "witmotion_clone: rate_too_low (%s)" % status.get("problem"))
        check("ignores the unlock" in status.get("problem_text", ""),
              "witmotion_clone: the text names the cause (%s)" % status.get("problem_text"))
        check(abs(status["configure"]["measured_rate_hz"] - 10.0) < 1.0,
              "witmotion_clone: the sensor's own 10 Hz is measured (%s)" % status["configure"]["measured_rate_hz"])
        lines = [line for line in daemon.log_text().splitlines() if "ignores the unlock" in line]
        check(1 <= len(lines) <= 2, "witmotion_clone: one log line for the episode (%d)" % len(lines))
        check(daemon.alive(), "witmotion_clone: the daemon keeps serving")
        client.close()
    finally:
        daemon.stop()
        only_commands("witmotion_clone", peer.stop())


def witmotion_off(work, paths, samples):
    """configure: false: not one byte to the sensor, which stays at its 10 Hz."""
    peer, daemon, _, _ = start(work, paths, "witmotion_off",
                               lambda link, log: Sensor(link, samples, ["--baud", "115200"], log),
                               witmotion_device(115200, configure=False))
    try:
        client = daemon.connect(BOUND_S)
        check(h.wait_for(lambda: status_of(client)["samples"] >= 40, BOUND_S, 0.2),
              "witmotion_off: the sensor's own stream is read")
        status = status_of(client)
        check("configure" not in status, "witmotion_off: no configurer in status")
        client.close()
    finally:
        daemon.stop()
        summary = peer.stop()
        check(summary.get("bytes_received") == 0, "witmotion_off: the daemon wrote nothing (%s)" % summary)
        check(peer.find("streaming") == [], "witmotion_off: the rate was never changed")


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
    work = h.scratch_dir("imucal-device-configuration-")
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
        threading.Thread(target=applying, args=(work, paths, samples, truth)),
        threading.Thread(target=garbage, args=(work, paths, samples, truth)),
        threading.Thread(target=silent, args=(work, paths, short)),
        threading.Thread(target=silent_link, args=(work, paths, short)),
        threading.Thread(target=replug, args=(work, paths, short)),
        threading.Thread(target=witmotion_switching, args=(work, paths, samples, truth)),
        threading.Thread(target=witmotion_persist_replug, args=(work, paths, short)),
        threading.Thread(target=witmotion_clone, args=(work, paths, short)),
        threading.Thread(target=witmotion_off, args=(work, paths, short)),
    ]
    for t in scenarios:
        t.start()
    for t in scenarios:
        t.join()
    return h.remove_scratch(work, checker.finish())


if __name__ == "__main__":
    sys.exit(main())
