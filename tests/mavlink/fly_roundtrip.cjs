// MAVLink round trip against an independent implementation (node-mavlink, ardupilotmega dialect):
//   node fly_roundtrip.cjs CLI BUNDLE SOURCE CLIP_DIR CONFIRM HOLD
// starts `parallax-cli fly` sending to a UDP port of ours, decodes every datagram with node-mavlink
// (framing and CRC checked by its splitter), sends DISTANCE_SENSOR and VFR_HUD back, and checks:
// message ids, zero bad CRCs, OBSTACLE_DISTANCE layout and contents against fly's own JSON lines (the sector
// filter re-implemented here with the bundle's CONFIRM and HOLD) and the clip's ground truth,
// OBSTACLE_DISTANCE_3D fields, frame and points against the truth, the heartbeat rate, the pacing at the
// clip's 10 frames/s, and that fly used the range and speed we sent.
const dgram = require('dgram');
const fs = require('fs');
const path = require('path');
const { spawn } = require('child_process');
const { PassThrough } = require('stream');
const { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common, ardupilotmega } = require('node-mavlink');

const [cli, bundle, source, clipDir, confirmArg, holdArg] = process.argv.slice(2);
const confirmFrames = Number(confirmArg), holdFrames = Number(holdArg);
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
  const known = [minimal.Heartbeat.MSG_ID, common.ObstacleDistance.MSG_ID, ardupilotmega.ObstacleDistance3d.MSG_ID];
  const others = packets.filter((p) => !known.includes(p.packet.header.msgid));
  if (others.length) fail(`unexpected message ids ${[...new Set(others.map((p) => p.packet.header.msgid))]}`);
  if (obstacles.length < 10) fail(`only ${obstacles.length} OBSTACLE_DISTANCE messages`);
  // Heartbeat at 1 Hz over ~4.5 s: 4 or 5 (the first goes out at once).
  const seconds = (stopAt - started) / 1000;
  if (heartbeats.length < Math.floor(seconds) - 1 || heartbeats.length > Math.ceil(seconds) + 1)
    fail(`${heartbeats.length} heartbeats in ${seconds.toFixed(1)} s`);
  const hb = heartbeats.length ? heartbeats[0].packet.protocol.data(heartbeats[0].packet.payload, minimal.Heartbeat) : null;
  if (hb && (hb.type !== minimal.MavType.ONBOARD_CONTROLLER || heartbeats[0].packet.header.compid !== 196))
    fail(`heartbeat type ${hb.type} compid ${heartbeats[0].packet.header.compid}`);

  const all = stdout.split('\n').filter((l) => l.startsWith('{')).map((l) => JSON.parse(l));
  const lines = all.filter((l) => l.frame !== undefined);
  const summary = all.find((l) => l.summary);
  if (!summary) fail('no summary line');
  else if (summary.summary.frames !== lines.length || !(summary.summary.latency_ms.median > 0) ||
           !(summary.summary.latency_ms.p99 >= summary.summary.latency_ms.p95 && summary.summary.latency_ms.p95 >= summary.summary.latency_ms.median))
    fail(`summary ${JSON.stringify(summary)} for ${lines.length} frames`);
  const decoded = obstacles.map((p) => p.packet.protocol.data(p.packet.payload, common.ObstacleDistance));
  const n = Math.min(lines.length, decoded.length);
  if (n < 10) fail(`only ${n} frames to compare`);
  // Pacing: the clip is 10 frames/s; fly replays it at its frame times. Measured over the first pass (a loop
  // reopens the clip and starts its schedule again at once, which would count one frame interval short).
  let pass = 1;
  while (pass < n && lines[pass].frame > lines[pass - 1].frame) pass++;
  const span = (obstacles[pass - 1].at - obstacles[0].at) / 1000, rate = (pass - 1) / span;
  // (Sanitizer builds process slower than the clip's rate, and a replay that cannot keep up slips: only the upper bound.)
  if ((scale <= 1 && rate < 9.5) || rate > 10.5) fail(`${rate.toFixed(2)} OBSTACLE_DISTANCE per second; the clip has 10 frames/s`);
  // The sector filter, written again from its definition: per sector the CONFIRM-th nearest reading of the last
  // CONFIRM + HOLD frames, distances before unknown before free; a loop back to frame 0 starts it again.
  let window = [];
  for (let k = 0; k < n; k++) {
    if (k > 0 && (lines[k].frame <= lines[k - 1].frame || lines[k].time_s - lines[k - 1].time_s > 1)) window = [];
    const max = decoded[k].maxDistance;
    window.push(lines[k].sectors_cm);
    if (window.length > confirmFrames + holdFrames) window.shift();
    const rank = (cm) => (cm === 65535 ? 70000 : cm > max ? 70001 : cm);
    const expected = lines[k].sectors_cm.map((_, s) => {
      if (window.length < confirmFrames) return 65535;
      const r = window.map((w) => rank(w[s])).sort((a, b) => a - b)[confirmFrames - 1];
      return r === 70000 ? 65535 : r === 70001 ? max + 1 : r;
    });
    if (JSON.stringify(expected) !== JSON.stringify(lines[k].link.sectors_cm))
      return fail(`frame ${lines[k].frame}: sent sectors are not the filtered sectors (confirm ${confirmFrames}, hold ${holdFrames})`);
  }
  for (let k = 0; k < n; k++) {
    const m = decoded[k];
    if (m.increment !== 5 || Math.abs(m.incrementF - 5) > 1e-6 || m.angleOffset !== 0 || m.frame !== common.MavFrame.BODY_FRD)
      return fail(`layout: increment ${m.increment} increment_f ${m.incrementF} angle_offset ${m.angleOffset} frame ${m.frame}`);
    if (m.distances.length !== 72) return fail(`${m.distances.length} distances`);
    const sent = lines[k].link.sectors_cm.map((cm) => (cm === 65535 || cm > m.maxDistance ? cm : Math.max(cm, m.minDistance)));
    if (JSON.stringify(Array.from(m.distances)) !== JSON.stringify(sent))
      return fail(`message ${k}: distances differ from fly's own link.sectors_cm`);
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
    // sectors.confirm_frames = 2 and the sector confirmation: the first frame after a start (or the clip's loop
    // back to frame 0) holds an obstacle not confirmed yet, which reads "unknown"; with a box ahead, never free.
    if (k === 0 || lines[k - 1].frame !== lines[k].frame - 1) {
      if (d !== 65535) return fail(`frame ${lines[k].frame}: sector 0 = ${d} cm before confirmation (expected 65535, unknown)`);
      continue;
    }
    if (d > decoded[k].maxDistance && d !== 65535) return fail(`frame ${lines[k].frame}: sector 0 free with the box ahead at ${ahead.center_m[2]} m`);
    if (d === 65535) continue;  // still confirming
    // The hold may keep the nearer distance of the last frames: the box is approached, so the bound is the
    // surface HOLD frames (at most 0.2 m at the clip's 2 m/s) nearer.
    if (d < 100 * (ahead.center_m[2] - ahead.radius_m - 0.1 * holdFrames * 2) || d > 100 * ahead.center_m[2])
      return fail(`frame ${lines[k].frame}: sector 0 = ${d} cm, box ahead at ${ahead.center_m[2].toFixed(2)} m (r ${ahead.radius_m.toFixed(2)})`);
    if (decoded[k].distances[36] !== 65535) return fail('sector 36 (behind) must be unknown');
    checked++;
  }
  if (checked < 10) fail(`only ${checked} frames checked against ground truth`);
  check3d(lines, truth);
  // The reverse direction: fly used our speed and our range reading.
  const late = lines.slice(Math.floor(lines.length / 2));
  if (!late.some((l) => Math.abs(l.speed_mps - 3.5) < 1e-6)) fail('VFR_HUD groundspeed 3.5 m/s never reached the threshold');
  if (!late.some((l) => (l.culling || []).some((c) => c.sensor === 'ultrasonic' && Math.abs(c.distance_m - 1.5) < 1e-6)))
    fail('DISTANCE_SENSOR 1.5 m never reached the culling filter');
  if (!process.exitCode)
    console.log(`ok: ${decoded.length} OBSTACLE_DISTANCE at ${rate.toFixed(2)}/s, ${heartbeats.length} HEARTBEAT, ${checked} frames against ground truth, ` +
                `${points3d} OBSTACLE_DISTANCE_3D points near a true obstacle`);
}

