#!/usr/bin/env python3
"""Malformed JSON-RPC against a running imucald (docs/contracts.md §4).

GIVEN imucald with one looping replay device, a client that sends the corpus below, and a
second client that only watches and asks `version`
WHEN each corpus entry is written to the first client's connection
THEN the reply carries the JSON-RPC 2.0 error code the corpus names (or the result, or no reply
for notifications and empty lines), the same connection still answers `version` afterwards,
the second client keeps getting answers and notifications throughout, a line over 64 KiB
closes only its own connection (after an error reply), a line of exactly 64 KiB is served,
and a request dripped one byte per 100 ms is still answered.

usage: bad_requests.py BUILD_DIR
"""
import json
import os
import socket
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import daemon_harness as h  # noqa: E402

PARSE, INVALID, METHOD, PARAMS, DEVICE = -32700, -32600, -32601, -32602, -32000
OK = "ok"            # a result reply
NO_REPLY = None      # a notification, a batch of notifications, or an empty line
MAX_LINE = 64 * 1024  # docs/contracts.md §4: longer request lines are refused and the connection closed
DEV = "sim"


def req(method, params=None, rid=1, **extra):
    """One request line; `params` or `rid` of None leaves that member out."""
    body = {"jsonrpc": "2.0"}
    if rid is not None:
        body["id"] = rid
    body["method"] = method
    if params is not None:
        body["params"] = params
    body.update(extra)
    return (json.dumps(body) + "\n").encode()


def raw(text):
    return (text if isinstance(text, bytes) else text.encode()) + b"\n"


def nested_arrays(depth):
    return "[" * depth + "]" * depth


