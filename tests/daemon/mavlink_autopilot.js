#!/usr/bin/env node
// A MAVLink autopilot for the tests, written with node-mavlink (npm packages node-mavlink and
// mavlink-mappings), an implementation independent of imucald's. It talks over a pseudo-
// terminal master it inherits, and streams an IMU message only after it was
// asked to, as PX4 and ArduPilot do for messages outside their default streams.
//
//   node mavlink_autopilot.js --fd N --samples CSV [options]
//
//   --fd N                  the pty master it talks over                        [3]
//   --samples CSV           the sample CSV (imucal sim) whose rows it streams, at 200 Hz
//   --autopilot px4|ardupilot   HEARTBEAT.autopilot (12 or 3)                  [px4]
//   --sysid N --compid N    its MAVLink address                                 [1, 1]
//   --supports IDS          messages SET_MESSAGE_INTERVAL may start, comma-separated [105]
//   --answer accept|deny|unsupported|silent|garbage
//                           how it answers SET_MESSAGE_INTERVAL: ACCEPTED for the supported
//                           messages (DENIED for others), always DENIED, always UNSUPPORTED,
//                           never, or with random bytes instead of a COMMAND_ACK   [accept]
//   --data-stream           REQUEST_DATA_STREAM (RAW_SENSORS or ALL) starts RAW_IMU
//   --default-scaled-imu-hz F   SCALED_IMU sent from the start at F Hz, as a default stream
//   --speed F               device time runs F times faster than the wall clock     [1]
//   --mavlink 1|2           the version it sends                                  [2]
//   --params FILE           its calibration parameters, from a QGroundControl .params or a
//                           Mission Planner .param file, over its defaults (offsets 0, scales 1,
//                           no rotation); the samples it streams are the CSV's rows corrected
//                           with them, as PX4 and ArduPilot correct their sensors
//   --refuse-set NAMES      PARAM_SET of these parameters keeps the old value (comma-separated)
//   --print-params          print {"event":"params","values":{...}} after --params and exit
//
// Parameters: PARAM_REQUEST_READ by name (or index) answers PARAM_VALUE; a name it does not
// have gets no answer, as PX4 and ArduPilot do. PARAM_SET answers PARAM_VALUE with the value
// kept, and prints {"event":"param_set","id":..,"value":..,"kept":..}.
//
// stdout: one JSON object per line: {"event":"ready"}, {"event":"command",...} for each
// COMMAND_LONG, {"event":"request_data_stream",...}, {"event":"streaming","msgid":N,
// "interval_us":N,"wall_ms":N} when a stream starts, {"event":"end","sent":N} when the samples
// are all sent, and on SIGTERM {"event":"summary",...} with every message id received, the
// frames that failed their checksum, the bytes that were no frame and the parameters as they
// end. Exit code 77 when
// node-mavlink is not installed.
'use strict';
const fs = require('fs');

let mav;
try {
  mav = require('node-mavlink');
} catch (e) {
  console.error('node-mavlink is not installed (npm install node-mavlink)');
  process.exit(77);
}
const { common, minimal, MavLinkProtocolV1, MavLinkProtocolV2, MavLinkPacketSplitter, MavLinkPacketParser } = mav;

function parseArgs(argv) {
  const o = {
    fd: 3, samples: null, autopilot: 'px4', sysid: 1, compid: 1, supports: [105], answer: 'accept',
    dataStream: false, defaultScaledHz: 0, speed: 1, mavlink: 2, params: null, refuseSet: [], printParams: false,
  };
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    const next = () => argv[++i];
    if (a === '--fd') o.fd = Number(next());
    else if (a === '--samples') o.samples = next();
    else if (a === '--autopilot') o.autopilot = next();
    else if (a === '--sysid') o.sysid = Number(next());
    else if (a === '--compid') o.compid = Number(next());
    else if (a === '--supports') o.supports = next().split(',').map(Number);
    else if (a === '--answer') o.answer = next();
    else if (a === '--data-stream') o.dataStream = true;
    else if (a === '--default-scaled-imu-hz') o.defaultScaledHz = Number(next());
    else if (a === '--speed') o.speed = Number(next());
    else if (a === '--mavlink') o.mavlink = Number(next());
    else if (a === '--params') o.params = next();
    else if (a === '--refuse-set') o.refuseSet = next().split(',');
    else if (a === '--print-params') o.printParams = true;
    else { console.error('unknown argument ' + a); process.exit(2); }
  }
  if (!o.samples && !o.printParams) { console.error('--samples is required'); process.exit(2); }
  return o;
}

