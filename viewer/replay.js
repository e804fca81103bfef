// skyprune's replay page: the run's bodies at the poses of poses.bin, plots of its telemetry and its
// events, all on one clock. The data is the JSON of #replay-data (src/replay/page.cpp writes it);
// three.js comes from the page's import map (inlined, no network). W is z up, metres.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const api = { ready: false, errors: [] };
window.skyprune = api;
window.addEventListener('error', (e) => api.errors.push(String(e.message)));

function fail(message) {
  const box = document.getElementById('error');
  box.style.display = 'block';
  box.textContent = 'skyprune replay: ' + message;
  api.errors.push(message);
  throw new Error(message);
}

function decode(b64, Type) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  return new Type(bytes.buffer, 0, bytes.byteLength / Type.BYTES_PER_ELEMENT);
}

const data = JSON.parse(document.getElementById('replay-data').textContent);
if (data.format !== 'skyprune-replay') fail('the page holds no replay data');
const summary = data.summary || {};
const poses = data.poses;
const samples = decode(poses.samples, Float32Array);
const dt = poses.frame_dt_s;
const duration = Math.max(0, (poses.frames - 1) * dt);
const tele = {};
for (const [name, b64] of Object.entries(data.telemetry.columns)) tele[name] = decode(b64, Float32Array);
const teleT = tele.t_s;
const events = data.events || [];