# (bytes written, expected, description). expected: an error code, OK, NO_REPLY, a list for a
# batch reply (one entry per reply, in order), or a tuple for several separate reply lines.
CORPUS = [
    # not JSON at all, or not all of it
    (raw("this is not json"), PARSE, "plain text"),
    (raw("{"), PARSE, "lone brace"),
    (raw('{"jsonrpc":"2.0","id":1,"method":"vers'), PARSE, "truncated inside a string"),
    (raw('{"jsonrpc":"2.0","id":1,"method":"version"'), PARSE, "truncated before the brace"),
    (raw('{"jsonrpc":"2.0","id":1,"method":"version",}'), PARSE, "trailing comma"),
    (raw('{"jsonrpc":"2.0","id":1,"method":"version"}}'), PARSE, "extra closing brace"),
    (raw('{"jsonrpc":"2.0","id":1,"method":"version"} x'), PARSE, "trailing garbage"),
    (raw("{'jsonrpc':'2.0','id':1,'method':'version'}"), PARSE, "single quotes"),
    (raw('{"jsonrpc":"2.0","id":1,"method":"version"} // c'), PARSE, "comment"),
    (raw('{"jsonrpc":"2.0","id":NaN,"method":"version"}'), PARSE, "NaN literal"),
    (raw('{"jsonrpc":"2.0","id":Infinity,"method":"version"}'), PARSE, "Infinity literal"),
    (raw('{"jsonrpc":"2.0","id":01,"method":"version"}'), PARSE, "leading zero"),
    (raw('{"jsonrpc":"2.0","id":1,"method":"ver\tsion"}'), PARSE, "raw tab in a string"),
    (raw('{"jsonrpc":"2.0","id":1,"method":"\\x41"}'), PARSE, "bad escape"),
    (raw('{"jsonrpc":"2.0","id":1,"method":"\\ud800"}'), PARSE, "lone surrogate escape"),
    (raw("]"), PARSE, "lone bracket"),
    # top level is not an object
    (raw("[]"), INVALID, "empty batch"),
    (raw("[1]"), [INVALID], "batch of a number"),
    (raw("[1,2,3]"), [INVALID] * 3, "batch of numbers"),
    (raw('[[]]'), [INVALID], "batch of an empty batch"),
    (raw("5"), INVALID, "number"),
    (raw("-1.5e3"), INVALID, "float"),
    (raw('"version"'), INVALID, "string"),
    (raw("null"), INVALID, "null"),
    (raw("true"), INVALID, "boolean"),
    (raw("{}"), INVALID, "empty object"),
    # jsonrpc member
    (raw('{"id":1,"method":"version"}'), INVALID, "jsonrpc missing"),
    (req("version", jsonrpc="1.0"), INVALID, "jsonrpc 1.0"),
    (req("version", jsonrpc=2.0), INVALID, "jsonrpc as a number"),
    (req("version", jsonrpc=None), INVALID, "jsonrpc null"),
    (req("version", jsonrpc=["2.0"]), INVALID, "jsonrpc as an array"),
    # method member
    (raw('{"jsonrpc":"2.0","id":1}'), INVALID, "method missing"),
    (raw('{"jsonrpc":"2.0","id":1,"method":5}'), INVALID, "method a number"),
    (raw('{"jsonrpc":"2.0","id":1,"method":null}'), INVALID, "method null"),
    (raw('{"jsonrpc":"2.0","id":1,"method":["version"]}'), INVALID, "method an array"),
    (raw('{"jsonrpc":"2.0","id":1,"method":{"name":"version"}}'), INVALID, "method an object"),
    (req(""), METHOD, "empty method"),
    (req("no_such_method"), METHOD, "unknown method"),
    (req("VERSION"), METHOD, "method names are case-sensitive"),
    (req("rpc.discover"), METHOD, "rpc.discover"),
    (req("version\u0000"), METHOD, "method with an escaped NUL"),
    (req("v\u00e9rsion"), METHOD, "method with non-ASCII UTF-8"),
    (req("m" * 60000), METHOD, "60000-byte method name"),
    # id member
    (raw('{"jsonrpc":"2.0","id":{},"method":"version"}'), INVALID, "id an object"),
    (raw('{"jsonrpc":"2.0","id":[1],"method":"version"}'), INVALID, "id an array"),
    (raw('{"jsonrpc":"2.0","id":true,"method":"version"}'), INVALID, "id a boolean"),
    (req("version", rid=None), NO_REPLY, "notification (no id)"),
    (req("no_such_method", rid=None), NO_REPLY, "notification of an unknown method"),
    (req("version", rid="text-id"), OK, "string id"),
    (raw('{"jsonrpc":"2.0","id":null,"method":"version"}'), OK, "null id"),
    (req("version", rid=1.5), OK, "fractional id"),
    (req("version", rid=-7), OK, "negative id"),
    # params member: not an object, for every method
    (req("version", params=[]), PARAMS, "version params an array"),
    (req("status", params=True), PARAMS, "status params a boolean"),
    (req("devices", params="x"), PARAMS, "devices params a string"),
    (raw('{"jsonrpc":"2.0","id":1,"method":"calibration","params":null}'), PARAMS, "params null"),
    (req("calibration", params=[DEV]), PARAMS, "calibration params by position"),
    (req("reset", params=DEV), PARAMS, "reset params a string"),
    (req("save", params=5), PARAMS, "save params a number"),
    (req("watch", params=[]), PARAMS, "watch params an array"),
    (req("unwatch", params="all"), PARAMS, "unwatch params a string"),
    # device of the wrong type, or unknown
    (req("calibration", {"device": 5}), PARAMS, "calibration device a number"),
    (req("calibration", {"device": None}), PARAMS, "calibration device null"),
    (req("calibration", {"device": [DEV]}), PARAMS, "calibration device an array"),
    (req("calibration", {"device": {"name": DEV}}), PARAMS, "calibration device an object"),
    (req("calibration", {"device": "nope"}), DEVICE, "calibration unknown device"),
    (req("calibration", {"device": ""}), DEVICE, "calibration empty device name"),
    (req("calibration", {"device": DEV}), OK, "calibration of the device"),
    (req("calibration"), OK, "calibration of all devices"),
    (req("reset"), PARAMS, "reset without params"),
    (req("reset", {}), PARAMS, "reset without device"),
    (req("reset", {"device": True}), PARAMS, "reset device a boolean"),
    (req("reset", {"device": 1e10}), PARAMS, "reset device a float"),
    (req("reset", {"device": "nope"}), DEVICE, "reset unknown device"),
    (req("reset", {"device": DEV}), OK, "reset the device"),
    (req("save", {"device": 0}), PARAMS, "save device a number"),
    (req("save", {"device": [None]}), PARAMS, "save device an array"),
    (req("save", {"device": "nope"}), DEVICE, "save unknown device"),
    (req("save", {"device": DEV}), OK, "save the device"),
    (req("watch", {"device": 1}), PARAMS, "watch device a number"),
    (req("watch", {"device": "nope"}), DEVICE, "watch unknown device"),
    # watch rate_hz
    (req("watch", {"rate_hz": -1}), PARAMS, "watch rate_hz negative"),
    (req("watch", {"rate_hz": 0}), PARAMS, "watch rate_hz zero"),
    (req("watch", {"rate_hz": -0.0}), PARAMS, "watch rate_hz negative zero"),
    (req("watch", {"rate_hz": 1e-400}), PARAMS, "watch rate_hz underflowing to zero"),
    (req("watch", {"rate_hz": "NaN"}), PARAMS, "watch rate_hz NaN as a string"),
    (req("watch", {"rate_hz": "10"}), PARAMS, "watch rate_hz a numeric string"),
    (req("watch", {"rate_hz": None}), PARAMS, "watch rate_hz null"),
    (req("watch", {"rate_hz": True}), PARAMS, "watch rate_hz a boolean"),
    (req("watch", {"rate_hz": [10]}), PARAMS, "watch rate_hz an array"),
    (req("watch", {"rate_hz": 1e308}), OK, "watch rate_hz huge (clamped to the worker rate)"),
    (req("unwatch"), OK, "unwatch"),
    # watch streams
    (req("watch", {"streams": "sample"}), PARAMS, "watch streams a string"),
    (req("watch", {"streams": {"sample": True}}), PARAMS, "watch streams an object"),
    (req("watch", {"streams": []}), PARAMS, "watch streams empty"),
    (req("watch", {"streams": ["bogus"]}), PARAMS, "watch unknown stream"),
    (req("watch", {"streams": ["sample", "Calibration"]}), PARAMS, "watch stream wrong case"),
    (req("watch", {"streams": [1]}), PARAMS, "watch stream a number"),
    (req("watch", {"streams": [None]}), PARAMS, "watch stream null"),
    (req("watch", {"streams": [["sample"]]}), PARAMS, "watch stream nested"),
    (req("watch", {"bogus": 1}), PARAMS, "watch unknown parameter"),
    (req("watch", {"device": DEV, "rate_hz": 5, "streams": ["sample", "sample"]}), OK,
     "watch with a repeated stream"),
    (req("unwatch"), OK, "unwatch again"),
    # huge numbers
    (raw('{"jsonrpc":"2.0","id":18446744073709551616,"method":"version"}'), OK, "id 2^64"),
    (raw('{"jsonrpc":"2.0","id":18446744073709551615,"method":"version"}'), OK, "id 2^64-1"),
    (raw('{"jsonrpc":"2.0","id":-9223372036854775809,"method":"version"}'), OK, "id -2^63-1"),
    (raw('{"jsonrpc":"2.0","id":1e308,"method":"version"}'), OK, "id 1e308"),
    (raw('{"jsonrpc":"2.0","id":1e-400,"method":"version"}'), OK, "id underflowing to 0"),
    (raw('{"jsonrpc":"2.0","id":1e400,"method":"version"}'), PARSE, "id 1e400 (overflows a double)"),
    (raw('{"jsonrpc":"2.0","id":-1e400,"method":"version"}'), PARSE, "id -1e400"),
    (raw('{"jsonrpc":"2.0","id":%s,"method":"version"}' % ("9" * 400)), PARSE,
     "id of 400 digits"),
    (raw('{"jsonrpc":"2.0","id":%s,"method":"version"}' % ("9" * 300)), OK, "id of 300 digits"),
    (raw('{"jsonrpc":"2.0","id":1,"method":"watch","params":{"rate_hz":1e400}}'), PARSE,
     "rate_hz 1e400"),
    (raw('{"jsonrpc":"2.0","id":1,"method":"version","params":{"x":%s}}' % ("1" * 60000)), PARSE,
     "a 60000-digit number in params"),
    (raw("1e400"), PARSE, "top-level 1e400"),
    # deep nesting
    (raw(nested_arrays(10000)), INVALID, "10000 nested arrays"),
    (raw(nested_arrays(32000)), INVALID, "32000 nested arrays (64000 bytes)"),
    (raw('{"jsonrpc":"2.0","id":1,"method":"version","params":{"a":%s}}' % nested_arrays(10000)),
     INVALID, "10000 nested arrays in params"),
    (raw('{"a":' * 5000 + "1" + "}" * 5000), INVALID, "5000 nested objects"),
    (raw("[" * 60000), PARSE, "60000 unclosed arrays"),
    (raw('{"jsonrpc":"2.0","id":1,"method":"version","params":{"a":%s}}' % nested_arrays(50)), OK,
     "50 nested arrays in params"),
    # invalid UTF-8 and binary bytes
    (b'{"jsonrpc":"2.0","id":1,"method":"\xff"}\n', PARSE, "0xff in a string"),
    (b'{"jsonrpc":"2.0","id":"\xc0\xaf","method":"version"}\n', PARSE, "overlong encoding in the id"),
    (b'{"jsonrpc":"2.0","id":1,"method":"\xed\xa0\x80"}\n', PARSE, "UTF-8 encoded surrogate"),
    (b'{"jsonrpc":"2.0","id":1,"method":"\xe2\x82"}\n', PARSE, "truncated UTF-8 sequence"),
    (b'{"jsonrpc":"2.0","id":1,"method":"version","params":{"\xfe":1}}\n', PARSE,
     "invalid UTF-8 in a key"),
    (b"\x00\n", PARSE, "a NUL byte"),
    (b'{"jsonrpc":"2.0","id":1,"method":"version"}\x00\n', PARSE, "NUL after the request"),
    (b'{"jsonrpc":"2.0","id":1,"method":"vers\x00ion"}\n', PARSE, "NUL inside a string"),
    (b"\x00" * 1000 + b"\n", PARSE, "1000 NUL bytes"),
    (bytes(b for b in range(256) if b != 0x0A) * 50 + b"\n", PARSE, "12750 binary bytes"),
    (bytes((i * 7919 + 13) % 256 for i in range(30000) if (i * 7919 + 13) % 256 != 0x0A) + b"\n",
     PARSE, "pseudo-random binary bytes"),
    (b"\x1b[2J\x1b[H\n", PARSE, "terminal escape sequence"),
    # line endings and empty lines
    (req("version")[:-1] + b"\r\n", OK, "CRLF line ending"),
    (b"\n", NO_REPLY, "empty line"),
    (b"\r\n", NO_REPLY, "empty CRLF line"),
    (b" \t \r\n", NO_REPLY, "blank line"),
    (b"\n\n\n\n", NO_REPLY, "several empty lines"),
    (b"\r\r\n", NO_REPLY, "two CRs (JSON whitespace)"),
    (req("version") + req("status") + b"\n" + req("nope"), (OK, OK, METHOD),
     "three requests in one write"),
    # batches
    (raw("[%s]" % ",".join([req("version", rid=i).decode().strip() for i in range(3)])),
     [OK] * 3, "batch of three"),
    (raw("[%s]" % ",".join([req("version", rid=i).decode().strip() for i in range(64)])),
     [OK] * 64, "batch of 64, the most one may hold"),
    (raw("[%s]" % ",".join([req("status", rid=i).decode().strip() for i in range(1000)])),
     INVALID, "batch of 1000 status calls (under 64 KiB): refused whole, not a megabyte of replies"),
    (raw("[%s,1,%s]" % (req("version", rid=None).decode().strip(),
                        req("nope", rid=3).decode().strip())), [INVALID, METHOD],
     "batch of a notification, a number and an unknown method"),
    (raw("[%s]" % req("version", rid=None).decode().strip()), NO_REPLY, "batch of notifications"),
    (raw("[%s" % req("version").decode().strip()), PARSE, "unterminated batch"),
]


