#!/usr/bin/env python3
"""Two daemons configured with one state directory.

GIVEN a running imucald
WHEN a second one starts with another socket but the same state_dir
THEN the second exits 1 at once, naming the directory and the first one's pid, before it
binds its socket; the first serves on; and once the first has stopped, the directory can be
used again.

usage: shared_state_dir.py BUILD_DIR
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import daemon_harness as h  # noqa: E402


def config_for(tmp, capture, socket_name):
    return h.base_config(tmp, h.replay_devices(capture), path=os.path.join(tmp, socket_name))


def main():
    paths = h.Paths(h.build_dir_from_argv())
    checker = h.Checker()
    tmp = h.scratch_dir("imucal-shared-state-")
    capture = h.make_capture(paths, tmp, duration_s=5.0)
    first_config = config_for(tmp, capture, "first.sock")
    first = h.start_daemon(paths, tmp, first_config, "first")
    client = first.connect()

    second_config = config_for(tmp, capture, "second.sock")
    second = h.start_daemon(paths, tmp, second_config, "second")
    try:
        code = second.process.wait(timeout=h.LIVENESS_S)
    except Exception:  # still running: the lock did not hold it back
        code = None
    log = second.log_text() if code is not None else ""
    second.stop()
    checker.check(code == 1, "the second daemon exits 1 (got %s)" % code)
    checker.check("in use by another imucald (pid %d)" % first.pid in log,
                  "its message names the state_dir's holder: %s" % log.strip()[-300:])
    checker.check(not os.path.exists(second_config["socket"]["path"]), "it never bound its socket")
    checker.check(client.call("version")["name"] == "imucald", "the first serves on")
    client.close()
    checker.check(first.stop() == 0, "the first stops cleanly")

    third = h.start_daemon(paths, tmp, second_config, "third")
    later = third.connect()
    checker.check(later.call("version")["name"] == "imucald", "a daemon started later serves")
    later.close()
    checker.check(third.stop() == 0, "after the first has stopped, the state_dir serves a new daemon")
    return h.remove_scratch(tmp, checker.finish(second.log_tail() if code != 1 else ""))


if __name__ == "__main__":
    sys.exit(main())