// ---------------------------------------------------------------- scene
THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
const view = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
view.prepend(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xb9cde0);
scene.fog = new THREE.Fog(0xb9cde0, 40, 160);
const camera = new THREE.PerspectiveCamera(45, 1, 0.02, 500);
const controls = new OrbitControls(camera, renderer.domElement);
controls.enableDamping = false;
scene.add(new THREE.HemisphereLight(0xeef4ff, 0x5a4a3a, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(-6, -10, 14);
scene.add(sun);
const ground = new THREE.Mesh(new THREE.PlaneGeometry(400, 400), new THREE.MeshLambertMaterial({ color: 0x6f8f5a }));
ground.position.z = -0.002;
scene.add(ground);
const grid = new THREE.GridHelper(100, 100, 0x44553a, 0x5d7750);
grid.rotation.x = Math.PI / 2;
scene.add(grid);

function colourOf(kind, part) {
  if (kind === 'tree' || kind === 'branch_root') return [0x66472e, 1];
  if (kind === 'branch_segment' || kind === 'stump' || kind === 'piece') return [0x8a6338, 1];
  if (part === 'teeth') return [0x4d4d52, 1];
  if (part === 'stripe') return [0xe68c0d, 1];
  if (part === 'nut') return [0x333338, 1];
  if (kind === 'blade') return [0xd9d9e6, 1];
  if (part === 'blur_disc') return [0x26262b, 0.22];
  if (part === 'propeller' || part.startsWith('rotor')) return [0x1e1e21, 1];
  if (part.startsWith('duct')) return [0x3359a6, 1];
  if (part === 'cutter_arm' || part === 'saw_motor') return [0xd9731a, 1];
  if (part.startsWith('leg') || part.startsWith('skid')) return [0x404040, 1];
  return [0xc7c2b8, 1];
}

const geometryCache = new Map();
function partGeometries(meshName) {
  if (geometryCache.has(meshName)) return geometryCache.get(meshName);
  const mesh = data.meshes[meshName];
  const out = [];
  if (mesh && mesh.found) {
    for (const part of mesh.parts) {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(decode(part.positions, Float32Array), 3));
      g.setIndex(new THREE.BufferAttribute(decode(part.indices, Uint32Array), 1));
      g.computeVertexNormals();
      g.computeBoundingBox();
      out.push({ name: part.name, geometry: g });
    }
  }
  geometryCache.set(meshName, out);
  return out;
}

const hasPropellers = poses.rotors.some((r) => r.mesh);
const bodies = [];  // { track, group, kind, name }
for (const track of poses.bodies) {
  const group = new THREE.Group();
  group.name = track.name;
  let parts = 0;
  for (const meshName of track.meshes) {
    for (const part of partGeometries(meshName)) {
      if (track.kind === 'airframe' && hasPropellers && part.name.startsWith('rotor')) continue;
      const [colour, alpha] = colourOf(track.kind, part.name);
      const material = new THREE.MeshStandardMaterial({
        color: colour, roughness: 0.75, metalness: track.kind === 'blade' ? 0.5 : 0.0,
        transparent: alpha < 1, opacity: alpha, side: THREE.DoubleSide, depthWrite: alpha >= 1 });
      group.add(new THREE.Mesh(part.geometry, material));
      ++parts;
    }
  }
  if (parts === 0) {
    // A stand-in where the mesh could not be read (skyprune view warned about it).
    group.add(new THREE.Mesh(new THREE.BoxGeometry(0.1, 0.1, 0.1), new THREE.MeshStandardMaterial({ color: 0xff00ff })));
  }
  group.visible = false;
  scene.add(group);
  bodies.push({ track, group, kind: track.kind, name: track.name });
}
const airframe = bodies.find((b) => b.kind === 'airframe');
const blade = bodies.find((b) => b.kind === 'blade');
const propellers = [];
if (airframe) {
  for (const rotor of poses.rotors) {
    if (!rotor.mesh) continue;
    const hub = new THREE.Group();
    hub.position.set(...rotor.hub_B_m);
    for (const part of partGeometries(rotor.mesh)) {
      const [colour, alpha] = colourOf('airframe', part.name);
      hub.add(new THREE.Mesh(part.geometry, new THREE.MeshStandardMaterial({
        color: colour, transparent: alpha < 1, opacity: alpha, side: THREE.DoubleSide, depthWrite: alpha >= 1 })));
    }
    airframe.group.add(hub);
    propellers.push({ rotor, hub });
  }
}
const bladeRadius = (() => {
  if (!blade) return 0.075;
  let r = 0;
  for (const m of blade.group.children) {
    const b = m.geometry.boundingBox;
    if (b) r = Math.max(r, b.max.x, b.max.y);
  }
  return r || 0.075;
})();

// The power line and its clearance (a tube of clearance_m round each span), the route.
const lineGroup = new THREE.Group();
scene.add(lineGroup);
const linePoints = (data.power_line.points_m || []).map((p) => new THREE.Vector3(...p));
if (linePoints.length >= 2) {
  lineGroup.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(linePoints),
    new THREE.LineBasicMaterial({ color: 0x111111 })));
  const clearance = data.power_line.clearance_m;
  const volume = new THREE.MeshStandardMaterial({ color: 0xffb000, transparent: true, opacity: 0.16, depthWrite: false,
    side: THREE.DoubleSide });
  for (let i = 0; i + 1 < linePoints.length; ++i) {
    const a = linePoints[i], b = linePoints[i + 1];
    const length = a.distanceTo(b);
    const tube = new THREE.Mesh(new THREE.CylinderGeometry(clearance, clearance, length, 32, 1, true), volume);
    tube.position.copy(a).add(b).multiplyScalar(0.5);
    tube.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), b.clone().sub(a).normalize());
    lineGroup.add(tube);
  }
  for (const p of linePoints) {
    const cap = new THREE.Mesh(new THREE.SphereGeometry(clearance, 24, 12), volume);
    cap.position.copy(p);
    lineGroup.add(cap);
  }
}
const routeGroup = new THREE.Group();
scene.add(routeGroup);
if (tele.x_m) {
  const flown = [];
  for (let i = 0; i < tele.x_m.length; ++i) flown.push(new THREE.Vector3(tele.x_m[i], tele.y_m[i], tele.z_m[i]));
  routeGroup.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(flown),
    new THREE.LineBasicMaterial({ color: 0x1f5fbf })));
}
for (const route of (summary.job && summary.job.routes_m) || []) {
  const pts = route.map((p) => new THREE.Vector3(...p));
  if (pts.length < 2) continue;
  const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts),
    new THREE.LineDashedMaterial({ color: 0xffffff, dashSize: 0.15, gapSize: 0.1 }));
  line.computeLineDistances();
  routeGroup.add(line);
}

// Force arrows at the blade's front rim: the feed force against the airframe's x axis, the cutting
// force along the blade's tangent there (magnitudes from telemetry; 2 cm per newton).
const kArrowMPerN = 0.02;
const feedArrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, 0xd62728, 0.03, 0.015);
const cutArrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, 0x9467bd, 0.03, 0.015);
scene.add(feedArrow, cutArrow);

