"""imucal's Python client: JSON-RPC over imucald's Unix socket (docs/contracts.md §4).

Standard library only. One request at a time; notifications (from `watch`) are counted as they
pass and handed out by `watch()`'s iterator.

    import imucal_client
    with imucal_client.Client() as daemon:
        c = daemon.calibration("imu0")
        print(c.scale, c.scale_sigma, c.converged)
        for note in daemon.watch("imu0", rate_hz=2, streams=["calibration"]):
            print(note["params"]["scale"])

Errors: RpcError for an error reply (its code and message), ConnectionError when the daemon
closes the connection, OSError (FileNotFoundError, PermissionError, ...) from connecting, and
socket.timeout when no reply comes within the client's timeout.
"""
import dataclasses
import json
import select
import socket
import time

DEFAULT_SOCKET = "/run/imucald/imucald.sock"

__all__ = ["Client", "Calibration", "RpcError", "DEFAULT_SOCKET"]


class RpcError(RuntimeError):
    """An error reply: `code` (JSON-RPC), `message`, and the method that got it."""

    def __init__(self, method, error):
        self.method = method
        self.code = error.get("code") if isinstance(error, dict) else None
        self.message = error.get("message") if isinstance(error, dict) else str(error)
        super().__init__("%s: %s (%s)" % (method, self.message, self.code))


@dataclasses.dataclass
class Calibration:
    """The calibration object of one device, typed; `raw` holds every member as sent."""

    device: str
    method: str
    model: str
    scale: list
    scale_sigma: list
    bias_radps: list
    bias_sigma_radps: list
    matrix: list
    observable: list
    converged: bool
    samples: int
    time_s: float
    raw: dict

    @classmethod
    def from_object(cls, obj):
        return cls(device=obj["device"], method=obj["method"], model=obj["model"],
                   scale=obj["scale"], scale_sigma=obj["scale_sigma"],
                   bias_radps=obj["bias_radps"], bias_sigma_radps=obj["bias_sigma_radps"],
                   matrix=obj["matrix"], observable=obj["observable"],
                   converged=obj["converged"], samples=obj["samples"], time_s=obj["time_s"],
                   raw=obj)


def is_notification(message):
    return isinstance(message, dict) and "method" in message and "id" not in message


class Client:
    """A connection to imucald. `timeout_s` bounds every wait for the daemon."""

    def __init__(self, path=DEFAULT_SOCKET, timeout_s=10.0):
        self.path = path
        self.timeout_s = timeout_s
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.settimeout(timeout_s)
        try:
            self.sock.connect(path)
        except OSError:
            self.sock.close()
            raise
        self.buffer = b""
        self.next_id = 1
        self.notifications = 0          # notifications read so far
        self.last_notification = None   # time.monotonic() of the newest one
        self._pending = []              # notifications read while waiting for a reply

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def fileno(self):
        return self.sock.fileno()

    def close(self):
        try:
            self.sock.close()
        except OSError:
            pass

    # -- lines and messages ---------------------------------------------------------------
    def send_raw(self, data):
        """Sends bytes as they are (for tests of the server's framing)."""
        self.sock.sendall(data)

    def _split_line(self):
        if b"\n" not in self.buffer:
            return None
        line, self.buffer = self.buffer.split(b"\n", 1)
        return line

    def read_line(self):
        """The next line (bytes, without LF); ConnectionError at the end of the stream."""
        while True:
            line = self._split_line()
            if line is not None:
                return line
            chunk = self.sock.recv(1 << 18)
            if not chunk:
                raise ConnectionError("closed by the daemon")
            self.buffer += chunk

    def _note(self, message):
        if is_notification(message):
            self.notifications += 1
            self.last_notification = time.monotonic()
        return message

    def read_message(self):
        """The next message (a reply, a batch of replies, or a notification), as parsed JSON."""
        return self._note(json.loads(self.read_line()))

    def read_reply(self):
        """The next message that is not a notification; notifications meanwhile are kept."""
        while True:
            message = self.read_message()
            if isinstance(message, list) or "id" in message:
                return message
            self._pending.append(message)
            del self._pending[:-1024]  # nobody iterates them: keep the newest only

    def request(self, method, params=None, request_id=None):
        """Sends one request and returns its whole reply object (result or error)."""
        if request_id is None:
            request_id = self.next_id
            self.next_id += 1
        request = {"jsonrpc": "2.0", "id": request_id, "method": method}
        if params is not None:
            request["params"] = params
        self.send_raw((json.dumps(request) + "\n").encode())
        return self.read_reply()

    def call(self, method, params=None):
        """The result of `method`; RpcError for an error reply."""
        reply = self.request(method, params)
        if "error" in reply:
            raise RpcError(method, reply["error"])
        return reply["result"]

    def drain(self):
        """Reads and counts what has arrived, without waiting; False once the daemon closed."""
        while True:
            ready, _, _ = select.select([self.sock], [], [], 0)
            if not ready:
                break
            try:
                chunk = self.sock.recv(1 << 20)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                return False
            if not chunk:
                return False
            self.buffer += chunk
        while True:
            line = self._split_line()
            if line is None:
                return True
            try:
                self._note(json.loads(line))
            except ValueError:
                continue

    # -- typed calls ----------------------------------------------------------------------
    def calibration(self, device):
        """One device's calibration object as a Calibration."""
        return Calibration.from_object(self.call("calibration", {"device": device}))

    def watch(self, device=None, rate_hz=None, streams=None):
        """Starts notifications and returns an iterator over them ({"method", "params"}).

        The iterator ends when the daemon closes the connection; it raises socket.timeout when
        none comes within the client's timeout."""
        params = {}
        if device is not None:
            params["device"] = device
        if rate_hz is not None:
            params["rate_hz"] = rate_hz
        if streams is not None:
            params["streams"] = list(streams)
        self.call("watch", params)
        return self._notifications()

    def _notifications(self):
        while True:
            while self._pending:
                yield self._pending.pop(0)
            try:
                message = self.read_message()
            except ConnectionError:
                return
            if is_notification(message):
                yield message
