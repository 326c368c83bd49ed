// MAVLink round trip against an independent implementation (node-mavlink):
//   node fly_roundtrip.cjs CLI BUNDLE SOURCE CLIP_DIR
// starts `parallax-cli fly` sending to a UDP port of ours, decodes every datagram with node-mavlink
// (framing and CRC checked by its splitter), sends DISTANCE_SENSOR and VFR_HUD back, and checks:
// message ids, zero bad CRCs, OBSTACLE_DISTANCE layout and contents against fly's own JSON lines and the
// clip's ground truth, the heartbeat rate, and that fly used the range and speed we sent.
const dgram = require('dgram');
const fs = require('fs');
const path = require('path');
const { spawn } = require('child_process');
const { PassThrough } = require('stream');
const { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common } = require('node-mavlink');

const [cli, bundle, source, clipDir] = process.argv.slice(2);
// Sanitizer builds run several times slower: their presets set PARALLAX_TIME_SCALE; the release run holds 1 s.
const scale = Number(process.env.PARALLAX_TIME_SCALE || 1);
const stopLimitMs = 1000 * scale;
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const fail = (msg) => { console.error('FAIL: ' + msg); process.exitCode = 1; };

const socket = dgram.createSocket('udp4');
const wire = new PassThrough();
const splitter = new MavLinkPacketSplitter();
const packets = [];
wire.pipe(splitter).pipe(new MavLinkPacketParser()).on('data', (p) => packets.push({ at: Date.now(), packet: p }));
let peer = null;
socket.on('message', (msg, rinfo) => { peer = rinfo; wire.write(msg); });

socket.bind(0, '127.0.0.1', () => {
  const port = socket.address().port;
  const fly = spawn(cli, ['fly', '--bundle', bundle, '--source', source, '--mavlink', `udp:127.0.0.1:${port}`, '--json', '-', '--loop']);
  let stdout = '', stderr = '';
  fly.stdout.on('data', (d) => { stdout += d; });
  fly.stderr.on('data', (d) => { stderr += d; });
  // Our side of the link: an ultrasonic range of 1.5 m and a ground speed of 3.5 m/s, 10 Hz.
  const protocol = new MavLinkProtocolV2(1, 1);
  let seq = 0;
  const talk = setInterval(() => {
    if (!peer) return;
    const range = new common.DistanceSensor();
    range.timeBootMs = 1000; range.minDistance = 20; range.maxDistance = 700; range.currentDistance = 150;
    range.type = common.MavDistanceSensor.ULTRASOUND; range.id = 0; range.orientation = 0; range.covariance = 0;
    const hud = new common.VfrHud();
    hud.airspeed = 3.5; hud.groundspeed = 3.5; hud.heading = 0; hud.throttle = 40; hud.alt = 2; hud.climb = 0;
    for (const m of [range, hud]) socket.send(protocol.serialize(m, seq++ & 255), peer.port, peer.address);
  }, 100);
  const started = Date.now();
  setTimeout(() => {
    const stopAt = Date.now();
    fly.kill('SIGTERM');
    const killTimer = setTimeout(() => fail(`fly did not stop within ${stopLimitMs} ms of SIGTERM`), stopLimitMs);
    fly.on('exit', (code) => {
      clearTimeout(killTimer);
      clearInterval(talk);
      socket.close();
      if (Date.now() - stopAt > stopLimitMs) fail(`fly took ${Date.now() - stopAt} ms to stop`);
      if (code !== 0) fail(`fly exited with ${code}: ${stderr}`);
      check(stdout, started, stopAt);
    });
  }, 4500);
});

