#!/usr/bin/env node
// Test-data generator: writes a ROS 2 bag as MCAP with implementations independent of imucal's:
// @mcap/core (the MCAP writer of the format's authors), @foxglove/rosmsg and
// @foxglove/rosmsg2-serialization (CDR), @foxglove/wasm-zstd and lz4js (chunk compression).
//
//   node mcap_vectors.js SAMPLES_CSV OUT.mcap [options]
//
//   --compression zstd|lz4|none   chunk compression                               [zstd]
//   --imu-topics A[,B...]         sensor_msgs/msg/Imu topics; each row goes to the first, the
//                                 others carry the same rows, the gyro 2 % larger  [/imu/data]
//   --mag-topic T                 sensor_msgs/msg/MagneticField topic ("" for none)  [/imu/mag]
//   --chunk-size N                bytes per chunk before compression              [262144]
//   --no-chunks                   messages outside chunks
//   --rows N                      only the first N rows of the CSV
//
// The sample CSV (imucal sim) has time_s, gyro xyz [rad/s], accel xyz [m/s^2], mag xyz [uT]. The
// header stamps are 1,700,000,000 s plus the row's time; the log times are 3 ms later, so a test
// can tell which one a reader used. A /chatter topic of std_msgs/msg/String sits between them.
// Exit code 77 when the npm packages are not installed (the calling test then skips).
'use strict';
const fs = require('fs');

let McapWriter, parse, MessageWriter, zstd, lz4;
try {
  ({ McapWriter } = require('@mcap/core'));
  ({ parse } = require('@foxglove/rosmsg'));
  ({ MessageWriter } = require('@foxglove/rosmsg2-serialization'));
  zstd = require('@foxglove/wasm-zstd');
  lz4 = require('lz4js');
} catch (e) {
  console.error('the npm packages of tests/package.json are not installed: ' + e.message);
  process.exit(77);
}

// ros2msg schema text: the message, then each type it uses after a separator line.
const SEPARATOR = '================================================================================\n';
const HEADER_TYPES = `MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
${SEPARATOR}MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
`;
const VECTOR3 = `MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
`;
const IMU_DEFINITION = `std_msgs/Header header
geometry_msgs/Quaternion orientation
float64[9] orientation_covariance
geometry_msgs/Vector3 angular_velocity
float64[9] angular_velocity_covariance
geometry_msgs/Vector3 linear_acceleration
float64[9] linear_acceleration_covariance
${SEPARATOR}${HEADER_TYPES}${SEPARATOR}MSG: geometry_msgs/Quaternion
float64 x
float64 y
float64 z
float64 w
${SEPARATOR}${VECTOR3}`;
const MAG_DEFINITION = `std_msgs/Header header
geometry_msgs/Vector3 magnetic_field
float64[9] magnetic_field_covariance
${SEPARATOR}${HEADER_TYPES}${SEPARATOR}${VECTOR3}`;
const STRING_DEFINITION = 'string data\n';

function parseArgs(argv) {
  const o = { csv: null, out: null, compression: 'zstd', imuTopics: ['/imu/data'], magTopic: '/imu/mag',
    chunkSize: 262144, chunks: true, rows: Infinity };
  const positional = [];
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    const next = () => argv[++i];
    if (a === '--compression') o.compression = next();
    else if (a === '--imu-topics') o.imuTopics = next().split(',');
    else if (a === '--mag-topic') o.magTopic = next();
    else if (a === '--chunk-size') o.chunkSize = Number(next());
    else if (a === '--no-chunks') o.chunks = false;
    else if (a === '--rows') o.rows = Number(next());
    else if (a.startsWith('--')) { console.error('unknown argument ' + a); process.exit(2); }
    else positional.push(a);
  }
  [o.csv, o.out] = positional;
  if (!o.csv || !o.out) { console.error('usage: mcap_vectors.js SAMPLES_CSV OUT.mcap [options]'); process.exit(2); }
  return o;
}

class FileWritable {
  constructor(path) { this.fd = fs.openSync(path, 'w'); this.offset = 0n; }
  async write(buffer) { fs.writeSync(this.fd, buffer); this.offset += BigInt(buffer.byteLength); }
  position() { return this.offset; }
  close() { fs.closeSync(this.fd); }
}

