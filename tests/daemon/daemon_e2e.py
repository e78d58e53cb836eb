#!/usr/bin/env python3
"""imucald end to end, driven by an independent JSON-RPC client (plain sockets and json).

GIVEN the simulated paper experiment as a capture and imucald with a replay device on it
WHEN a client talks to the daemon over its Unix socket
THEN every docs/contracts.md §4 method answers, bad requests get their error codes on a connection that stays
usable, an oversize line closes only its own connection, the served calibration equals
`imucal replay` on the same capture (same pipeline) to 1e-9 and meets the robust bar, `watch`
streams notifications, a client that never reads is disconnected without stalling the others,
a serial device behind a pty (`imucal emulate`) survives unplug and re-plug, SIGHUP changes the device list without disturbing the others, SIGTERM
exits 0 leaving state files that parse, and a restart loads them as the prior.

usage: daemon_e2e.py BUILD_DIR
"""
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
import imucal_client  # noqa: E402  (the client library the package installs)

BUILD = sys.argv[1]
IMUCALD = os.path.join(BUILD, "src", "imucald", "imucald")
IMUCAL = os.path.join(BUILD, "tools", "imucal", "imucal")
# Liveness bound only: nothing asserts how fast anything happens.
BOUND_S = 60.0
failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print("FAIL:", what, flush=True)


def Client(path):
    """The shipped Python client (python/imucal_client.py), waiting at most BOUND_S."""
    return imucal_client.Client(path, BOUND_S)


def wait_for(predicate, what):
    deadline = time.monotonic() + BOUND_S
    while time.monotonic() < deadline:
        try:
            if predicate():
                return True
        except (OSError, ConnectionError):
            pass
        time.sleep(0.05)
    check(False, "timed out waiting for " + what)
    return False


def start_daemon(config_path, log_path):
    log = open(log_path, "ab")
    return subprocess.Popen([IMUCALD, "--config", config_path, "--log-level", "debug"],
                            stdout=log, stderr=log)


def connect(sock_path):
    holder = {}

    def attempt():
        holder["client"] = Client(sock_path)
        return True

    wait_for(attempt, "the daemon's socket")
    return holder["client"]


