#!/usr/bin/python3
"""Reference reader for ArduPilot DataFlash logs, used as an independent test peer.

Reads the binary form (.bin / .BIN) and, more loosely, the text form (.log)
written by ground stations.  Written from ArduPilot's documented log format
(libraries/AP_Logger/LogStructure.h and libraries/AP_Logger/README.md of
ArduPilot, and https://ardupilot.org/dev/docs/code-overview-adding-a-new-log-message.html);
see FORMATS.md next to this file for the byte layouts relied upon.
Standard library only.

Usage:
  dataflash_reference.py FILE                  summary JSON of every message type
  dataflash_reference.py FILE --message NAME [--instance K]
                                               every record of one message type
                                               (optionally one instance), one JSON
                                               object per line
  dataflash_reference.py FILE.bin --to-text OUT.log
                                               the binary log in the text form, one
                                               line per message, as ground stations
                                               write it (see "Text output" below)
Options:
  --raw        print stored integers as they are (no format-character scaling)

Value conventions of the JSON output (binary form):
  * format characters c, C, e, E are stored as value*100 and are printed
    divided by 100; L (latitude/longitude) is stored as degrees*1e7 and is
    printed multiplied by 1e-7.  Every other numeric character is printed as
    stored.  FMTU multipliers are reported per field but never applied
    (the documentation says they apply to the raw stored value; applying
    both would scale twice).
  * n, N, Z strings are cut at the first NUL; a (int16_t[32]) is a list.
  * float/double are the exact binary value widened to double; NaN and
    +/-inf become null.

Text output (--to-text), the form Mission Planner writes and pymavlink's
DFReader_text reads: "NAME, v1, v2, ..." with ", " between fields; FMT lines
as "FMT, type, length, NAME, format, Col1,Col2,..." (the columns joined by a
bare comma).  Integers in decimal; c, C, e, E, L scaled as above and printed
with repr() (round-trip for the double); f with "%.9g" (enough digits to give
back the float32); d with repr(); NaN and +/-inf as nan; strings as they are;
a (int16_t[32]) as pymavlink shows an array, array('h', [...]).
"""

import argparse
import array
import json
import math
import struct
import sys

HEAD1 = 0xA3
HEAD2 = 0x95
FMT_TYPE = 128          # the FMT message describes itself with this id
FMT_LEN = 89            # 3 header + 1 type + 1 length + 4 name + 16 format + 64 labels

# format character -> struct code
FORMAT_CHARS = {
    "a": "32h",   # int16_t[32]
    "b": "b", "B": "B",
    "h": "h", "H": "H",
    "i": "i", "I": "I",
    "f": "f", "d": "d",
    "n": "4s", "N": "16s", "Z": "64s",
    "c": "h", "C": "H",       # int16_t * 100, uint16_t * 100
    "e": "i", "E": "I",       # int32_t * 100, uint32_t * 100
    "L": "i",                 # int32_t latitude/longitude, degrees * 1e7
    "M": "B",                 # uint8_t flight mode
    "q": "q", "Q": "Q",
}
SCALE = {"c": 0.01, "C": 0.01, "e": 0.01, "E": 0.01, "L": 1e-7}
STRING_CHARS = "nNZ"
INT_CHARS = "bBhHiIMqQ"
FLOAT_CHARS = "fd"

# documented multiplier ids (used when a log carries FMTU but no MULT records)
DEFAULT_MULTS = {"-": 0.0, "?": 1.0, "2": 1e2, "1": 1e1, "0": 1e0, "A": 1e-1,
                 "B": 1e-2, "C": 1e-3, "D": 1e-4, "E": 1e-5, "F": 1e-6,
                 "G": 1e-7, "I": 1e-9, "!": 3.6, "/": 3600.0}