// The kerf while the blade is in the wood: in the blade's plane, the part of the branch's section
// that a straight cut as deep as telemetry's cut_depth_m removes, from the side the blade enters
// (as the video draws it), a dark slab 3 mm wide: the true kerf is 2 mm.
const kerfMaterial = new THREE.MeshStandardMaterial({ color: 0x0a0705, roughness: 1 });
const kerf = new THREE.Mesh(new THREE.BufferGeometry(), kerfMaterial);
kerf.visible = false;
scene.add(kerf);
let kerfFraction = -1;
// A branch mesh's radius along its axis (branch frame: +z along the axis), from its end rings: the
// generated meshes taper linearly.
function taperOf(geometry) {
  if (geometry.userData.taper) return geometry.userData.taper;
  const pos = geometry.attributes.position;
  let z0 = Infinity, z1 = -Infinity;
  for (let i = 0; i < pos.count; ++i) { z0 = Math.min(z0, pos.getZ(i)); z1 = Math.max(z1, pos.getZ(i)); }
  let r0 = 0, r1 = 0;
  for (let i = 0; i < pos.count; ++i) {
    const r = Math.hypot(pos.getX(i), pos.getY(i));
    if (Math.abs(pos.getZ(i) - z0) < 1e-4) r0 = Math.max(r0, r);
    if (Math.abs(pos.getZ(i) - z1) < 1e-4) r1 = Math.max(r1, r);
  }
  geometry.userData.taper = { z0, z1, r0, r1 };
  return geometry.userData.taper;
}
function updateKerf(t) {
  kerf.visible = false;
  const depth = teleAt('cut_depth_m', t);
  if (!blade || !blade.group.visible || !(depth > 0)) return;
  const c = blade.group.position;
  const n = new THREE.Vector3(0, 0, 1).applyQuaternion(blade.group.quaternion);
  // The branch segment the blade's plane crosses nearest to the blade's centre.
  let best = null;
  for (const b of bodies) {
    if (b.kind !== 'branch_segment' || !b.group.visible || b.group.children.length === 0) continue;
    const taper = taperOf(b.group.children[0].geometry);
    const o = b.group.position, d = new THREE.Vector3(0, 0, 1).applyQuaternion(b.group.quaternion);
    const denom = d.dot(n);
    if (Math.abs(denom) < 1e-6) continue;
    const s = c.clone().sub(o).dot(n) / denom;
    if (s < taper.z0 - 1e-3 || s > taper.z1 + 1e-3) continue;
    const p = o.clone().add(d.multiplyScalar(s));
    const dist = p.distanceTo(c);
    if (!best || dist < best.dist) {
      const r = taper.r0 + (taper.r1 - taper.r0) * (s - taper.z0) / Math.max(1e-9, taper.z1 - taper.z0);
      best = { dist, p, r };
    }
  }
  if (!best || best.dist < 1e-6) return;
  const feed = best.p.clone().sub(c).normalize();
  const fraction = Math.min(1, depth / (2 * best.r));
  const key = Math.round(fraction * 500);
  if (key !== kerfFraction) {
    // The circular segment x <= 2 f - 1 of the unit disc, x along the feed (the blade enters at x = -1).
    const x0 = 2 * (key / 500) - 1, a0 = Math.acos(Math.max(-1, Math.min(1, x0)));
    const shape = new THREE.Shape();
    shape.moveTo(Math.cos(a0), Math.sin(a0));
    shape.absarc(0, 0, 1, a0, 2 * Math.PI - a0, false);
    shape.closePath();
    kerf.geometry.dispose();
    kerf.geometry = new THREE.ExtrudeGeometry(shape, { depth: 1, bevelEnabled: false, curveSegments: 24 });
    kerf.geometry.translate(0, 0, -0.5);
    kerfFraction = key;
  }
  const radius = best.r + 0.001;
  const m = new THREE.Matrix4().makeBasis(feed, new THREE.Vector3().crossVectors(n, feed), n);
  kerf.quaternion.setFromRotationMatrix(m);
  kerf.position.copy(best.p);
  kerf.scale.set(radius, radius, 0.003);
  kerf.visible = true;
}

// ---------------------------------------------------------------- poses at a time
const q0 = new THREE.Quaternion(), q1 = new THREE.Quaternion();
function poseAt(track, t, position, quaternion) {
  const f = t / dt - track.first_frame;
  if (f < -1e-6 || f > track.frames - 1 + 1e-6 || track.frames === 0) return false;
  const k = Math.max(0, Math.min(track.frames - 1, Math.floor(f)));
  const k1 = Math.min(track.frames - 1, k + 1);
  const a = Math.max(0, Math.min(1, f - k));
  const base = track.offset / 4;
  const s0 = base + 7 * k, s1 = base + 7 * k1;
  position.set(samples[s0] + a * (samples[s1] - samples[s0]), samples[s0 + 1] + a * (samples[s1 + 1] - samples[s0 + 1]),
    samples[s0 + 2] + a * (samples[s1 + 2] - samples[s0 + 2]));
  q0.set(samples[s0 + 3], samples[s0 + 4], samples[s0 + 5], samples[s0 + 6]);
  q1.set(samples[s1 + 3], samples[s1 + 4], samples[s1 + 5], samples[s1 + 6]);
  quaternion.slerpQuaternions(q0, q1, a);
  return true;
}

function teleIndex(t) {
  let lo = 0, hi = teleT.length - 1;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (teleT[mid] <= t) lo = mid; else hi = mid - 1;
  }
  return lo;
}
function teleAt(name, t) {
  const col = tele[name];
  return col ? col[teleIndex(t)] : 0;
}

