#!/usr/bin/env python3
"""A Sony DualSense or DualShock 4 on USB, emulated through /dev/uhid.

    uhid_pad.py encode --model dualsense|ds4 --samples SIM.csv [--duration-s S] -o COUNTS
    uhid_pad.py run --model dualsense|ds4 --counts COUNTS [--rate-hz HZ]
    uhid_pad.py check --model dualsense|ds4

It creates the HID device with the controller's real report descriptor and USB identity, so the
kernel binds a HID driver and creates a /dev/hidrawN node for it, as for the controller itself.
It answers the motion-calibration feature report (DualSense 0x05, 41 bytes; DualShock 4 over USB
0x02, 37 bytes) with the deliberately non-nominal values of CALIBRATION below, and sends input
report 0x01 (64 bytes) carrying the sample CSV's gyro and accelerometer readings in real time,
converted to raw counts with the inverse of that calibration and stamped with the controller's
own sensor clock. `encode` does the conversion beforehand (the time of each sample and its
six raw counts, struct "<d6h" a sample), so that `run` only sends; `check` prints the report
sizes the descriptor declares and the calibration report.

Everything here is written from the kernel's interfaces and the controllers' wire format, not
from imucal's encoders: struct uhid_event from <linux/uhid.h>; the input reports' layout (struct
dualsense_input_report, struct dualshock4_input_report_usb/_common) and the meaning of the
calibration report (dualsense_get_calibration_data(), dualshock4_get_calibration_data(), USB
branch) from Linux drivers/hid/hid-playstation.c.

Standard input takes commands, one a line:
    unplug destroy   UHID_DESTROY: the kernel removes the device (an unplug)
    unplug close     close /dev/uhid, which destroys the device the same way
    plug             create the device again; its sensor clock starts anew (a replug)
    quit             destroy the device and exit
Standard output reports events as JSON lines ({"event": ...}); the last one, at exit, is
{"event": "stats", ...} with the reports sent and the feature reports answered. The motion goes
on while the device is unplugged: after a replug it continues at the sample due at that time.
"""
import argparse
import csv
import json
import math
import os
import select
import struct
import sys
import time

# enum uhid_event_type, enum uhid_report_type (<linux/uhid.h>)
UHID_DESTROY = 1
UHID_START = 2
UHID_STOP = 3
UHID_OPEN = 4
UHID_CLOSE = 5
UHID_OUTPUT = 6
UHID_GET_REPORT = 9
UHID_GET_REPORT_REPLY = 10
UHID_CREATE2 = 11
UHID_INPUT2 = 12
UHID_SET_REPORT = 13
UHID_SET_REPORT_REPLY = 14
UHID_FEATURE_REPORT = 0
BUS_USB = 0x03
HID_MAX_DESCRIPTOR_SIZE = 4096
UHID_DATA_MAX = 4096
# sizeof(struct uhid_event): the type and the largest member of the union, uhid_create2_req
UHID_EVENT_SIZE = 4 + 128 + 64 + 64 + 2 + 2 + 4 * 4 + HID_MAX_DESCRIPTOR_SIZE
EIO = 5

# The report descriptors the controllers send over USB, byte for byte, as recorded from the
# devices in hid-tools (libevdev/hid-tools on freedesktop.org, hidtools/device/sony_gamepad.py,
# PS5ControllerUSB: 257 bytes, PS4ControllerUSB: 507 bytes). Written here one HID item (or a run
# of items) per string; describe_reports() below checks the report sizes they declare.
DUALSENSE_DESCRIPTOR = bytes.fromhex("".join([
    "0501 0905 a101",              # Generic Desktop, Game Pad, Collection (Application)
    "8501",                        # Report ID 1: the input report
    "0930 0931 0932 0935 0933 0934 1500 26ff00 7508 9506 8102",  # X Y Z Rz Rx Ry, 6 x 8 bit
    "0600ff 0920 9501 8102",       # vendor 0x20: 1 byte (sequence number)
    "0501 0939 1500 2507 3500 463b01 6514 7504 9501 8142 6500",  # hat switch, 4 bit, null state
    "0509 1901 290f 1500 2501 7501 950f 8102",  # 15 buttons
    "0600ff 0921 950d 8102",       # vendor 0x21: 13 bit
    "0600ff 0922 1500 26ff00 7508 9534 8102",  # vendor 0x22: 52 bytes (motion, touch, status)
    "8502 0923 952f 9102",         # output report 2, 47 bytes
    "8505 0923 9528 b102",         # feature 0x05, 40 bytes: motion calibration
    "8508 0924 952f b102",
    "8509 0924 9513 b102",
    "850a 0925 951a b102",
    "8520 0926 953f b102",
    "8521 0927 9504 b102",
    "8522 0940 953f b102",
    "8580 0928 953f b102",
    "8581 0929 953f b102",
    "8582 092a 9509 b102",
    "8583 092b 953f b102",
    "8584 092c 953f b102",
    "8585 092d 9502 b102",
    "85a0 092e 9501 b102",
    "85e0 092f 953f b102",
    "85f0 0930 953f b102",
    "85f1 0931 953f b102",
    "85f2 0932 950f b102",
    "c0",
]).replace(" ", ""))

