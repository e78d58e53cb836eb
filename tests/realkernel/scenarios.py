#!/usr/bin/env python3
"""imucald on a real Linux kernel: SocketCAN on vcan and hidraw on uhid (docs/real_kernel_tests.md).

    scenarios.py prepare BUILD WORK   on the host: simulated captures, frames, configuration
    scenarios.py guest BUILD WORK     in the guest (tools/realkernel/run.sh): the scenarios
    scenarios.py report WORK          on the host: the figures of the last guest run

`guest` runs every scenario against one imucald, prints what it measured and each failed check,
writes WORK/results.json and exits 1 when any check failed. Standard library only.

The devices, all read by the same daemon at once:
  car        Bosch MM7.10 layout (classic CAN, three frames a sample) on vcan0, played by
             canplayer from `imucal sim paper --protocol candump --layout bosch-mm7`, while
             cangen floods vcan0 with frames the daemon's CAN_RAW filter must keep out
  carfd      tests/realkernel/fd_imu.json (one 64-byte CAN FD frame a sample, 29-bit id) on
             vcan1 (CAN FD MTU), played by canplayer, while cangen floods vcan1 with CAN FD frames
  dualsense  a DualSense (054c:0ce6) on /dev/uhid (uhid_pad.py), found by `match`
  ds4        a DualShock 4 (054c:05c4) on /dev/uhid, found by `match`
Phase 1 plays the first PHASE1_S seconds of each device's simulated paper experiment. Phase 2
deletes vcan0 and unplugs both pads (UHID_DESTROY for one, closing /dev/uhid for the other)
while the daemon runs, waits until the daemon reports them waiting, adds vcan0 and plugs the
pads in again, and plays PHASE2_S seconds more.
"""
import json
import os
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(SOURCE, "python"))
import imucal_client  # noqa: E402  (the client library the package installs)

PHASE1_S = 56.0   # the paper experiment's first three rests and first two turns (about x)
PHASE2_S = 10.0   # after the replug: the next turn
PAD_RATE_HZ = 250.0  # both controllers report at 250 Hz over USB
BIAS_RADPS = "0.03,-0.02,0.04"
# Half the paper experiment's gyro noise (0.005 rad/s a sample): over the full 400 s the
# accelerometer-only offset sigma is 6.6e-5 rad/s, so the bar below stands at 3 sigma; over the
# PHASE1_S seconds here it would be 7e-5 to 1e-4 (2 to 3 sigma), more where CAN frames arrive
# late on a busy host. With half the noise it is 4.4e-5 to 5.2e-5 in a replay: the bar stands at
# about 4 sigma.
GYRO_NOISE_RADPS = "0.0025"
SEEDS = {"car": 4, "carfd": 5, "dualsense": 6, "ds4": 7}
# The bias bar of the accelerometer-only replays (tests/integration/test_replay_protocols.cpp,
# replay_without_mag: HID and CAN devices have no magnetometer, so only the gyro offset, which
# the rests observe on every axis, is held to the bar).
BIAS_BAR_RADPS = 2e-4
# The accelerometer's offsets, on the axes the rests make observable: the project's target
# sigma for them (filter.targets.accel_offset_mps2). A pad whose calibration report were ignored
# would be 0.24 to 0.48 m/s^2 off (uhid_pad.py), a mis-scaled CAN signal more still.
ACCEL_OFFSET_TOLERANCE_MPS2 = 0.02
FD_LAYOUT = os.path.join(HERE, "fd_imu.json")
FD_ID = 0x18FF3A00
# Flood frames: (interface, cangen arguments, what the CAN_RAW filter must reject them for).
# vcan0 carries the Bosch ids 0x174, 0x178 and 0x17C as standard frames; vcan1 carries
# 0x18FF3A00 as an extended frame.
FLOODS = [
    ("vcan0", ["-e", "-I", "r", "-L", "r", "-D", "r", "-g", "4"], "random 29-bit ids"),
    ("vcan0", ["-e", "-I", "174", "-L", "8", "-D", "r", "-g", "10"], "a layout id as a 29-bit id"),
    ("vcan0", ["-R", "-I", "178", "-L", "8", "-g", "10"], "remote frames of a layout id"),
    ("vcan0", ["-I", "17D", "-L", "r", "-D", "r", "-g", "10"], "a neighbouring standard id"),
    ("vcan1", ["-f", "-b", "-e", "-I", "r", "-L", "r", "-D", "r", "-g", "5"], "CAN FD, random 29-bit ids"),
    ("vcan1", ["-f", "-I", "200", "-L", "r", "-D", "r", "-g", "10"],
     "CAN FD, the layout id's low 11 bits as a standard id"),
    ("vcan1", ["-f", "-e", "-I", "18FF3A01", "-L", "r", "-D", "r", "-g", "10"], "CAN FD, the next 29-bit id"),
]
FLOOD_SECONDS = 30.0  # each flood sends for about this long (longer on a slow guest), inside phase 1