const opts = parseArgs(process.argv.slice(2));
const event = (e) => process.stdout.write(JSON.stringify(e) + '\n');

// ---- calibration parameters, after PX4's sensor_calibration and ArduPilot's AP_InertialSensor
// and AP_Compass: names, defaults, and the correction of the raw readings they make.
const px4 = opts.autopilot !== 'ardupilot';
const AXES = ['X', 'Y', 'Z'];
const names = px4 ? {
  gyroOff: AXES.map((a) => `CAL_GYRO0_${a}OFF`), accOff: AXES.map((a) => `CAL_ACC0_${a}OFF`),
  accScale: AXES.map((a) => `CAL_ACC0_${a}SCALE`), magOff: AXES.map((a) => `CAL_MAG0_${a}OFF`),
  magDiag: AXES.map((a) => `CAL_MAG0_${a}SCALE`), magOdi: AXES.map((a) => `CAL_MAG0_${a}ODIAG`),
  zero: ['SENS_BOARD_ROT', 'SENS_BOARD_X_OFF', 'SENS_BOARD_Y_OFF', 'SENS_BOARD_Z_OFF'],
} : {
  gyroOff: AXES.map((a) => `INS_GYROFFS_${a}`), accOff: AXES.map((a) => `INS_ACCOFFS_${a}`),
  accScale: AXES.map((a) => `INS_ACCSCAL_${a}`), magOff: AXES.map((a) => `COMPASS_OFS_${a}`),
  magDiag: AXES.map((a) => `COMPASS_DIA_${a}`), magOdi: AXES.map((a) => `COMPASS_ODI_${a}`),
  zero: ['AHRS_ORIENTATION'],
};
const params = new Map();
for (const n of [...names.gyroOff, ...names.accOff, ...names.magOff, ...names.magOdi, ...names.zero]) params.set(n, 0);
for (const n of [...names.accScale, ...names.magDiag]) params.set(n, 1);
if (px4) for (const n of ['CAL_GYRO0_ROT', 'CAL_ACC0_ROT', 'CAL_MAG0_ROT']) params.set(n, -1);  // internal
else {
  params.set('INS_GYRO_CAL', 1);
  params.set('COMPASS_SCALE', 0);  // 0: no scale factor
}

// QGroundControl: 5 tab-separated fields (vehicle, component, name, value, type); Mission
// Planner: NAME,VALUE. '#' lines are comments.
function loadParams(path) {
  for (const raw of fs.readFileSync(path, 'utf8').split(/\r?\n/)) {
    const line = raw.trim();
    if (line === '' || line.startsWith('#')) continue;
    const tabs = raw.split('\t');
    const [name, value] = tabs.length === 5 ? [tabs[2], tabs[3]] : line.split(/[ ,\t]+/);
    if (!name || value === undefined || !Number.isFinite(Number(value))) {
      console.error(`${path}: not a parameter line: ${raw}`);
      process.exit(2);
    }
    params.set(name, Math.fround(Number(value)));
  }
}
if (opts.params) loadParams(opts.params);
if (opts.printParams) {
  process.stdout.write(JSON.stringify({ event: 'params', values: Object.fromEntries(params) }) + '\n');
  process.exit(0);
}
const p3 = (list) => list.map((n) => params.get(n));
function symmetric(d, o) { return [[d[0], o[0], o[1]], [o[0], d[1], o[2]], [o[1], o[2], d[2]]]; }
function times(m, v) { return m.map((row) => row[0] * v[0] + row[1] * v[1] + row[2] * v[2]); }
// The row's raw readings (rad/s, m/s^2, uT) as the autopilot corrects them with its parameters.
function corrected(row) {
  const [t, gx, gy, gz, ax, ay, az, mx, my, mz] = row;
  const go = p3(names.gyroOff), ao = p3(names.accOff), as = p3(names.accScale);
  const gyro = [gx, gy, gz].map((v, i) => v - go[i]);
  const accel = [ax, ay, az].map((v, i) => (v - ao[i]) * as[i]);
  const M = symmetric(p3(names.magDiag), p3(names.magOdi)), mo = p3(names.magOff);
  // PX4: M·(r − o) in gauss; ArduPilot: M·(r + o) in mGauss. Back to uT for the message code.
  const mag = px4 ? times(M, [mx, my, mz].map((v, i) => v / 100 - mo[i])).map((v) => v * 100)
    : times(M, [mx, my, mz].map((v, i) => v * 10 + mo[i])).map((v) => v / 10);
  return [t, ...gyro, ...accel, ...mag];
}