DS4_DESCRIPTOR = bytes.fromhex("".join([
    "0501 0905 a101",              # Generic Desktop, Game Pad, Collection (Application)
    "8501",                        # Report ID 1: the input report
    "0930 0931 0932 0935 1500 26ff00 7508 9504 8102",  # X Y Z Rz, 4 x 8 bit
    "0939 1500 2507 3500 463b01 6514 7504 9501 8142 6500",  # hat switch, 4 bit, null state
    "0509 1901 290e 1500 2501 7501 950e 8102",  # 14 buttons
    "0600ff 0920 7506 9501 1500 257f 8102",  # vendor 0x20: 6 bit (report counter)
    "0501 0933 0934 1500 26ff00 7508 9502 8102",  # Rx Ry (triggers), 2 x 8 bit
    "0600ff 0921 9536 8102",       # vendor 0x21: 54 bytes (motion, touch, status)
    "8505 0922 951f 9102",         # output report 5, 31 bytes
    "8504 0923 9524 b102",
    "8502 0924 9524 b102",         # feature 0x02, 36 bytes: motion calibration (USB)
    "8508 0925 9503 b102",
    "8510 0926 9504 b102",
    "8511 0927 9502 b102",
    "8512 0602ff 0921 950f b102",
    "8513 0922 9516 b102",
    "8514 0605ff 0920 9510 b102",
    "8515 0921 952c b102",
    "0680ff",
    "8580 0920 9506 b102",
    "8581 0921 9506 b102",
    "8582 0922 9505 b102",
    "8583 0923 9501 b102",
    "8584 0924 9504 b102",
    "8585 0925 9506 b102",
    "8586 0926 9506 b102",
    "8587 0927 9523 b102",
    "8588 0928 953f b102",
    "8589 0929 9502 b102",
    "8590 0930 9505 b102",
    "8591 0931 9503 b102",
    "8592 0932 9503 b102",
    "8593 0933 950c b102",
    "8594 0934 953f b102",
    "85a0 0940 9506 b102",
    "85a1 0941 9501 b102",
    "85a2 0942 9501 b102",
    "85a3 0943 9530 b102",
    "85a4 0944 950d b102",
    "85f0 0947 953f b102",
    "85f1 0948 953f b102",
    "85f2 0949 950f b102",
    "85a7 094a 9501 b102",
    "85a8 094b 9501 b102",
    "85a9 094c 9508 b102",
    "85aa 094e 9501 b102",
    "85ab 094f 9539 b102",
    "85ac 0950 9539 b102",
    "85ad 0951 950b b102",
    "85ae 0952 9501 b102",
    "85af 0953 9502 b102",
    "85b0 0954 953f b102",
    "85e0 0957 9502 b102",
    "85b3 0955 953f b102",
    "85b4 0955 953f b102",
    "85b5 0956 953f b102",
    "85d0 0958 953f b102",
    "85d4 0959 953f b102",
    "c0",
]).replace(" ", ""))

# The calibration each emulated controller reports: int16 fields of the feature report, as
# hid-playstation.c reads them (gyro bias pitch/yaw/roll; plus/minus per axis, interleaved on
# USB; speed plus/minus in deg/s; accelerometer plus/minus per axis in counts at +-1 g). Chosen
# far from the nominal scales (2048 deg/s and 4 g at 32767 counts): read and applied, they give
# the simulated motion back; ignored, the gyro would be 3-17 % off in scale and the
# accelerometer 6-12 % off in scale and 0.24-0.48 m/s^2 in offset. The gyro bias fields are
# reported but, as in the kernel driver, not applied.
CALIBRATION = {
    "dualsense": {
        "gyro_bias": (37, -21, 15),
        "gyro_plus_minus": ((7437, -7363), (7112, -7154), (7690, -7650)),
        "gyro_speed": (540, 540),
        "accel_plus_minus": ((7800, -7200), (7000, -7800), (7600, -6800)),
    },
    "ds4": {
        "gyro_bias": (-12, 30, 8),
        "gyro_plus_minus": ((8988, -9012), (9310, -9250), (8570, -8554)),
        "gyro_speed": (520, 520),
        "accel_plus_minus": ((7700, -6900), (7500, -7900), (7180, -7820)),
    },
}

