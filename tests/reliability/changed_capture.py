#!/usr/bin/env python3
"""A replay capture truncated and replaced while the daemon plays it.

GIVEN imucald playing a looping replay capture
WHEN the capture file is truncated to nothing in place, and then replaced by another file
THEN the daemon lives and serves on (a memory-mapped capture would have taken SIGBUS), the
device keeps delivering samples from what it read at start, and SIGTERM still saves its state.

usage: changed_capture.py BUILD_DIR
"""
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import daemon_harness as h  # noqa: E402


def samples(client):
    return client.call("status")["devices"][0]["counters"]["samples"]


def main():
    paths = h.Paths(h.build_dir_from_argv())
    checker = h.Checker()
    tmp = h.scratch_dir("imucal-changed-capture-")
    capture = h.make_capture(paths, tmp, duration_s=20.0)
    config = h.base_config(tmp, h.replay_devices(capture, speed=4.0))
    daemon = h.start_daemon(paths, tmp, config)
    client = daemon.connect()
    h.wait_for(lambda: samples(client) > 100)

    with open(capture, "r+b") as f:  # truncated in place, as a log rotation or an editor does
        f.truncate(0)
    time.sleep(0.5)
    before = samples(client)
    h.wait_for(lambda: samples(client) > before + 100)
    checker.check(daemon.alive(), "the daemon lives after the capture was truncated")
    checker.check(samples(client) > before, "the device delivers samples after the truncation")

    other = h.make_capture(paths, tmp, duration_s=2.0, seed=9, name="other.csv")
    os.replace(other, capture)
    time.sleep(0.5)
    checker.check(daemon.alive() and client.call("version")["name"] == "imucald",
                  "the daemon serves on after the capture was replaced")
    client.close()
    checker.check(daemon.stop() == 0, "SIGTERM saves and exits 0")
    checker.check(os.path.isfile(os.path.join(config["state_dir"], "sim.json")), "the state was saved")
    return h.remove_scratch(tmp, checker.finish(daemon.log_tail()))


if __name__ == "__main__":
    sys.exit(main())