def codes_of(reply):
    """OK or the error code of one reply object."""
    if not isinstance(reply, dict) or reply.get("jsonrpc") != "2.0":
        return "malformed %r" % (reply,)
    if "error" in reply and "result" not in reply:
        return reply["error"].get("code")
    if "result" in reply and "error" not in reply:
        return OK
    return "malformed %r" % (reply,)


class Probe:
    """Sends a corpus entry and then `version` with a unique id; collects what came before."""

    def __init__(self):
        self.counter = 0

    def run(self, client, data, drip_s=0.0):
        self.counter += 1
        probe_id = "probe-%d" % self.counter
        if drip_s > 0:
            for i in range(len(data)):
                client.send_raw(data[i:i + 1])
                time.sleep(drip_s)
        else:
            client.send_raw(data)
        client.send_raw((json.dumps({"jsonrpc": "2.0", "id": probe_id, "method": "version"}) +
                         "\n").encode())
        before = []
        while True:
            message = client.read_reply()
            if isinstance(message, dict) and message.get("id") == probe_id:
                return before, message
            before.append(message)


def matches(expected, replies):
    if expected is NO_REPLY:
        return len(replies) == 0
    if isinstance(expected, tuple):
        return len(replies) == len(expected) and all(
            not isinstance(r, list) and codes_of(r) == e for r, e in zip(replies, expected))
    if len(replies) != 1:
        return False
    reply = replies[0]
    if isinstance(expected, list):
        return isinstance(reply, list) and [codes_of(r) for r in reply] == expected
    if isinstance(reply, list):
        return False
    if codes_of(reply) != expected:
        return False
    # a reply to a request that could not be read carries id null (JSON-RPC 2.0 §5)
    return expected != PARSE or reply.get("id", "missing") is None


