#!/usr/bin/env python3
"""Broken configuration files (docs/contracts.md §5) against the real imucald.

GIVEN a valid configuration with one device of every transport, and a corpus of files that
each break it in one way (syntax, truncation, wrong types, out-of-range values, unknown or
missing keys, duplicates, huge numbers, deep nesting, binary garbage) or are no file at all
WHEN `imucald --config FILE` and `imucald --check-config FILE` run on each
THEN both exit with code 2, print exactly one line on standard error that names the key (or
the byte offset, for files that are not JSON) and the file, and never die of a signal or with
a sanitizer report.

usage: bad_configs.py BUILD_DIR
"""
import concurrent.futures
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import daemon_harness as h  # noqa: E402

# Per run: loading a configuration is the daemon's first step, so this is a liveness bound only.
RUN_BOUND_S = 20.0
# A file --check-config wrongly accepted makes --config start the daemon; it is stopped after this.
ACCEPTED_BOUND_S = 2.0
NOT_JSON = "not valid JSON at byte"
# A number JSON's grammar allows but a double cannot hold: the parser reports no offset.
NUMBER_OVERFLOW = "not valid JSON"


class Within:
    """Expected: the line names this key or a path inside its value (a too-deep value is named
    by where the nesting limit was crossed, e.g. socket[0][0][0]…)."""

    def __init__(self, key):
        self.key = key

def base_config(tmp):
    """Valid: device 0 replay, 1 serial, 2 hidraw, 3 socketcan (none is opened by these runs)."""
    return {
        "socket": {"path": os.path.join(tmp, "imucald.sock"), "mode": "0600",
                   "stall_timeout_s": 3, "max_clients": 16},
        "state_dir": os.path.join(tmp, "state"),
        "state_save_interval_s": 60,
        "rate_hz": 200,
        "log_level": "info",
        "filter": {"method": "robust", "model": "scale_bias", "reference": "attitude",
                   "robust": {"chi2_gate": 16}},
        "devices": [
            {"name": "sim", "transport": "replay", "path": os.path.join(tmp, "capture.csv"),
             "protocol": "csv", "speed": 1.0, "loop": True},
            {"name": "imu0", "transport": "serial", "path": os.path.join(tmp, "no-such-tty"),
             "baud": 115200, "protocol": "witmotion"},
            {"name": "pad", "transport": "hidraw", "match": {"vid": "054c", "pid": "0ce6"},
             "protocol": "hid", "layout": "dualsense"},
            {"name": "car", "transport": "socketcan", "interface": "can0", "protocol": "can",
             "layout": "bosch-mm7"},
        ],
    }


DELETE = object()


def edit(*changes):
    """A document function applying (path, value) changes to the base; DELETE removes the key."""
    def make(tmp):
        doc = base_config(tmp)
        for path, value in changes:
            target = doc
            for step in path[:-1]:
                target = target[step]
            if value is DELETE:
                del target[path[-1]]
            else:
                target[path[-1]] = value
        return doc
    return make


def S(*path_and_value):
    """One change: S("devices", 1, "baud", 0) sets devices[1].baud = 0."""
    return (tuple(path_and_value[:-1]), path_and_value[-1])


def text(content):
    """A document given as the file's exact bytes (str is encoded as UTF-8)."""
    data = content if isinstance(content, bytes) else content.encode()
    return lambda tmp: data


def base_text(transform):
    """A file made from the base configuration's JSON text."""
    return lambda tmp: transform(json.dumps(base_config(tmp), indent=1).encode())


def replace_in_base(old, new):
    return base_text(lambda data: data.replace(old, new, 1))


def nested(depth, leaf="1"):
    return "[" * depth + leaf + "]" * depth


def nested_objects(depth):
    return '{"a":' * depth + "1" + "}" * depth