let time = 0;
function applyPoses(t) {
  for (const b of bodies) b.group.visible = poseAt(b.track, t, b.group.position, b.group.quaternion);
  const k = Math.max(0, Math.min(poses.frames - 1, Math.round(t / dt)));
  for (const p of propellers) {
    p.hub.rotation.set(0, 0, samples[p.rotor.offset / 4 + k]);
  }
  const showForces = document.getElementById('show-forces').checked;
  if (blade && airframe && blade.group.visible && showForces) {
    const axis = new THREE.Vector3(0, 0, 1).applyQuaternion(blade.group.quaternion);
    const x = new THREE.Vector3(1, 0, 0).applyQuaternion(airframe.group.quaternion);
    const feed = x.clone().sub(axis.clone().multiplyScalar(x.dot(axis))).normalize();
    const rim = blade.group.position.clone().add(feed.clone().multiplyScalar(bladeRadius));
    const tangent = new THREE.Vector3().crossVectors(axis, feed).normalize();
    const fFeed = teleAt('feed_force_N', t), fCut = teleAt('cutting_force_N', t);
    feedArrow.visible = Math.abs(fFeed) > 1e-3;
    cutArrow.visible = Math.abs(fCut) > 1e-3;
    feedArrow.position.copy(rim);
    feedArrow.setDirection(feed.clone().multiplyScalar(-Math.sign(fFeed) || -1));
    feedArrow.setLength(Math.max(0.04, Math.abs(fFeed) * kArrowMPerN), 0.025, 0.012);
    cutArrow.position.copy(rim);
    cutArrow.setDirection(tangent.clone().multiplyScalar(Math.sign(fCut) || 1));
    cutArrow.setLength(Math.max(0.04, Math.abs(fCut) * kArrowMPerN), 0.025, 0.012);
  } else {
    feedArrow.visible = cutArrow.visible = false;
  }
  updateKerf(t);
  routeGroup.visible = document.getElementById('show-route').checked;
  lineGroup.visible = document.getElementById('show-line').checked;
}

// ---------------------------------------------------------------- cameras
const followTarget = new THREE.Vector3();
function cameraTarget(mode) {
  if (mode === 'piece') {
    let best = null;
    for (const b of bodies) {
      if (b.kind === 'piece' && b.group.visible && (!best || b.track.first_frame > best.track.first_frame)) best = b;
    }
    if (best) {
      new THREE.Box3().setFromObject(best.group).getCenter(followTarget);
      return followTarget;
    }
    mode = 'blade';
  }
  if (mode === 'blade' && blade && blade.group.visible) return followTarget.copy(blade.group.position);
  if (airframe && airframe.group.visible) {
    // Between the airframe and its blade: both stay in the frame.
    followTarget.copy(airframe.group.position);
    if (blade && blade.group.visible) followTarget.lerp(blade.group.position, 0.5);
    return followTarget;
  }
  return followTarget.set(0, 0, 0);
}
let lastTarget = null, lastYaw = null;
function robotYaw() {
  if (!airframe || !airframe.group.visible) return 0;
  const x = new THREE.Vector3(1, 0, 0).applyQuaternion(airframe.group.quaternion);
  return Math.atan2(x.y, x.x);
}
// Following: the camera keeps its offset from the target in the robot's heading (it turns with the
// robot through a job's transits), whatever the user made it by orbiting.
function updateCamera(mode) {
  if (mode === 'orbit') {
    lastTarget = null;
    lastYaw = null;
    return;
  }
  const target = cameraTarget(mode).clone();
  const yaw = robotYaw();
  if (lastTarget) {
    const offset = camera.position.clone().sub(lastTarget);
    if (lastYaw !== null) offset.applyAxisAngle(new THREE.Vector3(0, 0, 1), yaw - lastYaw);
    camera.position.copy(target).add(offset);
  }
  controls.target.copy(target);
  lastTarget = target;
  lastYaw = yaw;
}
function initialCamera() {
  applyPoses(0);
  const target = cameraTarget('robot').clone();
  const yaw = robotYaw();
  // Beside the robot on the saw's side, a little ahead of it and just above the blade: the blade,
  // the cut and the airframe in one view.
  const offset = new THREE.Vector3(0.35, -1.8, 0.6).applyAxisAngle(new THREE.Vector3(0, 0, 1), yaw);
  camera.position.copy(target).add(offset);
  controls.target.copy(target);
  lastTarget = target;
  lastYaw = yaw;
  controls.update();
}