MODELS = {
    # name, product; input report: id 1, 64 bytes; gyro, accel and timestamp offsets with the
    # report id byte counted; timestamp width and ticks per second; feature report id, length
    "dualsense": {
        "name": "Sony Interactive Entertainment Wireless Controller", "product": 0x0CE6,
        "descriptor": DUALSENSE_DESCRIPTOR, "gyro": 16, "accel": 22,
        # dualsense_input_report.sensor_timestamp: u32, 1/3 us; at the first plug it starts
        # 20 s before its wrap-around, so that it wraps during the run; at a replug it starts
        # low, as on a controller powered up anew
        "timestamp": 28, "timestamp_bytes": 4, "ticks_per_s": 3_000_000,
        "clock_start": (2**32 - 20 * 3_000_000, 1_234_567),
        "feature": 0x05, "feature_length": 41,
        # 8 = hat at rest (null), sticks centred
        "idle": {1: 0x80, 2: 0x80, 3: 0x80, 4: 0x80, 8: 0x08},
    },
    "ds4": {
        "name": "Sony Computer Entertainment Wireless Controller", "product": 0x05C4,
        "descriptor": DS4_DESCRIPTOR, "gyro": 13, "accel": 19,
        # dualshock4_input_report_common.sensor_timestamp: u16, 16/3 us: wraps every 349.5 ms
        "timestamp": 10, "timestamp_bytes": 2, "ticks_per_s": 187_500,
        "clock_start": (4_321, 60_000),
        "feature": 0x02, "feature_length": 37,
        "idle": {1: 0x80, 2: 0x80, 3: 0x80, 4: 0x80, 5: 0x08},
    },
}
STANDARD_GRAVITY = 9.80665


