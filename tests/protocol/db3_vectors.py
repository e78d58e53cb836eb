#!/usr/bin/python3
"""Test-data generator: a ROS 2 bag in rosbag2's sqlite3 storage (.db3), from a sample CSV.

The messages are serialised by the MCAP test peer (mcap_vectors.js: @foxglove/rosmsg2-serialization
for CDR, @mcap/core for the container), so neither the CDR nor the SQLite file comes from imucal:
this script reads that MCAP file (records outside chunks, after the MCAP specification) and writes
its channels and messages into the tables rosbag2_storage_sqlite3 creates, with Python's sqlite3
(the SQLite library itself).

  db3_vectors.py SAMPLES_CSV OUT [options]   (OUT.db3, or a bag directory with --split)

  --split N      a split bag: directory OUT with metadata.yaml and OUT_0.db3 .. OUT_{N-1}.db3,
                 the messages dealt out in time order
  --no-index     without rosbag2's timestamp_idx (bags of ROS 2 Foxy)
  --shuffle      rows stored out of time order (ids not in time order; with the index, a reader
                 that follows it still gets them in order)
  other options go to mcap_vectors.js (--imu-topics, --mag-topic, --rows)

A message's `timestamp` column is the MCAP log time (when recorded). Exit code 77 when node or
the npm packages are missing (the calling test skips).
"""
import os
import random
import sqlite3
import struct
import subprocess
import sys
import tempfile

MAGIC = b"\x89MCAP0\r\n"
OP_SCHEMA, OP_CHANNEL, OP_MESSAGE = 0x03, 0x04, 0x05


def read_string(buf, pos):
    (n,) = struct.unpack_from("<I", buf, pos)
    return buf[pos + 4:pos + 4 + n].decode(), pos + 4 + n


def mcap_records(data):
    """(schemas {id: name}, channels {id: (topic, schema_id, encoding)}, messages [(channel, log_time, data)])."""
    if not data.startswith(MAGIC):
        raise SystemExit("not an MCAP file")
    pos = len(MAGIC)
    schemas, channels, messages = {}, {}, []
    while pos + 9 <= len(data):
        op, length = struct.unpack_from("<BQ", data, pos)
        body = data[pos + 9:pos + 9 + length]
        pos += 9 + length
        if op == OP_SCHEMA:
            (sid,) = struct.unpack_from("<H", body, 0)
            name, _ = read_string(body, 2)
            schemas[sid] = name
        elif op == OP_CHANNEL:
            cid, sid = struct.unpack_from("<HH", body, 0)
            topic, p = read_string(body, 4)
            encoding, _ = read_string(body, p)
            channels[cid] = (topic, sid, encoding)
        elif op == OP_MESSAGE:
            cid, _seq, log_time, _publish = struct.unpack_from("<HIQQ", body, 0)
            messages.append((cid, log_time, bytes(body[22:])))
    return schemas, channels, messages


def write_db3(path, schemas, channels, messages, index):
    if os.path.exists(path):
        os.remove(path)
    db = sqlite3.connect(path)
    # the tables of rosbag2_storage_sqlite3 (sqlite_storage.cpp)
    db.execute("CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL)")
    db.execute("CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL, metadata TEXT NOT NULL)")
    db.execute("CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
               "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL)")
    db.execute("CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, "
               "timestamp INTEGER NOT NULL, data BLOB NOT NULL)")
    if index:
        db.execute("CREATE INDEX timestamp_idx ON messages (timestamp ASC)")
    db.execute("INSERT INTO schema VALUES (3, 'humble')")
    # topic ids as rosbag2 gives them (from 1), in another order than the MCAP channel ids
    topic_ids = {}
    for n, cid in enumerate(sorted(channels, reverse=True), start=1):
        topic, sid, encoding = channels[cid]
        topic_ids[cid] = n
        db.execute("INSERT INTO topics VALUES (?, ?, ?, ?, '')", (n, topic, schemas[sid], encoding))
    db.executemany("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)",
                   [(topic_ids[c], t, d) for c, t, d in messages])
    db.commit()
    db.close()


def main():
    args = sys.argv[1:]
    if len(args) < 2:
        raise SystemExit(__doc__)
    csv, out, rest = args[0], args[1], args[2:]
    split, index, shuffle, passthrough = 1, True, False, []
    i = 0
    while i < len(rest):
        if rest[i] == "--split":
            split = int(rest[i + 1])
            i += 2
        elif rest[i] == "--no-index":
            index, i = False, i + 1
        elif rest[i] == "--shuffle":
            shuffle, i = True, i + 1
        else:
            passthrough.append(rest[i])
            i += 1
    here = os.path.dirname(os.path.abspath(__file__))
    with tempfile.TemporaryDirectory() as tmp:
        mcap = os.path.join(tmp, "bag.mcap")
        run = subprocess.run(["node", os.path.join(here, "mcap_vectors.js"), csv, mcap, "--no-chunks"] + passthrough)
        if run.returncode != 0:
            sys.exit(77 if run.returncode == 77 else 1)
        with open(mcap, "rb") as f:
            schemas, channels, messages = mcap_records(f.read())
    if shuffle:
        random.Random(1).shuffle(messages)
    if split == 1:
        write_db3(out, schemas, channels, messages, index)
        return
    os.makedirs(out, exist_ok=True)
    name = os.path.basename(os.path.normpath(out))
    per_file = (len(messages) + split - 1) // split
    files = []
    for k in range(split):
        files.append("%s_%d.db3" % (name, k))
        write_db3(os.path.join(out, files[-1]), schemas, channels, messages[k * per_file:(k + 1) * per_file], index)
    with open(os.path.join(out, "metadata.yaml"), "w") as f:
        f.write("rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
                "  relative_file_paths:\n" + "".join("    - %s\n" % p for p in files))


if __name__ == "__main__":
    main()