# documented unit ids (used when a log carries FMTU but no UNIT records)
DEFAULT_UNITS = {"-": "", "?": "UNKNOWN", "A": "A", "a": "Ah", "d": "deg",
                 "b": "B", "B": "B/s", "k": "deg/s", "D": "deglatitude",
                 "e": "deg/s/s", "E": "rad/s", "G": "Gauss", "h": "degheading",
                 "i": "A.s", "J": "W.s", "l": "l", "L": "rad/s/s", "m": "m",
                 "n": "m/s", "N": "N", "o": "m/s/s", "O": "degC", "%": "%",
                 "S": "satellites", "s": "s", "q": "rpm", "r": "rad",
                 "U": "deglongitude", "u": "ppm", "v": "V", "P": "Pa",
                 "w": "Ohm", "W": "W", "X": "W.h", "y": "l/s", "Y": "us",
                 "z": "Hz", "#": "instance"}
INSTANCE_UNIT = "#"     # unit id of an instance column in FMTU
INSTANCE_LABELS = ("I", "Instance")   # used only when no FMTU describes the type


def _cstr(raw):
    n = raw.find(b"\0")
    if n >= 0:
        raw = raw[:n]
    return raw.decode("latin-1")


def _clean(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


class Fmt(object):
    def __init__(self, type_id, length, name, fmt, labels):
        self.type_id = type_id
        self.length = length
        self.name = name
        self.fmt = fmt
        self.labels = labels
        self.units = None
        self.mults = None
        self.struct = None
        self.error = None
        try:
            code = "<" + "".join(FORMAT_CHARS[c] for c in fmt)
            st = struct.Struct(code)
            if st.size + 3 != length:
                self.error = "format %r is %d bytes, FMT length says %d" % (
                    fmt, st.size + 3, length)
            self.struct = st
        except KeyError as e:
            self.error = "unknown format character %s" % e
        if len(labels) != len(fmt):
            self.error = (self.error or "") + " labels/format count differ"

    def decode(self, buf, off, raw=False):
        vals = self.struct.unpack_from(buf, off)
        out = {}
        vi = 0
        for c, lab in zip(self.fmt, self.labels):
            if c == "a":
                out[lab] = list(vals[vi:vi + 32])
                vi += 32
                continue
            v = vals[vi]
            vi += 1
            if c in STRING_CHARS:
                v = _cstr(v)
            elif not raw and c in SCALE:
                v = v * SCALE[c]
            out[lab] = _clean(v)
        return out

    def instance_label(self):
        if self.units is not None:
            for lab, u in zip(self.labels, self.units):
                if u == INSTANCE_UNIT:
                    return lab
            return None
        for lab in INSTANCE_LABELS:
            if lab in self.labels:
                return lab
        return None


class DataFlash(object):
    def __init__(self, data):
        self.data = data
        self.fmts = {}          # type id -> Fmt
        self.unit_ids = {}      # char -> unit string
        self.mult_ids = {}      # char -> multiplier
        self.fmtu = {}          # type id -> (units, mults)
        self.records = 0
        self.skipped_bytes = 0
        self.resyncs = 0
        self.unknown_ids = {}
        self.undecodable = {}
        self.truncated_tail = 0
        self.text = not (len(data) >= 2 and data[0] == HEAD1 and data[1] == HEAD2)

    # -------------------------------------------------------------- binary
    def _walk_binary(self, on_record, raw):
        d = self.data
        n = len(d)
        pos = 0
        skipping = False
        while pos + 3 <= n:
            if d[pos] != HEAD1 or d[pos + 1] != HEAD2:
                if not skipping:
                    self.resyncs += 1
                    skipping = True
                nxt = d.find(bytes([HEAD1, HEAD2]), pos + 1)
                if nxt < 0:
                    self.skipped_bytes += n - pos
                    pos = n
                    break
                self.skipped_bytes += nxt - pos
                pos = nxt
                continue
            mid = d[pos + 2]
            if mid == FMT_TYPE:
                if pos + FMT_LEN > n:
                    self.truncated_tail += 1
                    break
                body = pos + 3
                tid, length = d[body], d[body + 1]
                name = _cstr(d[body + 2:body + 6])
                fmt = _cstr(d[body + 6:body + 22])
                labels = _cstr(d[body + 22:body + 86])
                labels = labels.split(",") if labels else []
                f = Fmt(tid, length, name, fmt, labels)
                if tid in self.fmtu:
                    f.units, f.mults = self.fmtu[tid]
                self.fmts[tid] = f
                self.records += 1
                skipping = False
                if on_record is not None:
                    on_record(self.fmts.get(FMT_TYPE) or f,
                              {"Type": tid, "Length": length, "Name": name,
                               "Format": fmt, "Columns": ",".join(labels)})
                pos += FMT_LEN
                continue
            f = self.fmts.get(mid)
            if f is None:
                # not a known record: treat as noise and look for the next header
                self.unknown_ids[mid] = self.unknown_ids.get(mid, 0) + 1
                if not skipping:
                    self.resyncs += 1
                    skipping = True
                self.skipped_bytes += 1
                pos += 1
                continue
            if pos + f.length > n:
                self.truncated_tail += 1
                break
            skipping = False
            self.records += 1
            if f.struct is None or f.struct.size + 3 != f.length:
                self.undecodable[f.name] = self.undecodable.get(f.name, 0) + 1
                pos += f.length
                continue
            rec = f.decode(d, pos + 3, raw)
            self._meta(f, rec, raw)
            if on_record is not None:
                on_record(f, rec)
            pos += f.length
        if pos < n and pos + 3 > n:
            self.truncated_tail += 1

    def _meta(self, f, rec, raw):
        if f.name == "UNIT":
            i = rec.get("Id")
            if isinstance(i, int):
                self.unit_ids[chr(i & 0xFF)] = rec.get("Label")
        elif f.name == "MULT":
            i = rec.get("Id")
            if isinstance(i, int):
                self.mult_ids[chr(i & 0xFF)] = rec.get("Mult")
        elif f.name == "FMTU":
            tid = rec.get("FmtType")
            u, m = rec.get("UnitIds", ""), rec.get("MultIds", "")
            self.fmtu[tid] = (u, m)
            tf = self.fmts.get(tid)
            if tf is not None:
                tf.units, tf.mults = u, m

    # ---------------------------------------------------------------- text
    def _walk_text(self, on_record, raw):
        for line in self.data.decode("latin-1").splitlines():
            raw_parts = line.split(",")
            parts = [p.strip() for p in raw_parts]
            if len(parts) < 2 or not parts[0]:
                continue
            name = parts[0]
            if name == "FMT":
                if len(parts) < 5:
                    continue
                try:
                    tid, length = int(parts[1]), int(parts[2])
                except ValueError:
                    continue
                f = Fmt(tid, length, parts[3], parts[4], [p for p in parts[5:] if p])
                f.error = None
                if tid in self.fmtu:
                    f.units, f.mults = self.fmtu[tid]
                self.fmts[tid] = f
                self.records += 1
                if on_record is not None:
                    on_record(self.fmts.get(FMT_TYPE) or f,
                              {"Type": tid, "Length": length, "Name": parts[3],
                               "Format": parts[4], "Columns": ",".join(parts[5:])})
                continue
            f = self._by_name(name)
            if f is None:
                self.unknown_ids[name] = self.unknown_ids.get(name, 0) + 1
                continue
            vals = parts[1:]
            if len(vals) > len(f.fmt):
                # a string field containing commas: glue the surplus back
                k = next((i for i, c in enumerate(f.fmt) if c in STRING_CHARS), None)
                if k is None:
                    vals = vals[:len(f.fmt)]
                else:
                    extra = len(vals) - len(f.fmt)
                    glued = ",".join(raw_parts[1 + k:1 + k + extra + 1]).strip()
                    vals = vals[:k] + [glued] + vals[k + extra + 1:]
            rec = {}
            for c, lab, v in zip(f.fmt, f.labels, vals):
                rec[lab] = self._text_value(c, v)
            self.records += 1
            self._meta(f, rec, raw)
            if on_record is not None:
                on_record(f, rec)

    def _by_name(self, name):
        for f in self.fmts.values():
            if f.name == name:
                return f
        return None

    @staticmethod
    def _text_value(c, v):
        if c in STRING_CHARS:
            return v
        try:
            if c in INT_CHARS:
                return int(v)
            if c in SCALE:
                # text logs print these already scaled
                return float(v)
            if c in FLOAT_CHARS:
                return _clean(float(v))
        except ValueError:
            pass
        try:
            return _clean(float(v))
        except ValueError:
            return v

    def walk(self, on_record=None, raw=False):
        if self.text:
            self._walk_text(on_record, raw)
        else:
            self._walk_binary(on_record, raw)


def _fmt_meta(df, f):
    m = {"type": f.type_id, "length": f.length, "format": f.fmt, "labels": f.labels}
    if f.units is not None:
        m["units"] = [df.unit_ids.get(u, DEFAULT_UNITS.get(u, u))
                      for u in f.units[:len(f.labels)]]
        m["unit_ids"] = f.units
    if f.mults is not None:
        mults = []
        for c in f.mults[:len(f.labels)]:
            if c in df.mult_ids:
                mults.append(_clean(df.mult_ids[c]))
            else:
                mults.append(DEFAULT_MULTS.get(c))
        m["multipliers"] = mults
        m["multiplier_ids"] = f.mults
    if f.error:
        m["error"] = f.error
    return m


def _time_label(labels):
    for lab in ("TimeUS", "TimeMS"):
        if lab in labels:
            return lab
    return None


class Stat(object):
    __slots__ = ("count", "first", "last", "t0", "t1", "nonmono", "dup")

    def __init__(self):
        self.count = 0
        self.first = None
        self.last = None
        self.t0 = None
        self.t1 = None
        self.nonmono = 0
        self.dup = 0

    def add(self, rec, tl):
        self.count += 1
        if self.first is None:
            self.first = rec
        self.last = rec
        if tl is not None:
            t = rec.get(tl)
            if isinstance(t, (int, float)):
                if self.t0 is None:
                    self.t0 = t
                elif t < self.t1:
                    self.nonmono += 1
                elif t == self.t1:
                    self.dup += 1
                self.t1 = t

    def json(self, tl):
        j = {"count": self.count, "first": self.first, "last": self.last}
        if tl is not None and self.t0 is not None:
            per_s = 1e6 if tl == "TimeUS" else 1e3
            span = self.t1 - self.t0
            j["time_field"] = tl
            j["first_time"] = self.t0
            j["last_time"] = self.t1
            j["span_s"] = span / per_s
            j["rate_hz"] = ((self.count - 1) * per_s / span) if span > 0 else None
            j["time_non_monotonic"] = self.nonmono
            j["time_duplicates"] = self.dup
        return j


def summary(df, raw):
    # first pass: format, unit and multiplier metadata (FMTU may come late)
    df.walk(None, raw)
    meta_fmts = dict(df.fmts)
    inst_of = {}
    for tid, f in meta_fmts.items():
        inst_of[f.name] = f.instance_label()
    # second pass: statistics
    df2 = DataFlash(df.data)
    stats = {}
    order = []

    def on_record(f, rec):
        key = f.name
        if key not in stats:
            stats[key] = {"all": Stat(), "inst": {}, "fmt": f}
            order.append(key)
        s = stats[key]
        tl = _time_label(f.labels)
        s["all"].add(rec, tl)
        il = inst_of.get(f.name)
        if il is not None and il in rec:
            s["inst"].setdefault(rec[il], Stat()).add(rec, tl)

    df2.walk(on_record, raw)
    out = {
        "format": "text" if df2.text else "binary",
        "records": df2.records,
        "skipped_bytes": df2.skipped_bytes,
        "resyncs": df2.resyncs,
        "unknown_ids": {str(k): v for k, v in df2.unknown_ids.items()},
        "undecodable": df2.undecodable,
        "truncated_tail": df2.truncated_tail,
        "scaling": "raw" if raw else "format-characters",
        "messages": {},
    }
    for key in order:
        s = stats[key]
        f = meta_fmts.get(s["fmt"].type_id, s["fmt"])
        tl = _time_label(f.labels)
        m = _fmt_meta(df, f)
        m.update(s["all"].json(tl))
        il = inst_of.get(key)
        if il is not None:
            m["instance_field"] = il
            m["instances"] = {str(k): v.json(tl) for k, v in sorted(
                s["inst"].items(), key=lambda kv: (str(type(kv[0])), kv[0]))}
        out["messages"][key] = m
    # formats defined but never written
    written = set(order)
    out["formats_without_records"] = sorted(
        f.name for f in meta_fmts.values() if f.name not in written)
    out["format_errors"] = {f.name: f.error for f in meta_fmts.values() if f.error}
    return out


def _text_value(c, v):
    if c == "a":
        return str(array.array("h", v))
    if c in STRING_CHARS:
        return v
    if v is None:
        return "nan"        # _clean() made NaN and +/-inf null
    if c == "f":
        return "%.9g" % v
    if c in FLOAT_CHARS or c in SCALE:
        return repr(float(v))
    return str(int(v))


def to_text(df, out):
    """Writes the binary log `df` in the text form (see the module's docstring)."""
    if df.text:
        raise ValueError("already a text log")

    def on_record(f, rec):
        if f.name == "FMT":
            fields = [str(rec["Type"]), str(rec["Length"]), rec["Name"], rec["Format"],
                      rec["Columns"]]
        else:
            fields = [_text_value(c, rec[lab]) for c, lab in zip(f.fmt, f.labels)]
        out.write(", ".join([f.name] + fields) + "\n")

    df.walk(on_record, False)


def main(argv=None):
    ap = argparse.ArgumentParser(description="Reference ArduPilot DataFlash reader (test peer).")
    ap.add_argument("file")
    ap.add_argument("--message", help="print every record of this message type as JSON lines")
    ap.add_argument("--instance", default=None,
                    help="only records whose instance field equals this value")
    ap.add_argument("--raw", action="store_true",
                    help="no scaling of c/C/e/E/L fields")
    ap.add_argument("--indent", type=int, default=None, help="indent summary JSON")
    ap.add_argument("--to-text", metavar="OUT", default=None,
                    help="write the binary log in the text form to OUT")
    args = ap.parse_args(argv)

    with open(args.file, "rb") as fh:
        data = fh.read()
    df = DataFlash(data)
    if args.to_text is not None:
        with open(args.to_text, "w", encoding="latin-1", newline="\n") as out:
            to_text(df, out)
        return 0
    if args.message is None:
        json.dump(summary(df, args.raw), sys.stdout, indent=args.indent, allow_nan=False)
        sys.stdout.write("\n")
        return 0

    inst_label = None
    inst_value = None
    if args.instance is not None:
        df.walk(None, args.raw)     # metadata pass for the instance column
        f = df._by_name(args.message)
        if f is None:
            sys.stderr.write("dataflash_reference: no message %r\n" % args.message)
            return 2
        inst_label = f.instance_label()
        if inst_label is None:
            sys.stderr.write("dataflash_reference: %s has no instance field\n" % args.message)
            return 2
        try:
            inst_value = int(args.instance)
        except ValueError:
            inst_value = args.instance
        df = DataFlash(data)
    w = sys.stdout.write
    seen = [0]

    def on_record(f, rec):
        if f.name != args.message:
            return
        if inst_label is not None and rec.get(inst_label) != inst_value:
            return
        w(json.dumps(rec, allow_nan=False) + "\n")
        seen[0] += 1

    df.walk(on_record, args.raw)
    if not seen[0]:
        sys.stderr.write("dataflash_reference: no records of %s\n" % args.message)
        return 1
    return 0


if __name__ == "__main__":
    try:
        rc = main()
        sys.stdout.flush()
    except BrokenPipeError:
        # the consumer stopped reading (e.g. piped into head)
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        rc = 0
    sys.exit(rc)