// The sample CSV: time_s, gyro xyz [rad/s], accel xyz [m/s^2], mag xyz [uT].
const rows = fs.readFileSync(opts.samples, 'utf8').trim().split('\n').slice(1)
  .map((line) => line.split(',').map(Number));
const kBootOffsetUs = 30000000n;  // the autopilot booted 30 s before the recording starts

const proto = opts.mavlink === 1 ? new MavLinkProtocolV1(opts.sysid, opts.compid)
  : new MavLinkProtocolV2(opts.sysid, opts.compid);
let seq = 0;
const FD = opts.fd;
function send(msg) {
  const buf = proto.serialize(msg, seq);
  seq = (seq + 1) & 0xff;
  try {
    fs.writeSync(FD, buf);
  } catch (e) {
    if (e.code !== 'EAGAIN') throw e;
  }
}

function heartbeat() {
  const h = new minimal.Heartbeat();
  h.type = 2;  // MAV_TYPE_QUADROTOR
  h.autopilot = opts.autopilot === 'ardupilot' ? 3 : 12;
  h.baseMode = 81;
  h.customMode = 0;
  h.systemStatus = 3;  // MAV_STATE_STANDBY
  h.mavlinkVersion = 3;
  send(h);
}

// The device's IMU samples at 200 Hz: tick k is at device time kBootOffsetUs + 5000 k. The
// recorded motion (the CSV's rows) starts with the first stream that was asked for; before it,
// a default stream repeats the first row (the device at rest).
const kTickUs = 5000;
const streams = new Map();  // message id -> {ticks: period in ticks, next: next tick due}
const startWall = Date.now();
let tick = 0;            // the next tick to send
let motionStart = null;  // the tick of the first row
let sent = 0;
let ended = false;

function tickTimeUs(k) { return BigInt(k * kTickUs) + kBootOffsetUs; }

function imuMessage(msgid, k, row) {
  const [, gx, gy, gz, ax, ay, az, mx, my, mz] = row;
  const i16 = (v) => Math.max(-32768, Math.min(32767, Math.round(v)));
  if (msgid === 105) {
    const m = new common.HighresImu();
    m.timeUsec = tickTimeUs(k);
    [m.xacc, m.yacc, m.zacc] = [ax, ay, az];
    [m.xgyro, m.ygyro, m.zgyro] = [gx, gy, gz];
    [m.xmag, m.ymag, m.zmag] = [mx / 100, my / 100, mz / 100];  // uT -> gauss
    m.temperature = 25;
    m.fieldsUpdated = 0x11ff;  // accel, gyro, mag, temperature
    m.id = 0;
    return m;
  }
  const m = msgid === 27 ? new common.RawImu() : msgid === 26 ? new common.ScaledImu()
    : msgid === 116 ? new common.ScaledImu2() : new common.ScaledImu3();
  if (msgid === 27) { m.timeUsec = tickTimeUs(k); m.id = 0; }
  else m.timeBootMs = Number(tickTimeUs(k) / 1000n);
  // ArduPilot's RAW_IMU and every SCALED_IMU: mG, mrad/s, mgauss
  [m.xacc, m.yacc, m.zacc] = [ax, ay, az].map((v) => i16(v / 9.80665e-3));
  [m.xgyro, m.ygyro, m.zgyro] = [gx, gy, gz].map((v) => i16(v * 1e3));
  [m.xmag, m.ymag, m.zmag] = [mx, my, mz].map((v) => i16(v * 10));
  m.temperature = 2500;
  return m;
}

function startStream(msgid, intervalUs) {
  if (ended) return;
  if (motionStart === null) motionStart = tick;
  if (!streams.has(msgid) || streams.get(msgid).requested !== true)
    event({ event: 'streaming', msgid, interval_us: intervalUs, wall_ms: Date.now() - startWall });
  streams.set(msgid, { ticks: Math.max(1, Math.round(intervalUs / kTickUs)), next: tick, requested: true });
}
if (opts.defaultScaledHz > 0)
  streams.set(26, { ticks: Math.max(1, Math.round(1e6 / opts.defaultScaledHz / kTickUs)), next: 0, requested: false });

function pump() {
  const reached = Math.floor((Date.now() - startWall) * 1000 * opts.speed / kTickUs);
  for (; tick < reached && !ended; ++tick) {
    const r = motionStart === null ? 0 : tick - motionStart;
    if (r >= rows.length) {
      ended = true;
      streams.clear();
      event({ event: 'end', sent, wall_ms: Date.now() - startWall });
      break;
    }
    for (const [msgid, s] of streams) {
      if (tick < s.next) continue;
      send(imuMessage(msgid, tick, corrected(rows[r])));
      ++sent;
      s.next = tick + s.ticks;
    }
  }
  if (ended) tick = reached;
}

