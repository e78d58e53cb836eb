#!/usr/bin/env python3
"""State saves that fail, against a running imucald.

GIVEN imucald with three replay devices, and the state file of the first replaced by a
directory while it runs (a save there cannot succeed)
WHEN `save` is called, and then the daemon gets SIGTERM
THEN the second and third devices' state files are written all the same, both times; the
`save` reply is an error naming the first device's file; `status` shows, per device, the
last save time and the last failure with its reason, and the failure clears once the path is
writable again; a flood of 1,920 saves is answered in full while the files are written at
most once per device and second; SIGTERM exits 1 (a state was lost) after saving the others.
With periodic saves on (written by the daemon's state-writer thread), the files appear without
any `save`, a failing device's periodic save shows in `status` while the other keeps saving
and the socket keeps answering, and the failure clears once the path is writable again.

usage: save_failures.py BUILD_DIR
"""
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import daemon_harness as h  # noqa: E402


def main():
    build_dir = h.build_dir_from_argv()
    paths = h.Paths(build_dir)
    checker = h.Checker()
    tmp = h.scratch_dir("imucal-save-failures-")
    capture = h.make_capture(paths, tmp, duration_s=5.0)
    names = ["a", "b", "c"]
    config = h.base_config(tmp, h.replay_devices(capture, names))
    state_dir = config["state_dir"]
    daemon = h.start_daemon(paths, tmp, config)
    client = daemon.connect()
    # once the daemon serves (a reply: the devices have loaded their states, which would set
    # a directory aside), the first device's state file becomes a directory
    client.call("status")
    os.makedirs(os.path.join(state_dir, "a.json"))

    before = time.time()
    reply = client.request("save")
    checker.check("error" in reply and "a.json" in reply["error"].get("message", ""),
                  "save reports the device that failed: %s" % reply)
    for n in ("b", "c"):
        checker.check(os.path.isfile(os.path.join(state_dir, n + ".json")),
                      "device %s is saved although device a failed before it" % n)

    devices = {d["name"]: d for d in client.call("status")["devices"]}
    a_file = devices["a"].get("state_file", {})
    checker.check(a_file.get("error") and a_file.get("failed_unix_s", 0) >= before - 1,
                  "status shows device a's failed save and its time: %s" % a_file)
    checker.check(a_file.get("saved_unix_s") is None, "device a was never saved: %s" % a_file)
    for n in ("b", "c"):
        f = devices[n].get("state_file", {})
        checker.check(f.get("error") is None and (f.get("saved_unix_s") or 0) >= before - 1,
                      "status shows device %s saved, without error: %s" % (n, f))

    # the path becomes writable again: the next save clears the failure
    os.rmdir(os.path.join(state_dir, "a.json"))
    checker.check("result" in client.request("save"), "save succeeds once the path is writable")
    a_file = {d["name"]: d for d in client.call("status")["devices"]}["a"]["state_file"]
    checker.check(a_file.get("error") is None and a_file.get("saved_unix_s"),
                  "device a's failure clears with its next save: %s" % a_file)

    # a flood of saves: 30 lines of 64 save calls each; the files are written at most once per
    # device and second (they coalesce), every call is answered, and a bystander is served
    bystander = daemon.connect()
    writes_before = {d["name"]: d["state_file"]["writes"] for d in client.call("status")["devices"]}
    started = time.monotonic()
    batch = ("[" + ",".join('{"jsonrpc":"2.0","id":%d,"method":"save"}' % k for k in range(64)) + "]\n").encode()
    answered = 0
    for _ in range(30):
        client.send_raw(batch)
        reply = client.read_reply()
        answered += sum(1 for r in reply if "result" in r) if isinstance(reply, list) else 0
        checker.check(bystander.call("version")["name"] == "imucald", "a bystander is served during the flood")
    elapsed_s = time.monotonic() - started
    checker.check(answered == 30 * 64, "every save of the flood is answered (%d)" % answered)
    for d in client.call("status")["devices"]:
        written = d["state_file"]["writes"] - writes_before[d["name"]]
        checker.check(written <= elapsed_s + 2, "device %s written %d times in %.1f s of 1920 saves"
                      % (d["name"], written, elapsed_s))
    bystander.close()

    # SIGTERM with device a's file blocked again: the others are saved, the exit says a state was lost
    os.remove(os.path.join(state_dir, "a.json"))
    os.makedirs(os.path.join(state_dir, "a.json"))
    for n in ("b", "c"):
        os.remove(os.path.join(state_dir, n + ".json"))
    client.close()
    code = daemon.stop()
    checker.check(code == 1, "SIGTERM exits 1 when a state could not be saved (got %s)" % code)
    for n in ("b", "c"):
        checker.check(os.path.isfile(os.path.join(state_dir, n + ".json")),
                      "device %s is saved at shutdown although device a failed" % n)
    if h.sanitizer_report(daemon.log_text()):
        checker.check(False, "no sanitizer report")
    periodic_saves(paths, tmp, capture, checker)
    return h.remove_scratch(tmp, checker.finish(daemon.log_tail()))


def periodic_saves(paths, tmp, capture, checker):
    run_dir = os.path.join(tmp, "periodic")
    os.makedirs(run_dir)
    config = h.base_config(run_dir, h.replay_devices(capture, ["p", "q"]))
    config["state_save_interval_s"] = 0.2
    state_dir = config["state_dir"]
    daemon = h.start_daemon(paths, run_dir, config, name="imucald-periodic")
    client = daemon.connect()
    client.call("status")

    def files():
        return {d["name"]: d["state_file"] for d in client.call("status")["devices"]}

    checker.check(h.wait_for(lambda: all((f.get("writes") or 0) > 0 for f in files().values())),
                  "periodic saves write both files without a save call: %s" % files())
    for n in ("p", "q"):
        checker.check(os.path.isfile(os.path.join(state_dir, n + ".json")), "%s.json written" % n)

    os.remove(os.path.join(state_dir, "p.json"))
    os.makedirs(os.path.join(state_dir, "p.json"))
    q_writes = files()["q"]["writes"]
    checker.check(h.wait_for(lambda: files()["p"].get("error") is not None),
                  "a failing periodic save shows in status: %s" % files()["p"])
    checker.check(h.wait_for(lambda: files()["q"]["writes"] > q_writes),
                  "the other device keeps saving (writes %d, then %s)" % (q_writes, files()["q"]))
    checker.check(client.call("version")["name"] == "imucald", "the socket answers meanwhile")

    os.rmdir(os.path.join(state_dir, "p.json"))
    checker.check(h.wait_for(lambda: files()["p"].get("error") is None),
                  "the failure clears once the path is writable: %s" % files()["p"])
    client.close()
    code = daemon.stop()
    checker.check(code == 0, "SIGTERM exits 0 with every state saved (got %s)" % code)
    if h.sanitizer_report(daemon.log_text()):
        checker.check(False, "no sanitizer report (periodic saves)")


if __name__ == "__main__":
    sys.exit(main())