// ---------------------------------------------------------------- plots
const deg = 180 / Math.PI;
const plotSpecs = [
  { title: 'roll and pitch, reference dashed', unit: 'deg', series: [
    ['roll_rad', '#1f77b4', deg, 'roll'], ['roll_ref_rad', '#1f77b4', deg, 'ref', true],
    ['pitch_rad', '#ff7f0e', deg, 'pitch'], ['pitch_ref_rad', '#ff7f0e', deg, 'ref', true]] },
  { title: 'yaw, reference dashed', unit: 'deg', series: [
    ['yaw_rad', '#2ca02c', deg, 'yaw'], ['yaw_ref_rad', '#2ca02c', deg, 'ref', true]] },
  { title: 'cut depth', unit: 'mm', series: [['cut_depth_m', '#8c564b', 1000, 'depth']] },
  { title: 'forces at the blade', unit: 'N', series: [['cutting_force_N', '#9467bd', 1, 'cutting'],
    ['feed_force_N', '#d62728', 1, 'feed']] },
  { title: 'blade speed', unit: 'rad/s', series: [['blade_speed_radps', '#17becf', 1, 'blade']] },
];
// The ESO's estimate against the truth, one axis at a time (the menu above the plots).
for (const axis of ['roll', 'pitch', 'yaw']) {
  plotSpecs.push({ title: `ESO z3 against the truth, ${axis}`, unit: 'rad/s\u00b2', eso: axis, series: [
    [`dist_true_${axis}_radps2`, '#7f7f7f', 1, 'truth'], [`eso_dist_${axis}_radps2`, '#e377c2', 1, 'ESO']] });
}
const esoAxis = document.createElement('select');
for (const axis of ['roll', 'pitch', 'yaw']) esoAxis.add(new Option(`ESO axis: ${axis}`, axis));
esoAxis.value = 'pitch';
esoAxis.style.margin = '4px';
document.getElementById('plots').appendChild(esoAxis);
const eventColours = { phase: '#8899aa', contact: '#2ca02c', separation: '#1f77b4', snap: '#ff7f0e',
  failure: '#d62728', impact: '#e6ab02', target: '#bcbd22', line: '#ff1493' };
const plots = [];
for (const spec of plotSpecs) {
  const present = spec.series.filter((s) => tele[s[0]]);
  if (present.length === 0) continue;
  const canvas = document.createElement('canvas');
  document.getElementById('plots').appendChild(canvas);
  // A robust range: the 0.5 and 99.5 percentiles, widened by a tenth, so that a single sample
  // (a contact spike) cannot flatten the rest.
  const all = [];
  for (const s of present) for (const v of tele[s[0]]) if (Number.isFinite(v)) all.push(v * s[2]);
  all.sort((a, b) => a - b);
  let lo = all.length ? all[Math.floor(0.005 * (all.length - 1))] : 0;
  let hi = all.length ? all[Math.ceil(0.995 * (all.length - 1))] : 1;
  if (hi - lo < 1e-9) { lo -= 0.5; hi += 0.5; }
  const pad = 0.1 * (hi - lo);
  // A quantity that is not negative (a depth, a speed; the paper cut's blade at rest reads down to
  // -0.009 rad/s) keeps its axis at 0 and above: below a thousandth of its span counts as 0.
  const floor = lo >= -1e-3 * Math.abs(hi - lo) ? 0 : -Infinity;
  plots.push({ spec, present, canvas, lo: Math.max(floor, lo - pad), hi: hi + pad });
  if (spec.eso) canvas.style.display = spec.eso === esoAxis.value ? 'block' : 'none';
}
function drawPlot(p, t) {
  const c = p.canvas, dpr = window.devicePixelRatio || 1;
  const w = c.clientWidth, h = c.clientHeight;
  if (c.width !== Math.round(w * dpr)) { c.width = Math.round(w * dpr); c.height = Math.round(h * dpr); }
  const g = c.getContext('2d');
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.fillStyle = '#22272d';
  g.fillRect(0, 0, w, h);
  const left = 46, right = 8, top = 18, bottom = 16;
  const x = (tt) => left + (w - left - right) * (duration > 0 ? tt / duration : 0);
  const y = (v) => top + (h - top - bottom) * (1 - (v - p.lo) / (p.hi - p.lo));
  g.strokeStyle = '#3a424b';
  g.lineWidth = 1;
  g.font = '10px system-ui, sans-serif';
  g.fillStyle = '#9aa4ae';
  for (let i = 0; i <= 4; ++i) {
    const v = p.lo + (p.hi - p.lo) * i / 4;
    g.beginPath(); g.moveTo(left, y(v)); g.lineTo(w - right, y(v)); g.stroke();
    g.fillText(tickLabel(v, p.hi - p.lo), 2, y(v) + 3);
  }
  for (let s = 0; s <= duration; s += niceStep(duration)) g.fillText(s.toFixed(s < 10 && duration < 20 ? 1 : 0), x(s) - 6, h - 3);
  for (const e of events) {
    if (e.kind !== 'contact' && e.kind !== 'separation' && e.kind !== 'snap' && e.kind !== 'failure') continue;
    g.strokeStyle = eventColours[e.kind];
    g.setLineDash([3, 3]);
    g.beginPath(); g.moveTo(x(e.t_s), top); g.lineTo(x(e.t_s), h - bottom); g.stroke();
    g.setLineDash([]);
  }
  g.save();
  g.beginPath(); g.rect(left, top, w - left - right, h - top - bottom); g.clip();
  for (const [name, colour, scale, , dashed] of p.present) {
    const v = tele[name];
    g.strokeStyle = colour;
    g.setLineDash(dashed ? [4, 3] : []);
    g.lineWidth = dashed ? 1 : 1.3;
    g.beginPath();
    for (let i = 0; i < v.length; ++i) {
      const px = x(teleT[i]), py = y(v[i] * scale);
      if (i === 0) g.moveTo(px, py); else g.lineTo(px, py);
    }
    g.stroke();
  }
  g.restore();
  g.setLineDash([]);
  g.strokeStyle = '#ffffff';
  g.beginPath(); g.moveTo(x(t), top); g.lineTo(x(t), h - bottom); g.stroke();
  // Title, and each series' value now.
  g.fillStyle = '#dde3ea';
  g.font = '11px system-ui, sans-serif';
  let text = p.spec.title + ' (' + p.spec.unit + ')';
  const i = teleIndex(t);
  for (const [name, colour, scale, label, dashed] of p.present) {
    if (dashed) continue;
    text += '   ' + label + ' ' + (tele[name][i] * scale).toFixed(2);
  }
  g.fillText(text, left, 12);
}
function tickLabel(v, span) {
  const digits = Math.max(0, Math.min(4, 2 - Math.floor(Math.log10(Math.max(span, 1e-9)))));
  return Math.abs(v) >= 1e4 ? v.toExponential(1) : v.toFixed(digits);
}
function niceStep(span) {
  const raw = span / 6;
  const p = Math.pow(10, Math.floor(Math.log10(Math.max(raw, 1e-6))));
  for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
  return 10 * p;
}

