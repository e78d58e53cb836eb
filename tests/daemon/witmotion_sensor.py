#!/usr/bin/env python3
"""A WitMotion WT901 for the tests, written from the WT901 datasheet independently of imucald's
encoder and configurer. It talks over a pseudo-terminal master it inherits, and behaves as the
datasheet says: it starts at its stored settings (10 Hz; acceleration, angular velocity, angle
and magnetic field), takes register writes only within 10 s of the unlock, answers register
reads, switches its bit rate at once on a BAUD write, and keeps settings over a power cycle only
after SAVE.

  witmotion_sensor.py --fd N --samples CSV [--baud 9600] [--ignore-unlock] [--speed F]

  --samples CSV     the sample CSV (imucal sim) whose rows it sends, 200 Hz device time
  --baud N          the bit rate it starts at; while the port's termios speed differs, what it
                    reads is garbage to it and what it sends is garbage to the port   [9600]
  --ignore-unlock   a clone that ignores the unlock, so it takes no write
  --speed F         device time runs F times faster than the wall clock              [1]

stdout: one JSON object per line: {"event": "ready"}, {"event": "command", "reg", "value",
"taken"} for each write, {"event": "read", "reg"}, {"event": "streaming", "hz"} when the rate
changes, {"event": "end"} when the samples are all sent, and on SIGTERM {"event": "summary"}
with the bytes received, the commands, and the bytes that were no command.

The recorded motion (the CSV's rows) starts with the first return rate of 50 Hz or more that is
written; before it the sensor lies still (the first second of rows, repeated).
"""
import argparse
import datetime
import json
import os
import random
import select
import signal
import struct
import sys
import termios
import time

RATES_HZ = {0x01: 0.2, 0x02: 0.5, 0x03: 1, 0x04: 2, 0x05: 5, 0x06: 10, 0x07: 20, 0x08: 50, 0x09: 100,
            0x0B: 200}
BAUDS = {1: 4800, 2: 9600, 3: 19200, 4: 38400, 5: 57600, 6: 115200, 7: 230400, 8: 460800, 9: 921600}
TERMIOS_BAUD = {getattr(termios, "B%d" % b): b for b in BAUDS.values()}
TICK_S = 0.005  # the sensor samples at 200 Hz
G_MPS2 = 9.80665


def event(**fields):
    sys.stdout.write(json.dumps(fields) + "\n")
    sys.stdout.flush()


def frame(kind, values):
    body = bytes([0x55, kind]) + struct.pack("<4h", *values)
    return body + bytes([sum(body) & 0xFF])


def i16(v):
    return max(-32768, min(32767, int(round(v))))