function stamp(ns) {
  return { sec: Number(ns / 1000000000n), nanosec: Number(ns % 1000000000n) };
}

async function main() {
  const o = parseArgs(process.argv.slice(2));
  await zstd.isLoaded;
  const rows = fs.readFileSync(o.csv, 'utf8').trim().split('\n').slice(1).slice(0, o.rows)
    .map((line) => line.split(',').map(Number));
  const compressChunk = o.compression === 'zstd'
    ? (data) => ({ compression: 'zstd', compressedData: zstd.compress(data, 3) })
    : o.compression === 'lz4'
      ? (data) => ({ compression: 'lz4', compressedData: lz4.compress(data) })
      : undefined;
  const file = new FileWritable(o.out);
  const writer = new McapWriter({ writable: file, useChunks: o.chunks, chunkSize: o.chunkSize, compressChunk });
  await writer.start({ profile: 'ros2', library: 'imucal test peer (@mcap/core)' });
  const enc = new TextEncoder();
  const imuSchema = await writer.registerSchema({ name: 'sensor_msgs/msg/Imu', encoding: 'ros2msg', data: enc.encode(IMU_DEFINITION) });
  const magSchema = await writer.registerSchema({ name: 'sensor_msgs/msg/MagneticField', encoding: 'ros2msg', data: enc.encode(MAG_DEFINITION) });
  const stringSchema = await writer.registerSchema({ name: 'std_msgs/msg/String', encoding: 'ros2msg', data: enc.encode(STRING_DEFINITION) });
  const imuChannels = [];
  for (const topic of o.imuTopics)
    imuChannels.push(await writer.registerChannel({ topic, messageEncoding: 'cdr', schemaId: imuSchema, metadata: new Map() }));
  const magChannel = o.magTopic
    ? await writer.registerChannel({ topic: o.magTopic, messageEncoding: 'cdr', schemaId: magSchema, metadata: new Map() })
    : null;
  const chatter = await writer.registerChannel({ topic: '/chatter', messageEncoding: 'cdr', schemaId: stringSchema, metadata: new Map() });
  const imuWriter = new MessageWriter(parse(IMU_DEFINITION, { ros2: true }));
  const magWriter = new MessageWriter(parse(MAG_DEFINITION, { ros2: true }));
  const stringWriter = new MessageWriter(parse(STRING_DEFINITION, { ros2: true }));
  const zeros = new Array(9).fill(0);
  let sequence = 0;
  for (let r = 0; r < rows.length; ++r) {
    const [t, gx, gy, gz, ax, ay, az, mx, my, mz] = rows[r];
    const stampNs = 1700000000000000000n + BigInt(Math.round(t * 1e9));
    const logTime = stampNs + 3000000n;
    for (let k = 0; k < imuChannels.length; ++k) {
      const gain = k === 0 ? 1 : 1.02;
      const data = imuWriter.writeMessage({
        header: { stamp: stamp(stampNs), frame_id: 'imu_link' },
        orientation: { x: 0, y: 0, z: 0, w: 1 },
        orientation_covariance: [-1, 0, 0, 0, 0, 0, 0, 0, 0],
        angular_velocity: { x: gx * gain, y: gy * gain, z: gz * gain },
        angular_velocity_covariance: zeros,
        linear_acceleration: { x: ax, y: ay, z: az },
        linear_acceleration_covariance: zeros,
      });
      await writer.addMessage({ channelId: imuChannels[k], sequence: sequence++, logTime, publishTime: logTime, data });
    }
    if (magChannel !== null) {
      const data = magWriter.writeMessage({
        header: { stamp: stamp(stampNs), frame_id: 'imu_link' },
        magnetic_field: { x: mx * 1e-6, y: my * 1e-6, z: mz * 1e-6 },  // uT -> T
        magnetic_field_covariance: zeros,
      });
      await writer.addMessage({ channelId: magChannel, sequence: sequence++, logTime, publishTime: logTime, data });
    }
    if (r % 100 === 0) {
      const data = stringWriter.writeMessage({ data: 'row ' + r });
      await writer.addMessage({ channelId: chatter, sequence: sequence++, logTime, publishTime: logTime, data });
    }
  }
  await writer.end();
  file.close();
}

main().catch((e) => { console.error(e); process.exit(1); });