def main():
    tmp = tempfile.mkdtemp(prefix="imucald_e2e_")
    capture = os.path.join(tmp, "paper.csv")
    truth_path = os.path.join(tmp, "truth.json")
    subprocess.run([IMUCAL, "sim", "paper", "--seed", "7", "--scale", "1.04,0.97,1.02",
                    "--bias-radps", "0.02,-0.015,0.01", "-o", capture, "--truth", truth_path],
                   check=True)
    truth = json.load(open(truth_path))
    wire = os.path.join(tmp, "paper.witmotion")
    subprocess.run([IMUCAL, "sim", "tumble", "--seed", "7", "--duration-s", "60", "--protocol",
                    "witmotion", "-o", wire], check=True)
    link = os.path.join(tmp, "tty-imu")

    def start_emulate():
        process = subprocess.Popen([IMUCAL, "emulate", wire, "--pty", link, "--loop"],
                                   stderr=subprocess.PIPE, stdout=subprocess.DEVNULL)
        ready = process.stderr.readline().decode()
        check("->" in ready, "emulate reports its pty: %r" % ready)
        return process

    emulate = start_emulate()
    sock_path = os.path.join(tmp, "imucald.sock")
    state_dir = os.path.join(tmp, "state")
    config = {
        "socket": {"path": sock_path, "mode": "0600", "stall_timeout_s": 1.0,
                   "max_queued_messages": 16},
        "state_dir": state_dir,
        "state_save_interval_s": 0,
        "devices": [
            {"name": "sim", "transport": "replay", "path": capture, "protocol": "csv", "speed": 0},
            {"name": "live", "transport": "replay", "path": capture, "protocol": "csv",
             "speed": 1.0, "loop": True},
            {"name": "tty", "transport": "serial", "path": link, "baud": 921600,
             "protocol": "witmotion"},
        ],
    }
    config_path = os.path.join(tmp, "imucald.json")
    json.dump(config, open(config_path, "w"))
    check(subprocess.run([IMUCALD, "--check-config", config_path],
                         stdout=subprocess.DEVNULL).returncode == 0, "--check-config accepts the config")

    log_path = os.path.join(tmp, "imucald.log")
    daemon = start_daemon(config_path, log_path)
    client = connect(sock_path)

    version = client.call("version")
    check(version.get("name") == "imucald" and version.get("api") == 1, "version: %s" % version)
    devices = client.call("devices")
    check([d["name"] for d in devices] == ["sim", "live", "tty"], "devices: %s" % devices)
    status = client.call("status")
    check("worker" in status and len(status["devices"]) == 3, "status has worker and devices")

    def device_status(name):
        return [d for d in client.call("status")["devices"] if d["name"] == name][0]

    # the pty device delivers, goes away when emulate stops, and comes back on a new pty
    wait_for(lambda: device_status("tty")["samples"] > 200, "samples from the pty device")
    emulate.send_signal(signal.SIGTERM)
    emulate.wait(timeout=BOUND_S)
    wait_for(lambda: device_status("tty")["state"] == "waiting", "the unplugged device to wait")
    before = device_status("tty")["samples"]
    emulate = start_emulate()
    wait_for(lambda: device_status("tty")["state"] == "connected", "the re-plugged device")
    wait_for(lambda: device_status("tty")["samples"] > before + 200, "samples after re-plug")
    check(device_status("tty")["reconnects"] == 1, "one reconnect counted")

    # errors on one connection that stays usable
    client.send_raw(b"this is not json\n")
    reply = client.read_reply()
    check(reply.get("error", {}).get("code") == -32700 and reply.get("id") is None, "parse error: %s" % reply)
    client.send_raw(b'{"jsonrpc":"2.0","id":41,"method":"no_such_method"}\n')
    check(client.read_reply().get("error", {}).get("code") == -32601, "unknown method")
    client.send_raw(b'{"jsonrpc":"2.0","id":42,"method":"calibration","params":{"device":5}}\n')
    check(client.read_reply().get("error", {}).get("code") == -32602, "bad params")
    client.send_raw(b'{"jsonrpc":"2.0","id":43,"method":"calibration","params":{"device":"nope"}}\n')
    check(client.read_reply().get("error", {}).get("code") == -32000, "unknown device")
    client.send_raw(b'{"id":44,"method":"version"}\n')
    check(client.read_reply().get("error", {}).get("code") == -32600, "invalid request")
    check(client.call("version")["name"] == "imucald", "connection usable after errors")

    # an oversize line closes only its own connection
    big = Client(sock_path)
    try:
        big.send_raw(b'{"jsonrpc":"2.0","id":1,"method":"version","params":{"pad":"' + b"x" * (70 * 1024) + b'"}}\n')
        closed = False
        try:
            while True:
                message = big.read_message()
                if "result" in message:
                    break
        except (ConnectionError, OSError):
            closed = True
        check(closed, "a 70 KiB line closes its connection")
    finally:
        big.close()
    check(client.call("version")["name"] == "imucald", "other connection unaffected by the oversize one")

    # a client that watches fast and never reads is disconnected; the others carry on
    slow = Client(sock_path)
    slow.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    slow.call("watch", {"device": "live", "rate_hz": 200, "streams": ["calibration", "sample"]})
    wait_for(lambda: client.call("status")["server"]["disconnected_stalled"] >= 1,
             "the slow client to be disconnected")
    slow.close()
    check(client.call("version")["name"] == "imucald", "other clients unaffected by the slow one")

    # watch streams notifications from the looping device
    watcher = Client(sock_path)
    seen = set()
    for message in watcher.watch("live", rate_hz=20, streams=["calibration", "sample"]):
        seen.add(message["method"])
        check(message["params"].get("device") == "live", "notification for the watched device")
        if len(seen) == 2:
            break
    check(seen == {"calibration", "sample"}, "both streams notified: %s" % seen)
    watcher.call("unwatch")
    watcher.close()

    # the served calibration equals imucal replay on the same capture
    def sim_ended():
        entry = [d for d in client.call("status")["devices"] if d["name"] == "sim"][0]
        return entry.get("input_ended") is True

    wait_for(sim_ended, "the replay device to finish")
    served = client.call("calibration", {"device": "sim"})
    offline = json.loads(subprocess.run([IMUCAL, "replay", capture, "--json", "--quiet"], check=True,
                                        capture_output=True, text=True).stdout.strip().splitlines()[-1])
    for key in ("scale", "scale_sigma", "bias_radps", "bias_sigma_radps"):
        worst = max(abs(a - b) for a, b in zip(served[key], offline[key]))
        check(worst <= 1e-9, "%s served = replay to 1e-9 (differs by %.3g)" % (key, worst))
    check(served["samples"] == offline["samples"], "same number of ticks")
    for i in range(3):
        check(abs(served["scale"][i] - truth["scale"][i]) <= 5e-4, "scale[%d] within 5e-4 of truth" % i)
        check(abs(served["bias_radps"][i] - truth["bias_radps"][i]) <= 2e-4, "bias[%d] within 2e-4" % i)
    all_calibrations = client.call("calibration")
    check(isinstance(all_calibrations, list) and len(all_calibrations) == 3, "calibration of all devices")

    # SIGHUP: drop "live" and "tty", add "extra"; "sim" keeps its estimate
    emulate.send_signal(signal.SIGTERM)
    emulate.wait(timeout=BOUND_S)
    config["devices"] = [config["devices"][0],
                         {"name": "extra", "transport": "replay", "path": capture, "protocol": "csv",
                          "speed": 0}]
    json.dump(config, open(config_path, "w"))
    daemon.send_signal(signal.SIGHUP)
    wait_for(lambda: [d["name"] for d in client.call("devices")] == ["sim", "extra"], "SIGHUP to apply")
    after = client.call("calibration", {"device": "sim"})
    check(after["scale"] == served["scale"] and after["samples"] == served["samples"],
          "an unchanged device is undisturbed by SIGHUP")
    saved = client.call("save", {"device": "sim"})
    check(saved["files"] == [os.path.join(state_dir, "sim.json")], "save names the file: %s" % saved)
    check(client.call("reset", {"device": "extra"}) == {"reset": "extra"}, "reset")
    client.close()

    # SIGTERM: exit 0, state files that parse
    daemon.send_signal(signal.SIGTERM)
    try:
        code = daemon.wait(timeout=BOUND_S)
    except subprocess.TimeoutExpired:
        daemon.kill()
        code = None
    check(code == 0, "SIGTERM exits 0 (got %s)" % code)
    for name in ("sim", "extra"):
        path = os.path.join(state_dir, name + ".json")
        try:
            state = json.load(open(path))
            check(state.get("format") == "imucald-state", "%s state file format" % name)
            check(state["calibration"]["scale"] == served["scale"] if name == "sim" else True,
                  "sim's state holds its final calibration")
        except (OSError, ValueError) as e:
            check(False, "%s state file parses: %s" % (name, e))

    # restart: the state is the prior
    daemon = start_daemon(config_path, log_path)
    client = connect(sock_path)
    client.call("version")
    client.close()
    daemon.send_signal(signal.SIGTERM)
    daemon.wait(timeout=BOUND_S)
    log = open(log_path, errors="replace").read()
    check("sim.json: loaded as the prior" in log, "restart loads the state as the prior")

    if failures:
        print("daemon log:\n" + log[-4000:])
        print("%d check(s) failed" % len(failures))
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