def flood_count(args):
    gap_ms = float(args[args.index("-g") + 1])
    return int(FLOOD_SECONDS * 1000.0 / gap_ms)


# --------------------------------------------------------------------------------- prepare
def run(cmd, **kwargs):
    subprocess.run(cmd, check=True, **kwargs)


def cut_candump(src, dst_first, dst_second, first_s, second_s):
    """Splits a candump log at first_s (log time from its first line) and ends it at
    first_s + second_s; returns the line counts."""
    counts = [0, 0]
    with open(src) as f, open(dst_first, "w") as a, open(dst_second, "w") as b:
        t0 = None
        for line in f:
            t = float(line[1:line.index(")")])
            t0 = t if t0 is None else t0
            if t - t0 <= first_s:
                a.write(line)
                counts[0] += 1
            elif t - t0 <= first_s + second_s:
                b.write(line)
                counts[1] += 1
            else:
                break
    return counts


def write_fd_log(csv_path, dst, seconds):
    """The FD layout's frames for each sample of a sample CSV up to `seconds`, as candump -l
    lines ("##" with the bit-rate-switch flag); written here from the layout file's definition,
    not by imucal. Returns the line count."""
    import csv
    import struct
    count = 0
    with open(csv_path, newline="") as f, open(dst, "w") as out:
        for i, row in enumerate(csv.DictReader(f)):
            t = float(row["time_s"])
            if t > seconds:
                break
            payload = bytearray(64)
            gyro = [round(float(row[f"gyr_{axis}_radps"]) * 1e6) for axis in "xyz"]  # 1e-6 rad/s
            accel = [round(float(row[f"acc_{axis}_mps2"]) * 1e5) for axis in "xyz"]  # 1e-5 m/s^2
            for offset, value in ((0, gyro[0]), (12, accel[0]), (20, gyro[1]), (32, accel[1]),
                                  (40, gyro[2]), (60, accel[2])):
                struct.pack_into("<i", payload, offset, value)
            payload[56] = i & 0xFF  # the counter
            out.write("(%.6f) can0 %08X##1%s\n" % (1_700_000_000 + t, FD_ID, payload.hex().upper()))
            count += 1
    return count