// ---------------------------------------------------------------- timeline and controls
const slider = document.getElementById('slider');
const timeline = document.getElementById('timeline');
const playButton = document.getElementById('play');
const speedSelect = document.getElementById('speed');
const cameraSelect = document.getElementById('camera');
let playing = false;

function drawTimeline(t) {
  const c = timeline, dpr = window.devicePixelRatio || 1;
  const w = c.clientWidth, h = c.clientHeight;
  if (c.width !== Math.round(w * dpr)) { c.width = Math.round(w * dpr); c.height = Math.round(h * dpr); }
  const g = c.getContext('2d');
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.fillStyle = '#1d2126';
  g.fillRect(0, 0, w, h);
  const x = (tt) => 4 + (w - 8) * (duration > 0 ? tt / duration : 0);
  // Phases as bands, events as ticks.
  const phases = events.filter((e) => e.kind === 'phase');
  const bandColours = ['#2d3640', '#35414d'];
  phases.forEach((e, i) => {
    const end = i + 1 < phases.length ? phases[i + 1].t_s : duration;
    g.fillStyle = bandColours[i % 2];
    g.fillRect(x(e.t_s), 0, Math.max(1, x(end) - x(e.t_s)), 12);
    g.fillStyle = '#aab4be';
    g.font = '9px system-ui, sans-serif';
    if (x(end) - x(e.t_s) > 30) g.fillText(e.label, x(e.t_s) + 2, 9);
  });
  for (const e of events) {
    if (e.kind === 'phase') continue;
    g.fillStyle = eventColours[e.kind] || '#ffffff';
    g.fillRect(x(e.t_s) - 1, 14, 3, h - 14);
  }
  g.fillStyle = '#ffffff';
  g.fillRect(x(t) - 1, 0, 2, h);
}
function eventsNear(t, window_s) {
  return events.filter((e) => Math.abs(e.t_s - t) <= window_s);
}
timeline.addEventListener('click', (ev) => {
  const r = timeline.getBoundingClientRect();
  let t = ((ev.clientX - r.left - 4) / (r.width - 8)) * duration;
  // Snap to an event within 4 px.
  let best = null;
  for (const e of events) {
    const px = Math.abs(((e.t_s / duration) * (r.width - 8)) - (ev.clientX - r.left - 4));
    if (px < 4 && (!best || px < best.px)) best = { e, px };
  }
  if (best) t = best.e.t_s;
  seek(t);
});
function stepEvent(direction) {
  const others = events.filter((e) => e.kind !== 'phase');
  const list = direction > 0 ? others.filter((e) => e.t_s > time + 1e-6) : others.filter((e) => e.t_s < time - 1e-6).reverse();
  if (list.length) seek(list[0].t_s);
}
document.getElementById('prev-event').addEventListener('click', () => stepEvent(-1));
document.getElementById('next-event').addEventListener('click', () => stepEvent(1));
slider.addEventListener('input', () => seek((slider.value / 1000) * duration));
playButton.addEventListener('click', () => setPlaying(!playing));
// A camera mode chosen: the camera keeps its direction to the new target, backed off to see the
// piece's fall whole (2.5 m at least) when following the piece.
function chooseCamera(mode) {
  cameraSelect.value = mode;
  lastTarget = null;
  if (mode !== 'orbit') {
    const target = cameraTarget(mode).clone();
    const offset = camera.position.clone().sub(target);
    const least = mode === 'piece' ? 2.5 : 0.3;
    if (offset.length() < least) offset.setLength(least);
    camera.position.copy(target).add(offset);
  }
  draw();
}
cameraSelect.addEventListener('change', () => chooseCamera(cameraSelect.value));
esoAxis.addEventListener('change', () => draw());
for (const id of ['show-forces', 'show-route', 'show-line']) document.getElementById(id).addEventListener('change', () => draw());
window.addEventListener('keydown', (e) => {
  if (e.code === 'Space' && e.target.tagName !== 'SELECT') { e.preventDefault(); setPlaying(!playing); }
});
function setPlaying(on) {
  playing = on;
  if (playing && time >= duration) time = 0;
  playButton.textContent = playing ? 'pause' : 'play';
}