const received = {};
let badCrc = 0;
function ack(command, result, target) {
  const a = new common.CommandAck();
  a.command = command;
  a.result = result;
  a.targetSystem = target.sysid;
  a.targetComponent = target.compid;
  send(a);
}

function onPacket(packet) {
  const { msgid, sysid, compid } = packet.header;
  received[msgid] = (received[msgid] || 0) + 1;
  const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
  const clazz = REGISTRY[msgid];
  if (!clazz) return;
  const data = packet.protocol.data(packet.payload, clazz);
  const from = { sysid, compid };
  if (msgid === common.CommandLong.MSG_ID) {
    const mine = (data.targetSystem === opts.sysid || data.targetSystem === 0) &&
      (data.targetComponent === opts.compid || data.targetComponent === 0);
    event({ event: 'command', command: data.command, param1: data._param1, param2: data._param2,
      param7: data._param7, confirmation: data.confirmation, target: [data.targetSystem, data.targetComponent],
      from: [sysid, compid], mine, wall_ms: Date.now() - startWall });
    if (!mine || data.command !== 511) return;
    const msg = Math.round(data._param1);
    const interval = data._param2;
    if (opts.answer === 'silent') return;
    if (opts.answer === 'garbage') {
      const junk = Buffer.alloc(40);
      for (let k = 0; k < junk.length; ++k) junk[k] = Math.floor(Math.random() * 256);
      fs.writeSync(FD, junk);
      return;
    }
    if (opts.answer === 'deny') return ack(511, 2, from);
    if (opts.answer === 'unsupported') return ack(511, 3, from);
    if (!opts.supports.includes(msg) || !(interval > 0)) return ack(511, 2, from);
    startStream(msg, interval);
    return ack(511, 0, from);
  }
  if (msgid === common.ParamRequestRead.MSG_ID || msgid === common.ParamSet.MSG_ID) {
    if (data.targetSystem !== opts.sysid) return;
    const sorted = [...params.keys()].sort();
    const id = String(data.paramId).replace(/\0+$/, '');
    const name = msgid === common.ParamRequestRead.MSG_ID && data.paramIndex >= 0 ? sorted[data.paramIndex] : id;
    if (!params.has(name)) return;  // an unknown name gets no answer
    if (msgid === common.ParamSet.MSG_ID) {
      const kept = !opts.refuseSet.includes(name);
      if (kept) params.set(name, Math.fround(data.paramValue));
      event({ event: 'param_set', id: name, value: data.paramValue, kept });
    }
    const v = new common.ParamValue();
    v.paramId = name;
    v.paramValue = params.get(name);
    v.paramType = 9;  // MAV_PARAM_TYPE_REAL32
    v.paramCount = sorted.length;
    v.paramIndex = sorted.indexOf(name);
    return send(v);
  }
  if (msgid === common.RequestDataStream.MSG_ID) {
    event({ event: 'request_data_stream', stream: data.reqStreamId, rate_hz: data.reqMessageRate,
      start: data.startStop, target: [data.targetSystem, data.targetComponent], from: [sysid, compid] });
    if (!opts.dataStream || data.targetSystem !== opts.sysid) return;
    if ((data.reqStreamId === 1 || data.reqStreamId === 0) && data.startStop === 1 && data.reqMessageRate > 0)
      startStream(27, 1e6 / data.reqMessageRate);
  }
}

const input = fs.createReadStream(null, { fd: FD, autoClose: false, highWaterMark: 4096 });
const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => { ++badCrc; } });
let rawBytes = 0;
input.on('data', (chunk) => { rawBytes += chunk.length; });
input.on('error', () => {});  // EIO while no one has the slave open
input.pipe(splitter).pipe(new MavLinkPacketParser()).on('data', onPacket);

const heartbeatTimer = setInterval(heartbeat, 1000);
const pumpTimer = setInterval(pump, 5);
heartbeat();
event({ event: 'ready' });

function finish() {
  clearInterval(heartbeatTimer);
  clearInterval(pumpTimer);
  event({ event: 'summary', received, bad_crc: badCrc, bytes_received: rawBytes,
    valid_packets: splitter.validPackages, invalid_packets: splitter.invalidPackages,
    unknown_packets: splitter.unknownPackagesCount, params: Object.fromEntries(params) });
  process.exit(0);
}
process.on('SIGTERM', finish);
process.on('SIGINT', finish);