def describe_reports(descriptor):
    """Bytes per (kind, report id), report id included, from the descriptor's main items."""
    sizes = {}
    report_size = report_count = report_id = 0
    i = 0
    while i < len(descriptor):
        prefix = descriptor[i]
        length = (0, 1, 2, 4)[prefix & 3]
        value = int.from_bytes(descriptor[i + 1:i + 1 + length], "little")
        item = prefix & 0xFC
        if item == 0x74:
            report_size = value
        elif item == 0x94:
            report_count = value
        elif item == 0x84:
            report_id = value
        elif item in (0x80, 0x90, 0xB0):
            kind = {0x80: "input", 0x90: "output", 0xB0: "feature"}[item]
            sizes[(kind, report_id)] = sizes.get((kind, report_id), 8) + report_size * report_count
        i += 1 + length
    return {key: bits // 8 for key, bits in sizes.items()}


def calibration_report(model):
    """The feature report's bytes: id, then the int16 fields of CALIBRATION, zero padded."""
    c = CALIBRATION[model]
    fields = list(c["gyro_bias"])
    for plus, minus in c["gyro_plus_minus"]:
        fields += [plus, minus]  # interleaved: pitch+, pitch-, yaw+, yaw-, roll+, roll-
    fields += list(c["gyro_speed"])
    for plus, minus in c["accel_plus_minus"]:
        fields += [plus, minus]
    body = struct.pack("<B17h", MODELS[model]["feature"], *fields)
    return body + bytes(MODELS[model]["feature_length"] - len(body))


def counts_per_unit(model):
    """Counts per deg/s for each gyro axis, and (counts per g, zero-g counts) per accel axis,
    inverting hid-playstation.c's calibration: deg/s = raw * speed_2x / (|plus - bias| +
    |minus - bias|) and g = (raw - (plus - range/2)) * 2 / range with range = plus - minus."""
    c = CALIBRATION[model]
    speed_2x = sum(c["gyro_speed"])
    gyro = [(abs(plus - bias) + abs(minus - bias)) / speed_2x
            for (plus, minus), bias in zip(c["gyro_plus_minus"], c["gyro_bias"])]
    accel = [((plus - minus) / 2, plus - (plus - minus) // 2) for plus, minus in c["accel_plus_minus"]]
    return gyro, accel


def clamp16(value):
    return max(-32768, min(32767, int(round(value))))


class Pad:
    def __init__(self, model, rows, rate_hz):
        self.model = model
        self.m = MODELS[model]
        self.rows = rows  # (time_s, six raw counts) per sample, from encode()
        self.rate_hz = rate_hz
        self.feature = calibration_report(model)
        self.fd = -1
        self.plugs = 0
        self.opened = False  # between UHID_OPEN and UHID_CLOSE: a reader has the hidraw node open
        self.stats = {"event": "stats", "model": model, "reports": 0, "reports_while_open": 0,
                      "skipped": 0, "plugs": 0, "feature_reports": 0, "other_reports": 0,
                      "opens": 0, "closes": 0}
        self.clock_origin_s = 0.0
        self.clock_start = 0

    def say(self, **event):
        print(json.dumps(event), flush=True)

    def write(self, event_type, payload):
        data = struct.pack("<I", event_type) + payload
        os.write(self.fd, data)

    def plug(self, sim_time_s):
        self.fd = os.open("/dev/uhid", os.O_RDWR | os.O_CLOEXEC)
        d = self.m["descriptor"]
        create2 = struct.pack("<128s64s64sHHIIII", self.m["name"].encode(), b"usb-emulated/input0",
                              b"", len(d), BUS_USB, 0x054C, self.m["product"], 0x0100, 0)
        self.write(UHID_CREATE2, create2 + d)
        # the sensor clock starts anew at every plug, as on a controller that was unplugged
        self.clock_origin_s = sim_time_s
        self.clock_start = self.m["clock_start"][min(self.plugs, 1)]
        self.plugs += 1
        self.stats["plugs"] = self.plugs
        self.say(event="created", model=self.model, plug=self.plugs)

    def unplug(self, how):
        if self.fd < 0:
            return
        if how == "destroy":
            self.write(UHID_DESTROY, b"")
        os.close(self.fd)
        self.fd = -1
        self.opened = False
        self.say(event="unplugged", model=self.model, how=how)

    def report(self, index):
        t, counts = self.rows[index]
        r = bytearray(64)
        r[0] = 0x01
        for offset, value in self.m["idle"].items():
            r[offset] = value
        struct.pack_into("<3h", r, self.m["gyro"], *counts[:3])
        struct.pack_into("<3h", r, self.m["accel"], *counts[3:])
        ticks = self.clock_start + round((t - self.clock_origin_s) * self.m["ticks_per_s"])
        width = self.m["timestamp_bytes"]
        at = self.m["timestamp"]
        r[at:at + width] = (ticks % (1 << (8 * width))).to_bytes(width, "little")
        return bytes(r)

    def handle_kernel_event(self):
        try:
            data = os.read(self.fd, UHID_EVENT_SIZE)
        except BlockingIOError:
            return
        if len(data) < 4:
            return
        event_type = struct.unpack_from("<I", data)[0]
        if event_type == UHID_GET_REPORT:
            request_id, rnum, rtype = struct.unpack_from("<IBB", data, 4)
            if rtype == UHID_FEATURE_REPORT and rnum == self.m["feature"]:
                reply = struct.pack("<IHH", request_id, 0, len(self.feature)) + self.feature
                self.write(UHID_GET_REPORT_REPLY, reply)
                self.stats["feature_reports"] += 1
                self.say(event="feature_report", model=self.model, report=rnum)
            else:
                self.write(UHID_GET_REPORT_REPLY, struct.pack("<IHH", request_id, EIO, 0))
                self.stats["other_reports"] += 1
        elif event_type == UHID_SET_REPORT:
            request_id = struct.unpack_from("<I", data, 4)[0]
            self.write(UHID_SET_REPORT_REPLY, struct.pack("<IH", request_id, EIO))
            self.stats["other_reports"] += 1
        elif event_type == UHID_OPEN:
            self.opened = True
            self.stats["opens"] += 1
            self.say(event="open", model=self.model)
        elif event_type == UHID_CLOSE:
            self.opened = False
            self.stats["closes"] += 1
            self.say(event="close", model=self.model)
        elif event_type == UHID_START:
            self.say(event="start", model=self.model)

    def run(self):
        start = time.monotonic()
        first_t = self.rows[0][0]
        next_index = 0
        self.plug(first_t)
        commands = sys.stdin.fileno()
        stdin_open = True
        # Up to 100 ms of reports are sent late as a burst (as the kernel's buffers would
        # deliver them); beyond that the emulator skips to the sample due now, as a controller
        # that reports its current state.
        backlog = max(1, int(0.1 * self.rate_hz))
        while True:
            now_t = first_t + (time.monotonic() - start)
            due = min(int((now_t - first_t) * self.rate_hz), len(self.rows) - 1)
            if self.fd >= 0:
                if due - next_index > backlog:
                    self.stats["skipped"] += due - next_index
                    next_index = due
                while next_index <= due and next_index < len(self.rows):
                    report = self.report(next_index)
                    self.write(UHID_INPUT2, struct.pack("<H", len(report)) + report)
                    self.stats["reports"] += 1
                    self.stats["reports_while_open"] += self.opened
                    next_index += 1
            else:
                next_index = due + 1
            wait_s = max(0.0, first_t + (next_index / self.rate_hz) - now_t)
            if next_index >= len(self.rows):
                wait_s = 0.5
            watched = ([commands] if stdin_open else []) + ([self.fd] if self.fd >= 0 else [])
            readable, _, _ = select.select(watched, [], [], wait_s)
            if self.fd >= 0 and self.fd in readable:
                self.handle_kernel_event()
            if stdin_open and commands in readable:
                line = sys.stdin.readline()
                if not line:
                    stdin_open = False
                    line = "quit"
                words = line.split()
                if words[:1] == ["unplug"]:
                    self.unplug(words[1] if len(words) > 1 else "destroy")
                elif words[:1] == ["plug"] and self.fd < 0:
                    self.plug(first_t + (time.monotonic() - start))
                elif words[:1] == ["quit"]:
                    self.unplug("destroy")
                    self.say(**self.stats)
                    return


COUNTS_ROW = struct.Struct("<d6h")


def encode(model, samples_path, duration_s, out_path):
    """The sample CSV's gyro (rad/s) and accelerometer (m/s^2) readings as the controller's raw
    counts under CALIBRATION; gyro and accel x, y, z are the report's three fields in order."""
    gyro_counts, accel_counts = counts_per_unit(model)
    rows = 0
    with open(samples_path, newline="") as f, open(out_path, "wb") as out:
        for row in csv.DictReader(f):
            t = float(row["time_s"])
            if duration_s is not None and t > duration_s:
                break
            counts = [clamp16(math.degrees(float(row[f"gyr_{a}_radps"])) * gyro_counts[i])
                      for i, a in enumerate("xyz")]
            for i, a in enumerate("xyz"):
                per_g, zero = accel_counts[i]
                counts.append(clamp16(float(row[f"acc_{a}_mps2"]) / STANDARD_GRAVITY * per_g + zero))
            out.write(COUNTS_ROW.pack(t, *counts))
            rows += 1
    print(json.dumps({"model": model, "samples": rows, "counts": out_path}))


def read_counts(path):
    with open(path, "rb") as f:
        data = f.read()
    return [(row[0], row[1:]) for row in COUNTS_ROW.iter_unpack(data)]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("command", choices=["encode", "run", "check"])
    parser.add_argument("--model", choices=sorted(MODELS), required=True)
    parser.add_argument("--samples", help="encode: sample CSV (imucal sim)")
    parser.add_argument("--duration-s", type=float, help="encode: the samples up to this time")
    parser.add_argument("-o", "--output", help="encode: the counts file")
    parser.add_argument("--counts", help="run: the counts file from encode")
    parser.add_argument("--rate-hz", type=float, default=250.0, help="run: reports per second")
    args = parser.parse_args()
    m = MODELS[args.model]
    sizes = describe_reports(m["descriptor"])
    if sizes.get(("input", 1)) != 64 or sizes.get(("feature", m["feature"])) != m["feature_length"]:
        sys.exit(f"uhid_pad.py: the {args.model} descriptor declares {sizes}")
    if args.command == "check":
        print(json.dumps({"descriptor_bytes": len(m["descriptor"]), "input_1": sizes[("input", 1)],
                          "feature": sizes[("feature", m["feature"])],
                          "calibration_report": calibration_report(args.model).hex()}))
    elif args.command == "encode":
        if not args.samples or not args.output:
            parser.error("encode needs --samples and -o")
        encode(args.model, args.samples, args.duration_s, args.output)
    else:
        if not args.counts:
            parser.error("run needs --counts")
        Pad(args.model, read_counts(args.counts), args.rate_hz).run()


if __name__ == "__main__":
    main()