def prepare(build, work):
    imucal = os.path.join(build, "tools", "imucal", "imucal")
    os.makedirs(work, exist_ok=True)
    manifest = {"phase1_s": PHASE1_S, "phase2_s": PHASE2_S, "devices": {}}
    sim = [imucal, "sim", "paper", "--bias-radps", BIAS_RADPS, "--gyro-noise-radps", GYRO_NOISE_RADPS]
    # car: the Bosch layout's frames, written by imucal's own candump writer
    full = os.path.join(work, "car-full.log")
    truth = os.path.join(work, "car-truth.json")
    run(sim + ["--seed", str(SEEDS["car"]), "--protocol", "candump", "--layout", "bosch-mm7",
               "-o", full, "--truth", truth])
    lines = cut_candump(full, os.path.join(work, "car-1.log"), os.path.join(work, "car-2.log"),
                        PHASE1_S, PHASE2_S)
    os.remove(full)
    manifest["devices"]["car"] = {"truth": truth, "frames": lines, "frames_per_sample": 3}
    # carfd: samples as CSV, framed here
    samples = os.path.join(work, "carfd.csv")
    truth = os.path.join(work, "carfd-truth.json")
    run(sim + ["--seed", str(SEEDS["carfd"]), "-o", samples, "--truth", truth])
    lines = write_fd_log(samples, os.path.join(work, "carfd-1.log"), PHASE1_S)
    os.remove(samples)
    # vcan1 stays while vcan0 goes: nothing is played on it in phase 2
    manifest["devices"]["carfd"] = {"truth": truth, "frames": [lines, 0], "frames_per_sample": 1}
    # the pads: samples as CSV, turned into raw counts by the emulator's own encoder; the
    # motion covers both phases and the time the replug takes
    for pad in ("dualsense", "ds4"):
        samples = os.path.join(work, pad + ".csv")
        truth = os.path.join(work, pad + "-truth.json")
        run(sim + ["--seed", str(SEEDS[pad]), "--rate-hz", str(PAD_RATE_HZ), "-o", samples,
                   "--truth", truth])
        run([sys.executable, os.path.join(HERE, "uhid_pad.py"), "encode", "--model", pad,
             "--samples", samples, "--duration-s", str(PHASE1_S + PHASE2_S + 60.0),
             "-o", os.path.join(work, pad + ".counts")], stdout=subprocess.DEVNULL)
        os.remove(samples)
        manifest["devices"][pad] = {"truth": truth}
    config = {
        "socket": {"path": "/run/imucal-realkernel/imucald.sock"},
        "state_dir": "/run/imucal-realkernel/state",
        "state_save_interval_s": 0,
        "filter": {"reference": "accel"},
        "devices": [
            {"name": "car", "transport": "socketcan", "interface": "vcan0", "protocol": "can",
             "layout": "bosch-mm7"},
            {"name": "carfd", "transport": "socketcan", "interface": "vcan1", "can_fd": True,
             "protocol": "can", "layout": FD_LAYOUT},
            {"name": "dualsense", "transport": "hidraw", "match": {"vid": "054c", "pid": "0ce6"},
             "protocol": "hid", "layout": "dualsense"},
            {"name": "ds4", "transport": "hidraw", "match": {"vid": "054c", "pid": "05c4"},
             "protocol": "hid", "layout": "ds4"},
        ],
    }
    with open(os.path.join(work, "imucald.json"), "w") as f:
        json.dump(config, f, indent=1)
    with open(os.path.join(work, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)
    print("prepared", work, json.dumps({k: v.get("frames") for k, v in manifest["devices"].items()}))


# ----------------------------------------------------------------------------------- guest
class Checks:
    def __init__(self):
        self.failed = []
        self.passed = 0

    def check(self, ok, what):
        if ok:
            self.passed += 1
        else:
            self.failed.append(what)
            print("FAIL:", what, flush=True)
        return ok


def uptime():
    with open("/proc/uptime") as f:
        return float(f.read().split()[0])


def log(*words):
    print("[%7.2f]" % uptime(), *words, flush=True)


def wait_for(what, condition, timeout_s):
    """Polls condition() until it returns something true; None after timeout_s (a liveness
    bound, never a speed requirement)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.1)
    log("timed out waiting for", what)
    return None


def sh(*cmd):
    subprocess.run(cmd, check=True)


def add_vcan(name, mtu):
    sh("ip", "link", "add", "dev", name, "type", "vcan")
    sh("ip", "link", "set", "dev", name, "mtu", str(mtu))
    sh("ip", "link", "set", "dev", name, "up")


def cpu_ticks():
    """(busy, total) jiffies of the guest's CPU, from /proc/stat."""
    with open("/proc/stat") as f:
        values = [int(v) for v in f.readline().split()[1:]]
    idle = values[3] + values[4]
    return sum(values) - idle, sum(values)


# The simulated devices stand for hardware: they run at a real-time priority, so that they send
# on time however busy the guest is; the daemon and the floods compete as usual.
DEVICE_PRIORITY = ["chrt", "-f", "10"]


def tx_packets(name):
    with open(f"/sys/class/net/{name}/statistics/tx_packets") as f:
        return int(f.read())


class PadProcess:
    """uhid_pad.py running one controller; commands on its standard input, events in a file."""

    def __init__(self, model, counts, events_path):
        self.events_path = events_path
        self.events_file = open(events_path, "w")
        self.proc = subprocess.Popen(
            DEVICE_PRIORITY + [sys.executable, os.path.join(HERE, "uhid_pad.py"), "run", "--model",
                               model, "--counts", counts, "--rate-hz", str(PAD_RATE_HZ)],
            stdin=subprocess.PIPE, stdout=self.events_file, text=True)

    def send(self, command):
        self.proc.stdin.write(command + "\n")
        self.proc.stdin.flush()

    def finish(self):
        """Destroys the device and returns the emulator's final counts."""
        self.send("quit")
        self.proc.stdin.close()
        self.proc.wait(timeout=30)
        self.events_file.close()
        with open(self.events_path) as f:
            stats = [e for e in map(json.loads, f) if e.get("event") == "stats"]
        return stats[-1] if stats else {}


PAD_HID_IDS = {"dualsense": "0003:0000054C:00000CE6", "ds4": "0003:0000054C:000005C4"}
DEVICES = ["car", "carfd", "dualsense", "ds4"]
UNPLUGGED = ["car", "dualsense", "ds4"]  # vcan0 and both pads go away in phase 2


def pad_nodes():
    """/dev/hidrawN of each pad, from the kernel's sysfs; None until both exist."""
    nodes = {}
    for name in os.listdir("/sys/class/hidraw"):
        with open(f"/sys/class/hidraw/{name}/device/uevent") as f:
            for line in f:
                for pad, hid_id in PAD_HID_IDS.items():
                    if line.strip() == "HID_ID=" + hid_id:
                        nodes[pad] = "/dev/" + name
    return nodes if len(nodes) == len(PAD_HID_IDS) else None


def play(log_path, interface):
    return subprocess.Popen(DEVICE_PRIORITY + ["canplayer", "-I", log_path, interface + "=can0"])


class GuestRun:
    """The scenarios in order; what the daemon reported is kept for the checks."""

    def __init__(self, build, work):
        self.build = build
        self.work = work
        self.checks = Checks()
        self.check = self.checks.check
        with open(os.path.join(work, "manifest.json")) as f:
            self.manifest = json.load(f)
        self.truth = {}
        for name, d in self.manifest["devices"].items():
            with open(d["truth"]) as f:
                self.truth[name] = json.load(f)
        self.results = {"devices": {name: {} for name in DEVICES}, "boot_s": uptime()}
        self.runtime = "/run/imucal-realkernel"
        self.client = None

    # -- the daemon's view
    def devices(self):
        return {d["name"]: d for d in self.client.call("status")["devices"]}

    def calibrations(self):
        return {n: self.client.call("calibration", {"device": n}) for n in DEVICES}

    def all_in(self, state, names):
        d = self.devices()
        return d if all(d[n]["state"] == state for n in names) else None

    # -- the steps
    def start(self):
        log("guest up; kernel", os.uname().release)
        os.makedirs(os.path.join(self.runtime, "state"), exist_ok=True)
        add_vcan("vcan0", 16)  # classic CAN only: CAN_MTU
        add_vcan("vcan1", 72)  # CAN FD: CANFD_MTU
        self.pads = {m: PadProcess(m, os.path.join(self.work, m + ".counts"),
                                   os.path.join(self.work, m + ".events")) for m in PAD_HID_IDS}
        self.nodes = wait_for("the hidraw nodes", pad_nodes, 60)
        self.check(self.nodes is not None, "the kernel created a hidraw node for each uhid device")
        log("hidraw nodes:", self.nodes)
        self.daemon_log = open(os.path.join(self.work, "imucald.log"), "w")
        self.daemon = subprocess.Popen(
            [os.path.join(self.build, "src", "imucald", "imucald"), "--config",
             os.path.join(self.work, "imucald.json")], stdout=self.daemon_log, stderr=subprocess.STDOUT)
        sock = os.path.join(self.runtime, "imucald.sock")

        def connect():
            try:
                return imucal_client.Client(sock, timeout_s=30)
            except OSError:  # not there yet, or bound and not yet listening
                return None

        self.client = wait_for("the daemon's socket", connect, 60)
        if self.client is None:
            return False
        status = wait_for("every device connected", lambda: self.all_in("connected", DEVICES), 60)
        self.check(status is not None, "every device connected at start")
        if status and self.nodes:
            for pad, node in self.nodes.items():
                self.check(status[pad].get("node") == node,
                           f"{pad}: the daemon opened {status[pad].get('node')}, the node its match names")
        log("daemon ready")
        return True

    def phase1(self):
        """The captures, with the floods beside them."""
        tx_before = {i: tx_packets(i) for i in ("vcan0", "vcan1")}
        cpu_before = cpu_ticks()
        players = [play(os.path.join(self.work, dev + "-1.log"), iface)
                   for dev, iface in (("car", "vcan0"), ("carfd", "vcan1"))]
        floods = [subprocess.Popen(["cangen", iface, "-p", "10", "-n", str(flood_count(args))] + args)
                  for iface, args, _ in FLOODS]
        for p in players:
            self.check(p.wait(timeout=PHASE1_S + 120) == 0, "canplayer (phase 1) exited 0")
        for p, (iface, _, what) in zip(floods, FLOODS):
            self.check(p.wait(timeout=120) == 0, f"cangen on {iface} ({what}) exited 0")
        busy, total = (a - b for a, b in zip(cpu_ticks(), cpu_before))
        self.results["phase1_guest_cpu_busy"] = busy / max(1, total)
        time.sleep(1.0)  # the worker serves the last ticks
        self.results["flood_frames"] = {i: sum(flood_count(a) for f, a, _ in FLOODS if f == i)
                                        for i in ("vcan0", "vcan1")}
        self.results["bus_frames_phase1"] = {i: tx_packets(i) - tx_before[i] for i in ("vcan0", "vcan1")}
        self.phase1_status = self.devices()
        self.phase1_calibration = self.calibrations()
        log("phase 1 done")

    def phase2(self):
        """vcan0 deleted and both pads unplugged while the daemon runs, then all back."""
        sh("ip", "link", "del", "dev", "vcan0")
        self.pads["dualsense"].send("unplug destroy")
        self.pads["ds4"].send("unplug close")
        gone = wait_for("vcan0 and the pads waiting", lambda: self.all_in("waiting", UNPLUGGED), 30)
        self.check(gone is not None, "vcan0 deleted and the pads unplugged: the daemon reports them waiting")
        self.unplugged_status = self.devices()
        log("unplugged:", {n: (self.unplugged_status[n]["state"], self.unplugged_status[n]["last_error"])
                           for n in UNPLUGGED})
        time.sleep(1.0)
        add_vcan("vcan0", 16)
        for pad in self.pads.values():
            pad.send("plug")
        back = wait_for("vcan0 and the pads connected again", lambda: self.all_in("connected", UNPLUGGED), 60)
        self.check(back is not None, "vcan0 added and the pads plugged in: the daemon reports them connected")
        log("reconnected")
        tx_before = tx_packets("vcan0")
        self.check(play(os.path.join(self.work, "car-2.log"), "vcan0").wait(timeout=PHASE2_S + 120) == 0,
                   "canplayer (phase 2) exited 0")
        time.sleep(1.0)
        self.results["bus_frames_phase2"] = tx_packets("vcan0") - tx_before
        self.phase2_status = self.devices()
        self.phase2_calibration = self.calibrations()
        # the pads go away for good, so that their decoders' counts are final when compared
        # with what the emulators sent
        self.pad_stats = {m: p.finish() for m, p in self.pads.items()}
        wait_for("the pads waiting", lambda: self.all_in("waiting", list(PAD_HID_IDS)), 30)
        self.final_status = self.devices()

    def stop(self):
        if self.client is not None:
            self.client.close()
        self.daemon.send_signal(signal.SIGTERM)
        self.check(self.daemon.wait(timeout=60) == 0, "imucald exited 0 at SIGTERM")
        self.daemon_log.close()
        log("daemon stopped")

    # -- the checks
    def check_device(self, name):
        """Decoding, time and calibration, for every device."""
        r = self.results["devices"][name]
        phase1, phase2 = self.phase1_status[name], self.phase2_status[name]
        truth = self.truth[name]
        for key, when, calibration in (
                ("bias_error_phase1_radps", "after phase 1", self.phase1_calibration[name]),
                ("bias_error_phase2_radps", "after the replug", self.phase2_calibration[name])):
            errors = [calibration["bias_radps"][i] - truth["bias_radps"][i] for i in range(3)]
            r[key] = errors
            for i, e in enumerate(errors):
                self.check(abs(e) <= BIAS_BAR_RADPS, f"{name}: gyro offset axis {i} {when} off by "
                           f"{e:.2e} rad/s (bar {BIAS_BAR_RADPS:.0e})")
        r["bias_sigma_phase1_radps"] = self.phase1_calibration[name]["bias_sigma_radps"]
        accel = self.phase1_calibration[name]["accel"]
        r["accel_offset_error_phase1_mps2"] = [accel["bias_mps2"][i] - truth["accel_bias_mps2"][i]
                                               for i in range(3)]
        r["accel_observable"] = accel["observable"]
        self.check(any(accel["observable"]), f"{name}: some accelerometer offset observable after phase 1")
        for i, e in enumerate(r["accel_offset_error_phase1_mps2"]):
            if accel["observable"][i]:
                self.check(abs(e) <= ACCEL_OFFSET_TOLERANCE_MPS2, f"{name}: accelerometer offset axis {i} "
                           f"off by {e:.2e} m/s^2 (tolerance {ACCEL_OFFSET_TOLERANCE_MPS2})")
        r["decoder"] = phase2["decoder"]
        r["counters"] = phase2["counters"]
        errors = {k: v for k, v in phase2["decoder"].items() if k in DECODE_ERRORS and v}
        self.check(not errors, f"{name}: no decode errors ({errors})")
        for counter in ("dropped", "non_monotonic", "time_outliers"):
            self.check(phase2["counters"][counter] == 0, f"{name}: {counter} {phase2['counters'][counter]}")
        r["samples"] = [phase1["decoder"]["samples"], phase2["decoder"]["samples"]]
        r["reconnects"] = phase2["reconnects"]

    def check_can(self):
        """Every frame played decoded, none of the flood; the interface back after deletion."""
        for name, iface in (("car", "vcan0"), ("carfd", "vcan1")):
            d = self.manifest["devices"][name]
            frames1, frames2 = d["frames"]
            per = d["frames_per_sample"]
            phase1, phase2 = self.phase1_status[name]["decoder"], self.phase2_status[name]["decoder"]
            self.results["devices"][name]["frames_played"] = [frames1, frames2]
            self.check(phase1["frames"] == frames1, f"{name}: {phase1['frames']} frames decoded in phase 1, "
                       f"{frames1} played (and none of the flood)")
            self.check(phase1["samples"] == frames1 // per,
                       f"{name}: {phase1['samples']} samples in phase 1, one per {per} frame(s)")
            self.check(phase2["frames"] == frames1 + frames2 and phase2["samples"] == (frames1 + frames2) // per,
                       f"{name}: {phase2['frames']} frames, {phase2['samples']} samples after phase 2, "
                       f"{frames1 + frames2} frames played")
            bus = self.results["bus_frames_phase1"][iface]
            flood = self.results["flood_frames"][iface]
            self.check(bus == frames1 + flood, f"{iface}: {bus} frames on the bus in phase 1 = {frames1} "
                       f"played + {flood} flood")
        bus2 = self.results["bus_frames_phase2"]
        self.check(bus2 == self.manifest["devices"]["car"]["frames"][1],
                   f"vcan0: {bus2} frames on the bus in phase 2")
        self.check(self.phase2_status["car"]["reconnects"] == 1,
                   f"car: one reconnect ({self.phase2_status['car']['reconnects']})")
        self.check(self.phase2_status["carfd"]["reconnects"] == 0, "carfd: vcan1 stayed, no reconnect")
        error = self.unplugged_status["car"]["last_error"]
        self.check(error is not None and "vcan0" in error, f"car: the error names the interface ({error})")

    def check_pads(self):
        """The node found by match, the calibration read at every plug, every report decoded."""
        for pad in PAD_HID_IDS:
            s = self.pad_stats[pad]
            r = self.results["devices"][pad]
            phase1, phase2 = self.phase1_status[pad], self.phase2_status[pad]
            r["emulator"] = s
            r["calibration_report"] = [phase1.get("calibration_report"), phase2.get("calibration_report")]
            self.check(r["calibration_report"] == [True, True],
                       f"{pad}: the daemon applied the calibration feature report, before and after the replug")
            self.check(s.get("feature_reports") == 2,
                       f"{pad}: the feature report was read at each plug ({s.get('feature_reports')})")
            self.check(s.get("plugs") == 2 and s.get("opens") == 2,
                       f"{pad}: two plugs, each opened by the daemon ({s})")
            self.check(phase2["reconnects"] == 1, f"{pad}: one reconnect ({phase2['reconnects']})")
            # the replugged controller's clock starts anew, behind the old timeline
            restarts = phase2["counters"]["clock_restarts"]
            self.check(restarts == 1, f"{pad}: the new sensor clock is one clock restart ({restarts})")
            self.check(phase2["decoder"]["samples"] > phase1["decoder"]["samples"] + PAD_RATE_HZ * PHASE2_S / 2,
                       f"{pad}: samples flow again after the replug ({phase1['decoder']['samples']} -> "
                       f"{phase2['decoder']['samples']})")
            # Every report sent while the daemon had the node open is decoded. Reports sent
            # between the kernel's open and the emulator's reading of UHID_OPEN are decoded too
            # but not counted as sent while open: the allowance.
            got = self.final_status[pad]["decoder"]["frames"]
            sent = s.get("reports_while_open", 0)
            r["reports_decoded"] = got
            r["reports_sent_while_open"] = sent
            r["offset_error_with_nominal_scales_radps"] = nominal_scale_errors(pad, self.truth[pad])
            self.check(sent <= got <= sent + OPEN_ALLOWANCE_REPORTS,
                       f"{pad}: {got} reports decoded of {sent} sent while the daemon had it open")

    def finish(self):
        # what the daemon reported, for a look after a failure
        self.results["status"] = {"phase1": self.phase1_status, "unplugged": self.unplugged_status,
                                  "phase2": self.phase2_status, "final": self.final_status}
        self.results["calibration"] = {"phase1": self.phase1_calibration, "phase2": self.phase2_calibration}
        self.results["failed"] = self.checks.failed
        self.results["passed"] = self.checks.passed
        self.results["guest_s"] = uptime()
        with open(os.path.join(self.work, "results.json"), "w") as f:
            json.dump(self.results, f, indent=1)
        print_report(self.results)
        print("realkernel: %d passed, %d failed" % (self.checks.passed, len(self.checks.failed)), flush=True)
        return 1 if self.checks.failed else 0


DECODE_ERRORS = ("checksum_errors", "malformed", "oversize", "sequence_errors", "unknown_messages",
                 "filtered", "resyncs")
OPEN_ALLOWANCE_REPORTS = 50  # 0.2 s of reports at 250 Hz


def guest(build, work):
    run = GuestRun(build, work)
    if not run.start():
        run.daemon.kill()
        print("realkernel: imucald did not open its socket")
        return 1
    run.phase1()
    run.phase2()
    run.stop()
    for name in DEVICES:
        run.check_device(name)
    run.check_can()
    run.check_pads()
    return run.finish()


def nominal_scale_errors(model, truth):
    """The gyro offset errors the pad's data would give if decoded with the nominal scales
    (2048 deg/s at 32767 counts) instead of the calibration it reports."""
    sys.path.insert(0, HERE)
    import uhid_pad
    gyro_counts, _ = uhid_pad.counts_per_unit(model)
    return [b * (gyro_counts[i] * 2048 / 32767 - 1) for i, b in enumerate(truth["bias_radps"])]


def print_report(results):
    print("device     frames/samples  decode errors  gyro offset error after phase 1 / after replug (rad/s)")
    for name, r in results["devices"].items():
        d = r["decoder"]
        errs = sum(d[k] for k in DECODE_ERRORS)
        e1 = " ".join("%+.1e" % e for e in r["bias_error_phase1_radps"])
        e2 = " ".join("%+.1e" % e for e in r["bias_error_phase2_radps"])
        s1 = " ".join("%.0e" % s for s in r["bias_sigma_phase1_radps"])
        print(f"{name:10} {d['frames']:7}/{d['samples']:<7} {errs:6}         {e1} (sigma {s1}) / {e2}")
    for name, r in results["devices"].items():
        if "emulator" in r:
            e = r["emulator"]
            print(f"{name}: {e.get('reports')} reports sent, {r['reports_sent_while_open']} while open, "
                  f"{r['reports_decoded']} decoded; {e.get('feature_reports')} calibration feature reports "
                  f"answered, applied at each open: {r['calibration_report']}; {e.get('skipped')} skipped by "
                  "the emulator; "
                  "nominal scales would have left the offsets off by "
                  + " ".join("%+.1e" % v for v in r["offset_error_with_nominal_scales_radps"]) + " rad/s")
    for name, r in results["devices"].items():
        print(f"{name}: accelerometer offset error after phase 1 (observable axes) "
              + " ".join("%+.1e" % e if o else "-" for e, o in zip(r["accel_offset_error_phase1_mps2"], r["accel_observable"]))
              + " m/s^2")
    print("flood frames sent:", results.get("flood_frames"), "bus frames in phase 1:",
          results.get("bus_frames_phase1"), "in phase 2 (vcan0):", results.get("bus_frames_phase2"))
    print("guest: python up at %.1f s after boot, all scenarios done at %.1f s; the guest's CPU was %.0f %% busy "
          "in phase 1" % (results["boot_s"], results["guest_s"], 100 * results["phase1_guest_cpu_busy"]))


def report(work):
    with open(os.path.join(work, "results.json")) as f:
        print_report(json.load(f))


def main():
    if len(sys.argv) == 4 and sys.argv[1] == "prepare":
        prepare(os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3]))
    elif len(sys.argv) == 4 and sys.argv[1] == "guest":
        sys.exit(guest(os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3])))
    elif len(sys.argv) == 3 and sys.argv[1] == "report":
        report(sys.argv[2])
    else:
        sys.exit(__doc__.split("\n\n")[1])


if __name__ == "__main__":
    main()