function phaseAt(t) {
  let name = '';
  for (const e of events) if (e.kind === 'phase' && e.t_s <= t + 1e-9) name = e.label;
  return name;
}
function hudText(t) {
  const lines = [`t ${t.toFixed(3)} s   ${phaseAt(t)}`];
  if (tele.target && teleAt('target', t) >= 0) lines.push(`branch ${teleAt('target', t)}`);
  lines.push(`roll ${(teleAt('roll_rad', t) * deg).toFixed(2)}  pitch ${(teleAt('pitch_rad', t) * deg).toFixed(2)}  yaw ${(teleAt('yaw_rad', t) * deg).toFixed(2)} deg`);
  if (tele.cut_depth_m) {
    lines.push(`cut depth ${(teleAt('cut_depth_m', t) * 1000).toFixed(1)} mm   blade ${teleAt('blade_speed_radps', t).toFixed(0)} rad/s`);
    lines.push(`cutting ${teleAt('cutting_force_N', t).toFixed(2)} N   feed ${teleAt('feed_force_N', t).toFixed(2)} N`);
  }
  return lines.join('\n');
}

function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h, false);
  renderer.domElement.style.width = w + 'px';
  renderer.domElement.style.height = h + 'px';
  camera.aspect = w / Math.max(1, h);
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', () => { resize(); draw(); });

function draw() {
  applyPoses(time);
  updateCamera(cameraSelect.value);
  controls.update();
  renderer.render(scene, camera);
  for (const p of plots) {
    if (p.spec.eso) p.canvas.style.display = p.spec.eso === esoAxis.value ? 'block' : 'none';
    if (p.canvas.style.display !== 'none') drawPlot(p, time);
  }
  drawTimeline(time);
  slider.value = String(duration > 0 ? Math.round((time / duration) * 1000) : 0);
  document.getElementById('time').textContent = `${time.toFixed(3)} / ${duration.toFixed(3)} s`;
  document.getElementById('hud').textContent = hudText(time);
  const near = eventsNear(time, Math.max(dt, duration / 400)).filter((e) => e.kind !== 'phase');
  document.getElementById('eventinfo').textContent =
    near.map((e) => `${e.t_s.toFixed(3)} s: ${e.label}`).join('   ') || '\u00a0';
}
function seek(t) {
  time = Math.max(0, Math.min(duration, t));
  draw();
}
controls.addEventListener('change', () => { if (!playing) renderer.render(scene, camera); });

let lastFrame = null;
function tick(now) {
  if (playing) {
    if (lastFrame !== null) time += ((now - lastFrame) / 1000) * Number(speedSelect.value);
    if (time >= duration) { time = duration; setPlaying(false); }
    draw();
  }
  lastFrame = now;
  requestAnimationFrame(tick);
}

