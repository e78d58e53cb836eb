#!/usr/bin/env python3
"""A daemon stopped for a while (SIGSTOP, as a suspended machine or a debugger does it).

GIVEN imucald with one looping replay device
WHEN it is stopped for 300 ms and continued
THEN it serves on, and `status` shows the stop as it was: the worker's largest lateness
(jitter_max_us) is of the 300 ms it was stopped (at least half of it), not the 20 ms where the
lateness histogram ends.

usage: stopped_daemon.py BUILD_DIR
"""
import os
import signal
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import daemon_harness as h  # noqa: E402

STOP_S = 0.3


def main():
    paths = h.Paths(h.build_dir_from_argv())
    checker = h.Checker()
    tmp = h.scratch_dir("imucal-stopped-")
    capture = h.make_capture(paths, tmp, duration_s=5.0)
    config = h.base_config(tmp, h.replay_devices(capture))
    daemon = h.start_daemon(paths, tmp, config)
    client = daemon.connect()
    h.wait_for(lambda: client.call("status")["worker"]["ticks"] > 200)
    os.kill(daemon.pid, signal.SIGSTOP)
    time.sleep(STOP_S)
    os.kill(daemon.pid, signal.SIGCONT)
    checker.check(h.wait_for(lambda: client.call("status")["worker"]["overruns"] >= 1),
                  "the stop shows as an overrun")
    worker = client.call("status")["worker"]
    # at least half the stop: the worker may have been up to one wake period (50 ms) from its
    # next deadline when stopped; either way far above the 20 ms where the histogram ends
    checker.check(worker["jitter_max_us"] >= 0.5 * STOP_S * 1e6,
                  "jitter_max_us %.0f µs covers the %.0f ms stop" % (worker["jitter_max_us"], STOP_S * 1e3))
    checker.check(client.call("version")["name"] == "imucald", "it serves on")
    client.close()
    checker.check(daemon.stop() == 0, "it stops cleanly")
    return h.remove_scratch(tmp, checker.finish(daemon.log_tail()))


if __name__ == "__main__":
    sys.exit(main())