def summary(replies, limit=300):
    text = json.dumps(replies)
    return text if len(text) <= limit else text[:limit] + "..."


def oversize_closes(sock_path, data):
    """Whether `data` gets an error reply (-32600) and then end of stream on its own connection."""
    c = h.Client(sock_path)
    try:
        try:
            c.send_raw(data)
        except (BrokenPipeError, ConnectionResetError):
            pass
        got_error = False
        try:
            while True:
                message = c.read_message()
                if isinstance(message, dict) and message.get("error", {}).get("code") == INVALID:
                    got_error = True
                elif isinstance(message, dict) and "result" in message:
                    return False, "answered instead of closing"
        except (ConnectionError, OSError):
            return got_error, "closed" + ("" if got_error else " without the error reply")
        except socket.timeout:
            return False, "neither answered nor closed within the bound"
    finally:
        c.close()


def main():
    paths = h.Paths(h.build_dir_from_argv())
    checker = h.Checker()
    check = checker.check
    tmp = h.scratch_dir("imucald_bad_requests_")
    capture = h.make_capture(paths, tmp, duration_s=20)
    config = h.base_config(tmp, [{"name": DEV, "transport": "replay", "path": capture,
                                  "protocol": "csv", "speed": 1.0, "loop": True}])
    sock_path = config["socket"]["path"]
    daemon = h.Daemon(paths, h.write_config(tmp, config), os.path.join(tmp, "imucald.log"),
                      sock_path)
    client = daemon.connect()
    bystander = daemon.connect()
    check(bystander.call("watch", {"device": DEV, "rate_hz": 10, "streams": ["sample"]}) ==
          {"watching": True}, "the bystander watches")
    bystander_calls = 0

    def bystander_ok(when):
        nonlocal bystander_calls
        try:
            ok = bystander.call("version").get("name") == "imucald"
        except (OSError, ConnectionError, RuntimeError, ValueError) as e:
            ok = False
            print("bystander:", e)
        bystander_calls += 1
        return check(ok, "the untouched client answers after " + when)

    probe = Probe()
    for data, expected, description in CORPUS:
        check(len(data) <= MAX_LINE + 1, "corpus entry under the line limit: " + description)
        try:
            replies, probe_reply = probe.run(client, data)
        except (OSError, ConnectionError, ValueError) as e:
            check(False, "%s: connection broke (%s)" % (description, e))
            if not daemon.alive():
                break
            client.close()
            client = daemon.connect()
            continue
        check(matches(expected, replies), "%s: expected %s, got %s"
              % (description, expected, summary(replies)))
        check(probe_reply.get("result", {}).get("name") == "imucald",
              "%s: the connection still answers version" % description)
        bystander_ok(description)
    print("corpus: %d cases" % len(CORPUS), flush=True)

    # the line-length limit: exactly 64 KiB is served (also with CRLF), one byte more is not
    pad_prefix = b'{"jsonrpc":"2.0","id":"big","method":"version","params":{"pad":"'
    pad_suffix = b'"}}'

    def line_of(n):
        return pad_prefix + b"x" * (n - len(pad_prefix) - len(pad_suffix)) + pad_suffix

    for name, data in (("a line of exactly 64 KiB", line_of(MAX_LINE) + b"\n"),
                       ("a line of exactly 64 KiB with CRLF", line_of(MAX_LINE) + b"\r\n")):
        replies, probe_reply = probe.run(client, data)
        check(matches(OK, replies), "%s is served: %s" % (name, summary(replies)))
        check(probe_reply.get("result", {}).get("name") == "imucald", name + ": still answers")
    for name, data in (("a line one byte over 64 KiB", line_of(MAX_LINE + 1) + b"\n"),
                       ("a line of 100 KiB", line_of(100 * 1024) + b"\n"),
                       ("70 KiB without a line end", b"x" * (70 * 1024)),
                       ("70 KiB of binary without a line end",
                        bytes((i * 31 + 7) % 256 for i in range(70 * 1024)).replace(b"\n", b"\0"))):
        closed, how = oversize_closes(sock_path, data)
        check(closed, "%s: error reply, then the connection closes (%s)" % (name, how))
        check(client.call("version")["name"] == "imucald", name + ": the first client still answers")
        bystander_ok(name)

    # a valid request, one byte per 100 ms, while the bystander keeps asking
    drip = b'{"jsonrpc":"2.0","id":9,"method":"version"}\n'
    started = time.monotonic()
    for i in range(len(drip)):
        client.send_raw(drip[i:i + 1])
        time.sleep(0.1)
        if i % 10 == 0:
            bystander_ok("byte %d of the dripped request" % i)
    reply = client.read_reply()
    check(reply.get("id") == 9 and reply.get("result", {}).get("name") == "imucald",
          "the dripped request (%d bytes over %.1f s) is answered: %s"
          % (len(drip), time.monotonic() - started, summary([reply])))

    # a dripped malformed request gets its error on a connection that stays usable
    replies, probe_reply = probe.run(client, b'{"jsonrpc":"2.0","id":10,"method":"nope"}\n',
                                     drip_s=0.02)
    check(matches(METHOD, replies), "a dripped unknown method: %s" % summary(replies))

    # the bystander's stream never stopped, and the server counted what it refused
    bystander.drain()
    check(bystander.notifications > 0 and bystander.last_notification is not None and
          time.monotonic() - bystander.last_notification < 2.0,
          "the bystander kept receiving notifications (%d)" % bystander.notifications)
    status = client.call("status")
    check(status["server"]["disconnected_oversize"] == 4,
          "4 oversize disconnects counted: %s" % status["server"])
    check(status["server"]["disconnected_stalled"] == 0, "no client was stalled")
    check(status["clients"] == 2, "both clients still connected: %s" % status["clients"])
    client.close()
    bystander.close()

    code = daemon.stop()
    log = daemon.log_text()
    check(code == 0, "SIGTERM exits 0 (got %s)" % code)
    check(not h.sanitizer_report(log), "no sanitizer report in the daemon's log")
    print("%d corpus cases, %d bystander calls" % (len(CORPUS), bystander_calls))
    return h.remove_scratch(tmp, checker.finish("daemon log:\n" + log[-4000:]))


if __name__ == "__main__":
    sys.exit(main())