// ---------------------------------------------------------------- start
const s = summary;
const cut = s.cut && s.cut.attempted ? s.cut : null;
let headline = `${s.scenario || 'run'} \u00b7 ${s.mission || ''} \u00b7 ${s.controller_law || s.controller || ''} \u00b7 ` +
  `${s.exit_status || ''} after ${Number(s.sim_time_s || duration).toFixed(2)} s`;
if (cut) headline += ` \u00b7 cut: ${cut.success ? (cut.separation || 'through') : 'failed ' + (cut.failure || '')}`;
if (s.job) headline += ` \u00b7 job: ${s.job.targets_cut}/${s.job.targets_total} cut, ${Number(s.job.energy_Wh).toFixed(1)} Wh`;
document.getElementById('title').textContent = headline;
document.getElementById('legend').innerHTML =
  Object.entries(eventColours).filter(([k]) => events.some((e) => e.kind === k))
    .map(([k, c]) => `<span style="color:${c}">&#9632;</span> ${k}`).join('  ') +
  (linePoints.length ? '  <span style="color:#ffb000">&#9632;</span> line clearance' : '') +
  '  <span style="color:#d62728">&#8594;</span> feed force  <span style="color:#9467bd">&#8594;</span> cutting force';

resize();
initialCamera();
draw();
requestAnimationFrame(tick);

// For tests and scripts: seek, and where things are on the screen.
function onScreen(v) {
  const p = v.clone().project(camera);
  const r = renderer.domElement.getBoundingClientRect();
  return { x: r.left + (p.x + 1) / 2 * r.width, y: r.top + (1 - p.y) / 2 * r.height,
    inside: p.z > -1 && p.z < 1 && Math.abs(p.x) <= 1 && Math.abs(p.y) <= 1 };
}
Object.assign(api, {
  duration, events, frames: poses.frames,
  seek: (t) => { seek(t); return time; },
  setCamera: (mode) => chooseCamera(mode),
  // Follow the blade from this offset (m, W): a close look at the cut.
  closeUp: (offset) => {
    cameraSelect.value = 'blade';
    lastTarget = null;
    applyPoses(time);
    const target = cameraTarget('blade').clone();
    camera.position.copy(target).add(new THREE.Vector3(...offset));
    controls.target.copy(target);
    lastTarget = target;
    draw();
  },
  kerfShown: () => kerf.visible,
  // The most recent cut-off piece's centre on the screen (null before any separation).
  pieceOnScreen: () => {
    let best = null;
    for (const b of bodies) {
      if (b.kind === 'piece' && b.group.visible && (!best || b.track.first_frame > best.track.first_frame)) best = b;
    }
    return best ? onScreen(new THREE.Box3().setFromObject(best.group).getCenter(new THREE.Vector3())) : null;
  },
  // The whole scene (every body shown now, the power line) from above one side, orbit camera.
  overview: () => {
    const box = new THREE.Box3();
    for (const b of bodies) if (b.group.visible) box.expandByObject(b.group);
    for (const p of linePoints) box.expandByPoint(p);
    const centre = box.getCenter(new THREE.Vector3()), size = box.getSize(new THREE.Vector3()).length();
    cameraSelect.value = 'orbit';
    camera.position.copy(centre).add(new THREE.Vector3(-0.45, -0.75, 0.5).multiplyScalar(size));
    controls.target.copy(centre);
    draw();
  },
  bodyNames: () => bodies.filter((b) => b.group.visible).map((b) => b.name),
  // The blade's centre and the point of the live branch (its segment or piece) nearest to it, on the screen.
  bladeAndBranch: () => {
    if (!blade || !blade.group.visible) return null;
    const c = blade.group.position.clone();
    let nearest = null, best = Infinity;
    for (const b of bodies) {
      if (!b.group.visible || !['branch_segment', 'stump', 'piece', 'branch_root'].includes(b.kind)) continue;
      b.group.updateMatrixWorld(true);
      for (const m of b.group.children) {
        // The nearest point of its surface (a mesh's vertices may lie only at its ends).
        const pos = m.geometry.attributes.position, index = m.geometry.index;
        const tri = new THREE.Triangle(), v = new THREE.Vector3();
        const n = index ? index.count : pos.count;
        for (let i = 0; i + 2 < n; i += 3) {
          const at = (j) => new THREE.Vector3().fromBufferAttribute(pos, index ? index.getX(j) : j).applyMatrix4(m.matrixWorld);
          tri.set(at(i), at(i + 1), at(i + 2));
          tri.closestPointToPoint(c, v);
          const d = v.distanceTo(c);
          if (d < best) { best = d; nearest = v.clone(); }
        }
      }
    }
    return { blade: onScreen(c), branch: nearest ? onScreen(nearest) : null, distance_m: best,
      viewport: { width: renderer.domElement.clientWidth, height: renderer.domElement.clientHeight } };
  },
  ready: true,
});