let points3d = 0;
// OBSTACLE_DISTANCE_3D: before each frame's OBSTACLE_DISTANCE come its points, one time_boot_ms for all of them: the
// sphere obstacles (tracked ids), and, as both messages are on, every blocked sector as a point (id 65535) at its
// bearing and range; a frame with neither sends one zero vector (id 65535). Fields against fly's JSON, points
// against the truth.
function check3d(lines, truth) {
  const batches = [[]];
  for (const p of packets) {
    if (p.packet.header.msgid === common.ObstacleDistance.MSG_ID) batches.push([]);
    else if (p.packet.header.msgid === ardupilotmega.ObstacleDistance3d.MSG_ID)
      batches[batches.length - 1].push(p.packet.protocol.data(p.packet.payload, ardupilotmega.ObstacleDistance3d));
  }
  const n = Math.min(lines.length, batches.length - 1);
  for (let k = 0; k < n; k++) {
    const batch = batches[k], sent = lines[k].link.obstacles_3d;
    if (batch.length === 0 || batch.length !== sent.length) return fail(`frame ${lines[k].frame}: ${batch.length} OBSTACLE_DISTANCE_3D, JSON says ${sent.length}`);
    if (new Set(batch.map((m) => m.timeBootMs)).size !== 1) return fail(`frame ${lines[k].frame}: the points' time_boot_ms differ`);
    if (k > 0 && batches[k - 1].length && batches[k - 1][0].timeBootMs >= batch[0].timeBootMs) return fail(`frame ${lines[k].frame}: time_boot_ms does not advance`);
    const max = 2000, sectors = lines[k].link.sectors_cm;
    const blocked = sectors.map((cm, i) => [cm, i]).filter(([cm]) => cm !== 65535 && cm <= max);
    let sectorPoints = 0;
    for (let i = 0; i < batch.length; i++) {
      const m = batch[i];
      if (m.frame !== common.MavFrame.BODY_FRD) return fail(`OBSTACLE_DISTANCE_3D frame ${m.frame}`);
      if (Math.abs(m.minDistance - 0.2) > 1e-6 || Math.abs(m.maxDistance - 20) > 1e-6) return fail(`min/max ${m.minDistance} ${m.maxDistance}`);
      if (m.obstacleId !== sent[i].id || [m.x, m.y, m.z].some((v, j) => Math.abs(v - sent[i].frd_m[j]) > 1e-5))
        return fail(`frame ${lines[k].frame}: point ${i} differs from fly's JSON`);
      if (m.obstacleId === 65535 && m.x === 0 && m.y === 0 && m.z === 0) {
        if (batch.length !== 1) return fail('the no-obstacle marker must be alone');
        if (lines[k].obstacles.length !== 0 || blocked.length !== 0) return fail(`frame ${lines[k].frame}: marker sent with obstacles`);
        continue;
      }
      if (m.obstacleId === 65535) {  // a blocked sector: at its bearing and (saturated) range
        const bearing = ((Math.atan2(m.y, m.x) * 180) / Math.PI + 360) % 360, range = Math.hypot(m.x, m.y);
        const s = Math.round(bearing / 5) % 72;
        if (sectors[s] === 65535 || sectors[s] > max || Math.abs(range * 100 - Math.max(20, sectors[s])) > 1)
          return fail(`frame ${lines[k].frame}: sector point at ${bearing.toFixed(1)} deg ${range.toFixed(2)} m is not sector ${s} (${sectors[s]} cm)`);
        sectorPoints++;
        continue;
      }
      const len = Math.hypot(m.x, m.y, m.z);
      if (len < m.minDistance || len > m.maxDistance) return fail(`point at ${len} m outside [min, max]: ArduPilot would drop it`);
      // body FRD (mount yaw 0) -> camera (x right, y down, z forward); near the surface of a true obstacle
      const cam = [m.y, m.z, m.x];
      const near = truth[lines[k].frame].obstacles.some((o) => {
        const dc = Math.hypot(cam[0] - o.center_m[0], cam[1] - o.center_m[1], cam[2] - o.center_m[2]);
        return dc <= o.radius_m + 0.3;
      });
      if (!near) return fail(`frame ${lines[k].frame}: OBSTACLE_DISTANCE_3D point (${cam.map((v) => v.toFixed(2))}) near no true obstacle`);
      points3d++;
    }
    if (sectorPoints !== blocked.length) return fail(`frame ${lines[k].frame}: ${sectorPoints} sector points for ${blocked.length} blocked sectors`);
  }
  if (points3d < 5) fail(`only ${points3d} OBSTACLE_DISTANCE_3D points`);
}