function check(stdout, started, stopAt) {
  if (splitter.invalidPackagesCount > 0) fail(`${splitter.invalidPackagesCount} frames with a bad CRC or framing`);
  const heartbeats = packets.filter((p) => p.packet.header.msgid === minimal.Heartbeat.MSG_ID);
  const obstacles = packets.filter((p) => p.packet.header.msgid === common.ObstacleDistance.MSG_ID);
  const others = packets.filter((p) => ![minimal.Heartbeat.MSG_ID, common.ObstacleDistance.MSG_ID].includes(p.packet.header.msgid));
  if (others.length) fail(`unexpected message ids ${[...new Set(others.map((p) => p.packet.header.msgid))]}`);
  if (obstacles.length < 10) fail(`only ${obstacles.length} OBSTACLE_DISTANCE messages`);
  // Heartbeat at 1 Hz over ~4.5 s: 4 or 5 (the first goes out at once).
  const seconds = (stopAt - started) / 1000;
  if (heartbeats.length < Math.floor(seconds) - 1 || heartbeats.length > Math.ceil(seconds) + 1)
    fail(`${heartbeats.length} heartbeats in ${seconds.toFixed(1)} s`);
  const hb = heartbeats.length ? heartbeats[0].packet.protocol.data(heartbeats[0].packet.payload, minimal.Heartbeat) : null;
  if (hb && (hb.type !== minimal.MavType.ONBOARD_CONTROLLER || heartbeats[0].packet.header.compid !== 196))
    fail(`heartbeat type ${hb.type} compid ${heartbeats[0].packet.header.compid}`);

  const lines = stdout.split('\n').filter((l) => l.startsWith('{')).map((l) => JSON.parse(l));
  const decoded = obstacles.map((p) => p.packet.protocol.data(p.packet.payload, common.ObstacleDistance));
  const n = Math.min(lines.length, decoded.length);
  if (n < 10) fail(`only ${n} frames to compare`);
  for (let k = 0; k < n; k++) {
    const m = decoded[k];
    if (m.increment !== 5 || Math.abs(m.incrementF - 5) > 1e-6 || m.angleOffset !== 0 || m.frame !== common.MavFrame.BODY_FRD)
      return fail(`layout: increment ${m.increment} increment_f ${m.incrementF} angle_offset ${m.angleOffset} frame ${m.frame}`);
    if (m.distances.length !== 72) return fail(`${m.distances.length} distances`);
    if (JSON.stringify(Array.from(m.distances)) !== JSON.stringify(lines[k].sectors_cm))
      return fail(`message ${k}: distances differ from fly's own sectors_cm`);
    if (m.maxDistance !== 2000) return fail(`max_distance ${m.maxDistance}`);
  }
  // Against the ground truth: the bin straight ahead holds the box ahead (between its bounding sphere's
  // front and its centre), behind the camera is unknown.
  const truth = fs.readFileSync(path.join(clipDir, 'ground_truth.jsonl'), 'utf8').trim().split('\n').map((l) => JSON.parse(l));
  let checked = 0;
  for (let k = 0; k < n; k++) {
    const frame = truth[lines[k].frame];
    const ahead = frame.obstacles.filter((o) => Math.abs(o.center_m[0]) < 0.5).sort((a, b) => a.center_m[2] - b.center_m[2])[0];
    if (!ahead || ahead.center_m[2] > 15) continue;
    const d = decoded[k].distances[0];
    // sectors.confirm_frames = 2: the first frame after a start (or the clip's loop back to frame 0) holds an
    // obstacle not confirmed yet, which reads "unknown", never free.
    if (k === 0 || lines[k - 1].frame !== lines[k].frame - 1) {
      if (d !== 65535) return fail(`frame ${lines[k].frame}: sector 0 = ${d} cm before confirmation (expected 65535, unknown)`);
      continue;
    }
    if (d < 100 * (ahead.center_m[2] - ahead.radius_m) || d > 100 * ahead.center_m[2])
      return fail(`frame ${lines[k].frame}: sector 0 = ${d} cm, box ahead at ${ahead.center_m[2].toFixed(2)} m (r ${ahead.radius_m.toFixed(2)})`);
    if (decoded[k].distances[36] !== 65535) return fail('sector 36 (behind) must be unknown');
    checked++;
  }
  if (checked < 10) fail(`only ${checked} frames checked against ground truth`);
  // The reverse direction: fly used our speed and our range reading.
  const late = lines.slice(Math.floor(lines.length / 2));
  if (!late.some((l) => Math.abs(l.speed_mps - 3.5) < 1e-6)) fail('VFR_HUD groundspeed 3.5 m/s never reached the threshold');
  if (!late.some((l) => (l.culling || []).some((c) => c.sensor === 'ultrasonic' && Math.abs(c.distance_m - 1.5) < 1e-6)))
    fail('DISTANCE_SENSOR 1.5 m never reached the culling filter');
  if (!process.exitCode) console.log(`ok: ${decoded.length} OBSTACLE_DISTANCE, ${heartbeats.length} HEARTBEAT, ${checked} frames against ground truth`);
}