# (description, document, what the one error line must contain). A document is a function of
# the scratch directory returning a dict (written as JSON) or the file's bytes. For keys the
# line must contain ": KEY:"; for files that are not JSON, NOT_JSON and a byte offset.
CORPUS = [
    # not JSON, or not all of it
    ("empty file", text(b""), NOT_JSON),
    ("only whitespace", text(b" \n\t\n"), NOT_JSON),
    ("truncated file", base_text(lambda d: d[:len(d) // 2]), NOT_JSON),
    ("truncated by one byte", base_text(lambda d: d[:-1]), NOT_JSON),
    ("missing comma", replace_in_base(b'",\n', b'"\n'), NOT_JSON),
    ("trailing comma", replace_in_base(b"\n}", b",\n}"), NOT_JSON),
    ("comment", base_text(lambda d: b"// imucald\n" + d), NOT_JSON),
    ("single quotes", text("{'rate_hz': 200}"), NOT_JSON),
    ("trailing garbage", base_text(lambda d: d + b"\n}"), NOT_JSON),
    ("two documents", base_text(lambda d: d + d), NOT_JSON),
    ("NaN", text('{"rate_hz": NaN}'), NOT_JSON),
    ("invalid UTF-8 in a string", replace_in_base(b'"sim"', b'"s\xffm"'), NOT_JSON),
    ("NUL byte", replace_in_base(b'"sim"', b'"s\x00m"'), NOT_JSON),
    ("NUL after the document", base_text(lambda d: d + b"\x00 trailing"), NOT_JSON),
    ("binary garbage", text(bytes((i * 7919 + 13) % 256 for i in range(4096))), NOT_JSON),
    ("ELF header", text(b"\x7fELF\x02\x01\x01\x00" + b"\x00" * 56), NOT_JSON),
    ("YAML instead of JSON", text("socket:\n  path: /tmp/x.sock\nrate_hz: 200\n"), NOT_JSON),
    # huge numbers (JSON's grammar allows them; a double cannot hold them)
    ("rate_hz 1e400", replace_in_base(b'"rate_hz": 200', b'"rate_hz": 1e400'), NUMBER_OVERFLOW),
    ("baud of 400 digits", replace_in_base(b'"baud": 115200', b'"baud": ' + b"9" * 400), NUMBER_OVERFLOW),
    ("rate_hz -1e400", replace_in_base(b'"rate_hz": 200', b'"rate_hz": -1e400'), NUMBER_OVERFLOW),
    # not an object at the top level
    ("top-level array", text("[]"), "top level"),
    ("top-level number", text("200"), "top level"),
    ("top-level string", text('"imucald"'), "top level"),
    ("top-level null", text("null"), "top level"),
    ("top-level array of the config", base_text(lambda d: b"[" + d + b"]"), "top level"),
    # unknown keys, at every level
    ("unknown top-level key", edit(S("sockets", {})), "sockets"),
    ("top-level key in the wrong case", edit(S("Devices", [])), "Devices"),
    ("unknown socket key", edit(S("socket", "user", "imucald")), "socket.user"),
    ("unknown filter key", edit(S("filter", "gain", 1)), "filter.gain"),
    ("unknown filter.robust key", edit(S("filter", "robust", "gain", 1)), "filter.robust.gain"),
    ("unknown filter.paper key", edit(S("filter", "paper", {"gain": 1})), "filter.paper.gain"),
    ("unknown device key", edit(S("devices", 0, "colour", "red")), "devices[0].colour"),
    ("serial key on a replay device", edit(S("devices", 0, "baud", 9600)), "devices[0].baud"),
    ("serial key on a hidraw device", edit(S("devices", 2, "baud", 9600)), "devices[2].baud"),
    ("replay key on a serial device", edit(S("devices", 1, "speed", 2.0)), "devices[1].speed"),
    ("unknown match key", edit(S("devices", 2, "match", "product", "x")), "devices[2].match.product"),
    ("unknown device filter key", edit(S("devices", 3, "filter", {"gain": 1})),
     "devices[3].filter.gain"),
    # socket
    ("socket not an object", edit(S("socket", "/tmp/imucald.sock")), "socket"),
    ("socket.path a number", edit(S("socket", "path", 5)), "socket.path"),
    ("socket.path empty", edit(S("socket", "path", "")), "socket.path"),
    ("socket.path over 107 bytes", edit(S("socket", "path", "/tmp/" + "s" * 120)), "socket.path"),
    ("socket.mode a number", edit(S("socket", "mode", 660)), "socket.mode"),
    ("socket.mode not octal", edit(S("socket", "mode", "0688")), "socket.mode"),
    ("socket.mode empty", edit(S("socket", "mode", "")), "socket.mode"),
    ("socket.mode too long", edit(S("socket", "mode", "00660")), "socket.mode"),
    ("socket.mode symbolic", edit(S("socket", "mode", "rw-rw----")), "socket.mode"),
    ("socket.tcp a number", edit(S("socket", "tcp", 7878)), "socket.tcp"),
    ("socket.tcp without a port", edit(S("socket", "tcp", "127.0.0.1")), "socket.tcp"),
    ("socket.tcp without a host", edit(S("socket", "tcp", ":7878")), "socket.tcp"),
    ("socket.tcp port over 65535", edit(S("socket", "tcp", "127.0.0.1:65536")), "socket.tcp"),
    ("socket.tcp port of 30 digits", edit(S("socket", "tcp", "127.0.0.1:" + "9" * 30)), "socket.tcp"),
    ("socket.tcp port not a number", edit(S("socket", "tcp", "127.0.0.1:http")), "socket.tcp"),
    ("socket.tcp non-loopback", edit(S("socket", "tcp", "0.0.0.0:7878")), "socket.tcp"),
    ("socket.tcp_any_address a string", edit(S("socket", "tcp_any_address", "yes")),
     "socket.tcp_any_address"),
    ("socket.max_clients zero", edit(S("socket", "max_clients", 0)), "socket.max_clients"),
    ("socket.max_clients fractional", edit(S("socket", "max_clients", 1.5)), "socket.max_clients"),
    ("socket.max_clients 2^64", edit(S("socket", "max_clients", 2 ** 64)), "socket.max_clients"),
    ("socket.max_clients 2^64-1", edit(S("socket", "max_clients", 2 ** 64 - 1)), "socket.max_clients"),
    ("socket.max_queued_messages 1", edit(S("socket", "max_queued_messages", 1)),
     "socket.max_queued_messages"),
    ("socket.stall_timeout_s zero", edit(S("socket", "stall_timeout_s", 0)), "socket.stall_timeout_s"),
    ("socket.stall_timeout_s a string", edit(S("socket", "stall_timeout_s", "3")),
     "socket.stall_timeout_s"),
    ("socket.stall_timeout_s 1e308", edit(S("socket", "stall_timeout_s", 1e308)),
     "socket.stall_timeout_s"),
    # top-level scalars
    ("state_dir empty", edit(S("state_dir", "")), "state_dir"),
    ("state_dir a number", edit(S("state_dir", 0)), "state_dir"),
    ("state_dir an array", edit(S("state_dir", ["/var/lib/imucald"])), "state_dir"),
    ("state_save_interval_s negative", edit(S("state_save_interval_s", -1)), "state_save_interval_s"),
    ("prior_inflation below 1", edit(S("prior_inflation", 0.5)), "prior_inflation"),
    ("rate_hz zero", edit(S("rate_hz", 0)), "rate_hz"),
    ("rate_hz negative", edit(S("rate_hz", -200)), "rate_hz"),
    ("rate_hz below 10", edit(S("rate_hz", 5)), "rate_hz"),
    ("rate_hz 1e9", edit(S("rate_hz", 1e9)), "rate_hz"),
    ("rate_hz 1e308", edit(S("rate_hz", 1e308)), "rate_hz"),
    ("rate_hz a string", edit(S("rate_hz", "200")), "rate_hz"),
    ("rate_hz a boolean", edit(S("rate_hz", True)), "rate_hz"),
    ("rate_hz null", edit(S("rate_hz", None)), "rate_hz"),
    ("log_level unknown", edit(S("log_level", "verbose")), "log_level"),
    # filter
    ("filter not an object", edit(S("filter", "robust")), "filter"),
    ("filter.method unknown", edit(S("filter", "method", "kalman")), "filter.method"),
    ("filter.model a number", edit(S("filter", "model", 3)), "filter.model"),
    ("filter.reference unknown", edit(S("filter", "reference", "gps")), "filter.reference"),
    ("filter.robust not an object", edit(S("filter", "robust", [])), "filter.robust"),
    ("filter.robust.chi2_gate below 1", edit(S("filter", "robust", "chi2_gate", 0.5)),
     "filter.robust.chi2_gate"),
    ("filter.robust.static_min_s a string", edit(S("filter", "robust", "static_min_s", "1")),
     "filter.robust.static_min_s"),
    ("filter.robust.gyro_noise_radps negative", edit(S("filter", "robust", "gyro_noise_radps", -1)),
     "filter.robust.gyro_noise_radps"),
    ("filter.paper.param_process over 1", edit(S("filter", "paper", {"param_process": 2})),
     "filter.paper.param_process"),
    ("paper method with the full model", edit(S("filter", "method", "paper"),
                                              S("filter", "model", "full")), "filter.model"),
    ("filter.accel_model unknown", edit(S("filter", "accel_model", "affine")), "filter.accel_model"),
    ("filter.mag_model a number", edit(S("filter", "mag_model", 1)), "filter.mag_model"),
    ("full accelerometer without the full gyro", edit(S("filter", "accel_model", "full")),
     "filter.accel_model"),
    ("hard iron with gravity alone", edit(S("filter", "reference", "accel"),
                                          S("filter", "mag_model", "hard_iron")), "filter.mag_model"),
    ("soft iron with gravity alone", edit(S("filter", "reference", "accel"),
                                          S("filter", "mag_model", "soft_iron")), "filter.mag_model"),
    ("filter.robust.initial_soft_iron_sigma zero",
     edit(S("filter", "robust", "initial_soft_iron_sigma", 0)), "filter.robust.initial_soft_iron_sigma"),
    ("paper method with an accelerometer model", edit(S("filter", "method", "paper"),
                                                      S("filter", "accel_model", "bias")),
     "filter.accel_model"),
    ("filter.robust.gravity_mps2 off the Earth", edit(S("filter", "robust", "gravity_mps2", 3.7)),
     "filter.robust.gravity_mps2"),
    ("filter.robust.initial_accel_bias_sigma_mps2 zero",
     edit(S("filter", "robust", "initial_accel_bias_sigma_mps2", 0)),
     "filter.robust.initial_accel_bias_sigma_mps2"),
    ("filter.robust.gravity_norm_floor_mps2 negative",
     edit(S("filter", "robust", "gravity_norm_floor_mps2", -1e-3)),
     "filter.robust.gravity_norm_floor_mps2"),
    # devices
    ("devices an object", edit(S("devices", {"sim": {}})), "devices"),
    ("devices a string", edit(S("devices", "sim")), "devices"),
    ("device a number", edit(S("devices", 1, 5)), "devices[1]"),
    ("device an array", edit(S("devices", 2, [])), "devices[2]"),
    ("device null", edit(S("devices", 3, None)), "devices[3]"),
    ("device name missing", edit(S("devices", 0, "name", DELETE)), "devices[0].name"),
    ("device name empty", edit(S("devices", 1, "name", "")), "devices[1].name"),
    ("device name a number", edit(S("devices", 1, "name", 7)), "devices[1].name"),
    ("device name with a slash", edit(S("devices", 0, "name", "../etc/passwd")), "devices[0].name"),
    ("device name starting with a dot", edit(S("devices", 0, "name", ".sim")), "devices[0].name"),
    ("device name over 64 bytes", edit(S("devices", 0, "name", "d" * 65)), "devices[0].name"),
    ("device name non-ASCII", edit(S("devices", 0, "name", "g\u00e9o")), "devices[0].name"),
    ("duplicate device names", edit(S("devices", 2, "name", "sim")), "devices[2].name"),
    ("transport missing", edit(S("devices", 1, "transport", DELETE)), "devices[1].transport"),
    ("transport unknown", edit(S("devices", 1, "transport", "usb")), "devices[1].transport"),
    ("transport a number", edit(S("devices", 0, "transport", 0)), "devices[0].transport"),
    ("protocol missing (serial)", edit(S("devices", 1, "protocol", DELETE)), "devices[1].protocol"),
    ("protocol unknown", edit(S("devices", 0, "protocol", "nmea")), "devices[0].protocol"),
    ("protocol a number", edit(S("devices", 0, "protocol", 1)), "devices[0].protocol"),
    ("options not an object", edit(S("devices", 0, "options", "fast")), "devices[0].options"),
    ("ring_samples below 64", edit(S("devices", 0, "ring_samples", 10)), "devices[0].ring_samples"),
    ("ring_samples 2^40", edit(S("devices", 0, "ring_samples", 2 ** 40)), "devices[0].ring_samples"),
    ("device filter not an object", edit(S("devices", 0, "filter", 1)), "devices[0].filter"),
    ("device filter.method unknown", edit(S("devices", 0, "filter", {"method": "x"})),
     "devices[0].filter.method"),
    ("device filter.robust value out of range",
     edit(S("devices", 1, "filter", {"robust": {"static_min_s": 0}})),
     "devices[1].filter.robust.static_min_s"),
    ("device paper method with the full model",
     edit(S("devices", 0, "filter", {"method": "paper", "model": "full"})), "devices[0].filter.model"),
    # replay (devices[0])
    ("replay path missing", edit(S("devices", 0, "path", DELETE)), "devices[0].path"),
    ("replay path a number", edit(S("devices", 0, "path", 5)), "devices[0].path"),
    ("replay speed negative", edit(S("devices", 0, "speed", -1)), "devices[0].speed"),
    ("replay speed a string", edit(S("devices", 0, "speed", "max")), "devices[0].speed"),
    ("replay speed 1e300", edit(S("devices", 0, "speed", 1e300)), "devices[0].speed"),
    ("replay loop a string", edit(S("devices", 0, "loop", "yes")), "devices[0].loop"),
    ("replay loop a number", edit(S("devices", 0, "loop", 1)), "devices[0].loop"),
    ("replay with an fd", edit(S("devices", 0, "fd", 3)), "devices[0].fd"),
    ("replay fd 2^64-1", edit(S("devices", 0, "fd", 2 ** 64 - 1)), "devices[0].fd"),
    ("replay with a match", edit(S("devices", 0, "match", {"vid": "054c"})), "devices[0].match"),
    # serial (devices[1])
    ("serial baud zero", edit(S("devices", 1, "baud", 0)), "devices[1].baud"),
    ("serial baud negative", edit(S("devices", 1, "baud", -9600)), "devices[1].baud"),
    ("serial baud 1e12", edit(S("devices", 1, "baud", 10 ** 12)), "devices[1].baud"),
    ("serial baud fractional", edit(S("devices", 1, "baud", 115200.5)), "devices[1].baud"),
    ("serial baud a word", edit(S("devices", 1, "baud", "fast")), "devices[1].baud"),
    ("serial baud 2^64", edit(S("devices", 1, "baud", 2 ** 64)), "devices[1].baud"),
    ("serial baud 2^63", edit(S("devices", 1, "baud", 2 ** 63)), "devices[1].baud"),
    ("serial baud 1e308", edit(S("devices", 1, "baud", 1e308)), "devices[1].baud"),
    ("serial baud null", edit(S("devices", 1, "baud", None)), "devices[1].baud"),
    ("serial data_bits 9", edit(S("devices", 1, "data_bits", 9)), "devices[1].data_bits"),
    ("serial parity unknown", edit(S("devices", 1, "parity", "mark")), "devices[1].parity"),
    ("serial stop_bits 3", edit(S("devices", 1, "stop_bits", 3)), "devices[1].stop_bits"),
    ("serial flow_control unknown", edit(S("devices", 1, "flow_control", "xon")),
     "devices[1].flow_control"),
    ("serial without path or match", edit(S("devices", 1, "path", DELETE)), "devices[1].path"),
    ("serial with path and match", edit(S("devices", 1, "match", {"vid": "26ac"})), "devices[1].path"),
    ("serial path a number", edit(S("devices", 1, "path", 0)), "devices[1].path"),
    ("serial with a datagram protocol", edit(S("devices", 1, "protocol", "hid"),
                                             S("devices", 1, "layout", "dualsense")),
     "devices[1].protocol"),
    ("serial with an fd", edit(S("devices", 1, "fd", 0)), "devices[1].fd"),
    # hidraw (devices[2])
    ("hidraw protocol not hid", edit(S("devices", 2, "protocol", "witmotion")), "devices[2].protocol"),
    ("hidraw layout missing", edit(S("devices", 2, "layout", DELETE)), "devices[2].layout"),
    ("hidraw layout a number", edit(S("devices", 2, "layout", 5)), "devices[2].layout"),
    ("hidraw layout unknown", edit(S("devices", 2, "layout", "no-such-layout")), "devices[2].layout"),
    ("hidraw without path, match or fd", edit(S("devices", 2, "match", DELETE)), "devices[2].path"),
    ("hidraw with match and fd", edit(S("devices", 2, "fd", 3)), "devices[2].path"),
    ("hidraw fd over 65535", edit(S("devices", 2, "fd", 70000)), "devices[2].fd"),
    ("hidraw fd below -1", edit(S("devices", 2, "fd", -2)), "devices[2].fd"),
    ("hidraw match a string", edit(S("devices", 2, "match", "054c:0ce6")), "devices[2].match"),
    ("hidraw match empty", edit(S("devices", 2, "match", {})), "devices[2].match"),
    ("hidraw match.vid five digits", edit(S("devices", 2, "match", "vid", "054c1")),
     "devices[2].match.vid"),
    ("hidraw match.vid not hex", edit(S("devices", 2, "match", "vid", "sony")), "devices[2].match.vid"),
    ("hidraw match.vid a number", edit(S("devices", 2, "match", "vid", 1356)), "devices[2].match.vid"),
    ("hidraw match.pid empty-prefixed", edit(S("devices", 2, "match", "pid", "0x")),
     "devices[2].match.pid"),
    ("hidraw unknown decoder option", edit(S("devices", 2, "options", {"gain": 2})),
     "devices[2].options.gain"),
    # socketcan (devices[3])
    ("socketcan interface missing", edit(S("devices", 3, "interface", DELETE)), "devices[3].interface"),
    ("socketcan interface empty", edit(S("devices", 3, "interface", "")), "devices[3].interface"),
    ("socketcan interface a number", edit(S("devices", 3, "interface", 0)), "devices[3].interface"),
    ("socketcan interface over 15 bytes", edit(S("devices", 3, "interface", "c" * 16)),
     "devices[3].interface"),
    ("socketcan interface and fd", edit(S("devices", 3, "fd", 3)), "devices[3].interface"),
    ("socketcan can_fd a string", edit(S("devices", 3, "can_fd", "yes")), "devices[3].can_fd"),
    ("socketcan protocol not can", edit(S("devices", 3, "protocol", "candump")), "devices[3].protocol"),
    ("socketcan layout missing", edit(S("devices", 3, "layout", DELETE)), "devices[3].layout"),
    ("socketcan with a match", edit(S("devices", 3, "match", {"vid": "054c"})), "devices[3].match"),
    ("socketcan with a path", edit(S("devices", 3, "path", "/dev/can0")), "devices[3].path"),
    # deep nesting
    ("socket 10000 arrays deep", text('{"socket": ' + nested(10000) + "}"), Within("socket")),
    ("top level 100000 arrays deep", text(nested(100000)), "top level"),
    ("unknown key holding 100000 arrays", text('{"x":' + nested(100000) + "}"), Within("x")),
    ("device option 10000 objects deep",
     base_text(lambda d: d.replace(b'"protocol": "hid"', b'"options": {"gain": %s}, "protocol": "hid"'
                                   % nested_objects(10000).encode(), 1)),
     Within("devices[2].options.gain")),
    ("devices 100000 arrays deep", text('{"devices": [' + nested(100000) + "]}"),
     Within("devices[0]")),
]


def one_run(paths, args, bound_s=RUN_BOUND_S):
    started = time.monotonic()
    try:
        result = subprocess.run([paths.imucald, *args], stdin=subprocess.DEVNULL,
                                capture_output=True, timeout=bound_s)
        return result.returncode, result.stderr.decode(errors="replace"), time.monotonic() - started
    except subprocess.TimeoutExpired as e:
        stderr = (e.stderr or b"").decode(errors="replace")
        return "still running after %.0f s" % bound_s, stderr, bound_s


def short(text, limit=300):
    text = text.strip()
    return text if len(text) <= limit else text[:limit] + "..."


def judge(check, description, mode, file_path, expected, code, stderr):
    lines = [line for line in stderr.splitlines() if line.strip()]
    check(not h.sanitizer_report(stderr), "%s (%s): no sanitizer report:\n%s"
          % (description, mode, short(stderr, 3000)))
    check(code == 2, "%s (%s): exit code 2, got %s; stderr: %s"
          % (description, mode, "signal %d" % -code if isinstance(code, int) and code < 0 else code,
             short(stderr)))
    if not check(len(lines) == 1, "%s (%s): exactly one line on stderr, got %d: %s"
                 % (description, mode, len(lines), short(stderr))):
        return
    line = lines[0]
    shown = short(line)
    check(file_path in line, "%s (%s): the line names the file: %s" % (description, mode, shown))
    if expected == NOT_JSON:
        check(expected in line and any(c.isdigit() for c in line.split("byte", 1)[-1][:12]),
              "%s (%s): the line names the byte offset: %s" % (description, mode, shown))
    elif isinstance(expected, Within):
        at = line.find(": %s" % expected.key)
        follows = line[at + 2 + len(expected.key):][:1] if at >= 0 else ""
        check(at >= 0 and follows in ("[", ".", "…", ":"),
              "%s (%s): the line names %s or a path within it: %s"
              % (description, mode, expected.key, shown))
    elif expected in (NUMBER_OVERFLOW, "top level"):
        check(expected in line, "%s (%s): the line says %s: %s" % (description, mode, expected, shown))
    else:
        check((": %s: " % expected) in line, "%s (%s): the line names %s: %s"
              % (description, mode, expected, shown))


def main():
    paths = h.Paths(h.build_dir_from_argv())
    checker = h.Checker()
    check = checker.check
    tmp = h.scratch_dir("imucald_bad_configs_")

    # the base itself is valid, so each case below fails only for its own change
    base_path = h.write_config(tmp, base_config(tmp), "base.json")
    code, stderr, _ = one_run(paths, ["--check-config", base_path])
    check(code == 0, "the base configuration is valid: %s %s" % (code, stderr[-500:]))

    def run_case(index):
        description, document, expected = CORPUS[index]
        # its own directory: a file wrongly accepted starts a daemon with its own socket
        case_dir = os.path.join(tmp, "case%03d" % index)
        os.mkdir(case_dir)
        content = document(case_dir)
        file_path = os.path.join(case_dir, "imucald.json")
        with open(file_path, "wb") as out:
            out.write(content if isinstance(content, bytes) else json.dumps(content).encode())
        outcomes = []
        accepted = False
        for mode in ("--check-config", "--config"):
            # A file --check-config accepted starts the daemon: a short look suffices then.
            code, stderr, took = one_run(paths, [mode, file_path],
                                         ACCEPTED_BOUND_S if accepted else RUN_BOUND_S)
            accepted = code == 0
            outcomes.append((mode, file_path, code, stderr, took))
        return outcomes

    # a few runs at a time: each is mostly process start-up (long under sanitizers)
    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(run_case, range(len(CORPUS))))
    slowest = 0.0
    runs = 0
    for (description, _, expected), outcomes in zip(CORPUS, results):
        for mode, file_path, code, stderr, took in outcomes:
            runs += 1
            slowest = max(slowest, took)
            judge(check, description, mode, file_path, expected, code, stderr)

    # no file at all, and a directory instead of a file
    for description, file_path in (("nonexistent path", os.path.join(tmp, "missing", "imucald.json")),
                                   ("a directory", tmp)):
        for mode in ("--config", "--check-config"):
            code, stderr, took = one_run(paths, [mode, file_path])
            runs += 1
            lines = [line for line in stderr.splitlines() if line.strip()]
            check(code == 2 and len(lines) == 1 and file_path in lines[0] and
                  not h.sanitizer_report(stderr),
                  "%s (%s): exit 2 with one line naming it, got %s: %s"
                  % (description, mode, code, short(stderr)))

    print("corpus: %d configuration files + 2 paths, %d runs, slowest run %.2f s"
          % (len(CORPUS), runs, slowest))
    return h.remove_scratch(tmp, checker.finish())


if __name__ == "__main__":
    sys.exit(main())