class Sensor:
    def __init__(self, args):
        self.fd = args.fd
        self.speed = args.speed
        self.ignore_unlock = args.ignore_unlock
        self.baud = args.baud
        self.regs = {0x02: 0x001E, 0x03: 0x06, 0x04: {v: k for k, v in BAUDS.items()}[args.baud]}
        self.unlocked_until = -1.0
        self.rows = []
        with open(args.samples) as f:
            next(f)
            for line in f:
                self.rows.append([float(x) for x in line.split(",")])
        self.start = time.monotonic()
        self.tick = 0
        self.next_sample_tick = 0
        self.motion_start = None
        self.ended = False
        self.pending = bytearray()
        self.received = 0
        self.commands = 0
        self.noise = 0
        self.clock0 = datetime.datetime(2026, 12, 24, 8, 0, 0)

    def line_matches(self):
        """Whether the port runs at the sensor's bit rate (the master sees the slave's termios)."""
        try:
            return TERMIOS_BAUD.get(termios.tcgetattr(self.fd)[4]) == self.baud
        except termios.error:
            return False

    def period_ticks(self):
        hz = RATES_HZ.get(self.regs[0x03])
        return None if hz is None else max(1, int(round(1.0 / hz / TICK_S)))

    def on_bytes(self, data):
        self.received += len(data)
        if not self.line_matches():
            self.noise += len(data)
            return
        self.pending += data
        while len(self.pending) >= 5:
            start = self.pending.find(b"\xff\xaa")
            if start < 0:
                self.noise += len(self.pending) - 1
                del self.pending[:-1]
                return
            if start > 0:
                self.noise += start
                del self.pending[:start]
                continue
            if len(self.pending) < 5:
                return
            reg, lo, hi = self.pending[2], self.pending[3], self.pending[4]
            del self.pending[:5]
            self.command(reg, lo | (hi << 8))

    def command(self, reg, value):
        self.commands += 1
        now = time.monotonic()
        if reg == 0x27:  # read four registers from `value`
            event(event="read", reg=value)
            regs = [self.regs.get(value + i, 0) for i in range(4)]
            self.write(frame(0x5F, [r - 65536 if r > 32767 else r for r in regs]))
            return
        if reg == 0x69:
            taken = value == 0xB588 and not self.ignore_unlock
            if taken:
                self.unlocked_until = now + 10.0
            event(event="command", reg=reg, value=value, taken=taken)
            return
        taken = now <= self.unlocked_until and reg in (0x00, 0x02, 0x03, 0x04)
        if taken and reg == 0x03 and value not in RATES_HZ:
            taken = False
        if taken and reg == 0x04 and value not in BAUDS:
            taken = False
        event(event="command", reg=reg, value=value, taken=taken)
        if not taken:
            return
        if reg == 0x00:
            return  # SAVE: the emulator has no power cycle; the event is what the test checks
        self.regs[reg] = value
        if reg == 0x04:
            self.baud = BAUDS[value]
        if reg == 0x03:
            hz = RATES_HZ[value]
            event(event="streaming", hz=hz, wall_s=now - self.start)
            if hz >= 50 and self.motion_start is None:
                self.motion_start = self.tick
            self.next_sample_tick = self.tick

    def sample_frames(self, tick):
        # at rest before the motion: the first second of the recording, over and over
        r = tick % min(200, len(self.rows)) if self.motion_start is None else tick - self.motion_start
        if r >= len(self.rows):
            return None
        _, gx, gy, gz, ax, ay, az, mx, my, mz = self.rows[r]
        content = self.regs[0x02]
        out = b""
        if content & 0x01:
            t = self.clock0 + datetime.timedelta(seconds=tick * TICK_S)
            ms = t.microsecond // 1000
            out += bytes([0x55, 0x50, t.year - 2000, t.month, t.day, t.hour, t.minute, t.second,
                          ms & 0xFF, ms >> 8])
            out += bytes([sum(out[-10:]) & 0xFF])
        if content & 0x02:
            out += frame(0x51, [i16(a / G_MPS2 / 16.0 * 32768) for a in (ax, ay, az)] + [2500])
        if content & 0x04:
            dps = 180.0 / 3.141592653589793
            out += frame(0x52, [i16(w * dps / 2000.0 * 32768) for w in (gx, gy, gz)] + [2500])
        if content & 0x08:
            out += frame(0x53, [0, 0, 0, 0])
        if content & 0x10:
            out += frame(0x54, [i16(m / 0.1) for m in (mx, my, mz)] + [2500])
        return out

    def write(self, data):
        if not self.line_matches():  # a receiver at another bit rate reads garbage
            data = bytes(random.randrange(256) for _ in data)
        try:
            os.write(self.fd, data)
        except BlockingIOError:
            pass
        except OSError:
            pass  # no one has the slave open

    def pump(self):
        reached = int((time.monotonic() - self.start) * self.speed / TICK_S)
        out = bytearray()
        period = self.period_ticks()
        while self.tick < reached:
            if not self.ended and period is not None and self.tick >= self.next_sample_tick:
                frames = self.sample_frames(self.tick)
                if frames is None:
                    self.ended = True
                    event(event="end", wall_s=time.monotonic() - self.start)
                else:
                    out += frames
                self.next_sample_tick = self.tick + period
            self.tick += 1
        if out:
            self.write(bytes(out))

    def run(self):
        event(event="ready")
        while True:
            readable, _, _ = select.select([self.fd], [], [], 0.002)
            if readable:
                try:
                    data = os.read(self.fd, 4096)
                except OSError:
                    data = b""
                if data:
                    self.on_bytes(data)
                else:
                    time.sleep(0.002)  # EIO: no one has the slave open yet
            self.pump()

    def summary(self):
        event(event="summary", bytes_received=self.received, commands=self.commands, noise_bytes=self.noise)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--fd", type=int, required=True)
    parser.add_argument("--samples", required=True)
    parser.add_argument("--baud", type=int, default=9600)
    parser.add_argument("--ignore-unlock", action="store_true")
    parser.add_argument("--speed", type=float, default=1.0)
    args = parser.parse_args()
    sensor = Sensor(args)

    def stop(*_):
        sensor.summary()
        os._exit(0)

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    sensor.run()


if __name__ == "__main__":
    main()
