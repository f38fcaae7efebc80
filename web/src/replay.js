// The replay page of one saga episode (saga demo --replay, saga eval --replay): the map's obstacles,
// the flown path coloured by speed, and a time slider that shows, at each plan, the candidates
// coloured by score with the chosen one marked, the plan's source, the depth frame it saw, speed
// and clearance. saga embeds this bundle and the episode's data (format: docs/replay.md) in one
// HTML file, so the page opens offline.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const errors = [];
window.addEventListener('error', (e) => errors.push(String(e.message || e)));
const consoleError = console.error.bind(console);
console.error = (...args) => {
  errors.push(args.map(String).join(' '));
  consoleError(...args);
};

// Little-endian typed arrays from the data's base64 fields.
function decode(b64, Type) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  return new Type(bytes.buffer);
}

// A colour ramp for 0..1 (blue, cyan, green, yellow, red): speeds and scores.
function ramp(x) {
  const c = new THREE.Color();
  c.setHSL((1 - Math.min(1, Math.max(0, x))) * 0.66, 0.9, 0.5);
  return c;
}

// The ellipse of a ring, in the vertical plane through its centre along (cos yaw, sin yaw, 0).
class EllipseCurve3 extends THREE.Curve {
  constructor(center, yaw, a, b) {
    super();
    this.center = center;
    this.dir = new THREE.Vector3(Math.cos(yaw), Math.sin(yaw), 0);
    this.a = a;
    this.b = b;
  }
  getPoint(u, target = new THREE.Vector3()) {
    const phi = 2 * Math.PI * u;
    return target.copy(this.center).addScaledVector(this.dir, this.a * Math.cos(phi)).add(new THREE.Vector3(0, 0, this.b * Math.sin(phi)));
  }
}

function obstacleMesh(o, material) {
  if (o.type === 'cylinder') {
    const base = new THREE.Vector3(...o.base), top = new THREE.Vector3(...o.top);
    const axis = top.clone().sub(base);
    const mesh = new THREE.Mesh(new THREE.CylinderGeometry(o.radius, o.radius, axis.length(), 20), material);
    mesh.position.copy(base).addScaledVector(axis, 0.5);
    mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), axis.normalize());
    return mesh;
  }
  if (o.type === 'box') {
    const mesh = new THREE.Mesh(new THREE.BoxGeometry(2 * o.half[0], 2 * o.half[1], 2 * o.half[2]), material);
    mesh.position.set(...o.center);
    mesh.rotation.z = o.yaw;
    return mesh;
  }
  if (o.type === 'ring') {
    const curve = new EllipseCurve3(new THREE.Vector3(...o.center), o.yaw, o.semi_h, o.semi_v);
    return new THREE.Mesh(new THREE.TubeGeometry(curve, 64, o.tube, 8, true), material);
  }
  throw new Error('replay: unknown obstacle type ' + o.type);
}

function lineOf(points, color) {
  const g = new THREE.BufferGeometry().setFromPoints(points);
  return new THREE.Line(g, new THREE.LineBasicMaterial({ color }));
}

function main() {
  const data = JSON.parse(document.getElementById('saga-replay-data').textContent);
  const $ = (id) => document.getElementById(id);

  // The flight: positions (m, world), speed (m/s) and clearance (m) at the control rate.
  const pathT = decode(data.path.t, Float32Array), pathP = decode(data.path.p, Float32Array);
  const pathSpeed = decode(data.path.speed, Float32Array), pathClear = decode(data.path.clearance, Float32Array);
  const n = pathT.length;
  // The plans: times, sources, chosen candidate, and every candidate's source, score and polyline.
  const plans = data.plans;
  const planT = decode(plans.t, Float32Array), planChosen = decode(plans.chosen, Int16Array);
  const planSource = decode(plans.source, Uint8Array), candOffset = decode(plans.offset, Int32Array);
  const candSource = decode(plans.candidate_source, Uint8Array), candAnchor = decode(plans.candidate_anchor, Int8Array);
  const candScore = decode(plans.score, Float32Array), candPts = decode(plans.points, Int16Array);
  const S = plans.points_per_candidate;
  const depthOfPlan = new Map(data.depth.frames.map((f) => [f.plan, f.png]));

  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  $('view').appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x15181d);
  const camera = new THREE.PerspectiveCamera(50, 1, 0.1, 1000);
  camera.up.set(0, 0, 1);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x404040, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.5);
  sun.position.set(-20, -30, 50);
  scene.add(sun);

  const m = data.map;
  const lo = new THREE.Vector3(...m.bounds.min), hi = new THREE.Vector3(...m.bounds.max);
  const centre = lo.clone().add(hi).multiplyScalar(0.5);
  centre.z = 0;
  if (m.ground) {
    const size = Math.max(hi.x - lo.x, hi.y - lo.y) + 20;
    const grid = new THREE.GridHelper(size, Math.round(size / 2), 0x3a4048, 0x2a2f36);
    grid.rotation.x = Math.PI / 2;
    grid.position.copy(centre);
    scene.add(grid);
  }
  const pillarMaterial = new THREE.MeshStandardMaterial({ color: 0x8a94a6, roughness: 0.8 });
  for (const o of m.obstacles) scene.add(obstacleMesh(o, pillarMaterial));
  const goal = new THREE.Mesh(new THREE.SphereGeometry(m.goal_radius, 24, 16),
    new THREE.MeshBasicMaterial({ color: 0x36c26b, transparent: true, opacity: 0.25 }));
  goal.position.set(...m.goal);
  scene.add(goal);
  const start = new THREE.Mesh(new THREE.SphereGeometry(0.25, 16, 12), new THREE.MeshBasicMaterial({ color: 0x4aa3ff }));
  start.position.set(...m.start);
  scene.add(start);

  // The path, coloured by speed over [0, the tested speed].
  const vmax = Math.max(1e-6, data.speed);
  const pathGeometry = new THREE.BufferGeometry();
  pathGeometry.setAttribute('position', new THREE.BufferAttribute(pathP, 3));
  const colours = new Float32Array(3 * n);
  for (let i = 0; i < n; ++i) ramp(pathSpeed[i] / vmax).toArray(colours, 3 * i);
  pathGeometry.setAttribute('color', new THREE.BufferAttribute(colours, 3));
  scene.add(new THREE.Line(pathGeometry, new THREE.LineBasicMaterial({ vertexColors: true })));

  if (data.collision) {
    const hit = new THREE.Mesh(new THREE.SphereGeometry(0.25, 20, 14),
      new THREE.MeshBasicMaterial({ color: 0xff3030, transparent: true, opacity: 0.55 }));
    hit.position.set(...data.collision);
    scene.add(hit);
  }
  const vehicle = new THREE.Group();
  vehicle.add(new THREE.Mesh(new THREE.SphereGeometry(0.18, 16, 12), new THREE.MeshStandardMaterial({ color: 0xffffff })));
  scene.add(vehicle);
  const fan = new THREE.Group();
  scene.add(fan);

  // Looking along the route from behind the start, above it.
  const route = new THREE.Vector3(...m.goal).sub(new THREE.Vector3(...m.start));
  const mid = new THREE.Vector3(...m.start).addScaledVector(route, 0.5);
  camera.position.copy(mid).addScaledVector(route, -0.55).add(new THREE.Vector3(-route.y * 0.35, route.x * 0.35, route.length() * 0.45));
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(mid);
  controls.update();

  const sourceNames = plans.source_names;
  const slider = $('time');
  slider.max = String(n - 1);
  let shown = { index: 0, plan: -1 };

  // The newest plan made at or before time t (-1: none yet).
  function planAt(t) {
    let a = 0, b = planT.length - 1, found = -1;
    while (a <= b) {
      const c = (a + b) >> 1;
      if (planT[c] <= t + 1e-6) { found = c; a = c + 1; } else b = c - 1;
    }
    return found;
  }

  function drawFan(k) {
    while (fan.children.length) {
      const c = fan.children.pop();
      c.geometry.dispose();
    }
    if (k < 0) return;
    const first = candOffset[k], last = candOffset[k + 1];
    let lo = Infinity, hi = -Infinity;
    for (let c = first; c < last; ++c) if (Number.isFinite(candScore[c])) { lo = Math.min(lo, candScore[c]); hi = Math.max(hi, candScore[c]); }
    for (let c = first; c < last; ++c) {
      const pts = [];
      for (let s = 0; s < S; ++s) {
        const o = 3 * (c * S + s);
        pts.push(new THREE.Vector3(candPts[o] / 100, candPts[o + 1] / 100, candPts[o + 2] / 100));
      }
      const score = candScore[c];
      const colour = Number.isFinite(score) ? ramp(hi > lo ? (score - lo) / (hi - lo) : 0) : new THREE.Color(0x9aa0a6);
      if (c - first === planChosen[k]) {
        const tube = new THREE.TubeGeometry(new THREE.CatmullRomCurve3(pts), 24, 0.08, 6, false);
        fan.add(new THREE.Mesh(tube, new THREE.MeshBasicMaterial({ color: 0xffffff })));
      } else {
        fan.add(lineOf(pts, colour));
      }
    }
  }

  function show(index) {
    index = Math.max(0, Math.min(n - 1, index | 0));
    const t = pathT[index];
    vehicle.position.set(pathP[3 * index], pathP[3 * index + 1], pathP[3 * index + 2]);
    if ($('follow').checked) {  // the view moves with the vehicle, its angle and distance kept
      const delta = vehicle.position.clone().sub(controls.target);
      camera.position.add(delta);
      controls.target.add(delta);
      controls.update();
    }
    const k = planAt(t);
    if (k !== shown.plan) drawFan(k);
    shown = { index, plan: k };
    $('clock').textContent = t.toFixed(2) + ' / ' + data.end_time_s.toFixed(2) + ' s';
    let planText = 'no plan yet';
    if (k >= 0) {
      const c = candOffset[k] + planChosen[k];
      const anchor = candAnchor[c];
      const score = candScore[c];
      planText = 'plan ' + (k + 1) + ' of ' + planT.length + ' at ' + planT[k].toFixed(2) + ' s: ' + sourceNames[planSource[k]] +
        (anchor >= 0 ? ', anchor ' + anchor : '') + (Number.isFinite(score) ? ', score ' + score.toFixed(3) : '') +
        ', ' + (candOffset[k + 1] - candOffset[k]) + ' candidates';
      const png = depthOfPlan.get(k);
      if (png !== undefined) $('depth').src = 'data:image/png;base64,' + png;
    }
    $('plan').textContent = planText;
    $('speed').textContent = pathSpeed[index].toFixed(2) + ' m/s';
    $('clearance').textContent = pathClear[index].toFixed(2) + ' m';
    renderer.render(scene, camera);
    publish();
  }

  // What a test reads back: the time shown, the vehicle's drawn position, the plan, any error.
  function publish() {
    const t = pathT[shown.index];
    $('saga-state').textContent = JSON.stringify({
      ready: true, time_s: t, index: shown.index, plan: shown.plan,
      vehicle: [vehicle.position.x, vehicle.position.y, vehicle.position.z],
      source: shown.plan >= 0 ? sourceNames[planSource[shown.plan]] : null, errors,
    });
  }

  function resize() {
    const w = $('view').clientWidth, h = $('view').clientHeight;
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(1, h);
    camera.updateProjectionMatrix();
    renderer.render(scene, camera);
  }

  slider.addEventListener('input', () => show(Number(slider.value)));
  controls.addEventListener('change', () => renderer.render(scene, camera));
  window.addEventListener('resize', resize);
  let playing = false, last = 0;
  const dt = n > 1 ? (pathT[n - 1] - pathT[0]) / (n - 1) : 0.02;
  function tick(now) {
    if (!playing) return;
    const steps = Math.max(1, Math.round((now - last) / 1000 / dt));
    last = now;
    const next = Math.min(n - 1, Number(slider.value) + steps);
    slider.value = String(next);
    show(next);
    if (next >= n - 1) { playing = false; $('play').textContent = 'play'; return; }
    requestAnimationFrame(tick);
  }
  $('follow').addEventListener('change', () => {
    if ($('follow').checked) {  // close behind the vehicle, looking where it flies
      const i = shown.index;
      const v = new THREE.Vector3(...[0, 1, 2].map((a) => pathP[3 * Math.min(n - 1, i + 10) + a] - pathP[3 * i + a]));
      if (v.lengthSq() < 1e-6) v.copy(route);
      v.z = 0;
      v.normalize();
      controls.target.copy(vehicle.position);
      camera.position.copy(vehicle.position).addScaledVector(v, -8).add(new THREE.Vector3(0, 0, 5));
      controls.update();
    }
    show(shown.index);
  });
  $('play').addEventListener('click', () => {
    playing = !playing;
    $('play').textContent = playing ? 'pause' : 'play';
    if (playing) {
      if (Number(slider.value) >= n - 1) slider.value = '0';
      last = performance.now();
      requestAnimationFrame(tick);
    }
  });

  $('title').textContent = data.title;
  $('outcome').textContent = data.outcome + ' after ' + data.end_time_s.toFixed(2) + ' s';
  $('outcome').className = data.outcome === 'success' ? 'good' : 'bad';
  resize();
  // #t=SECONDS in the address: start at that time, through the slider's own handler.
  const want = /[#&]t=([0-9.]+)/.exec(location.hash);

  let index = data.collision ? n - 1 : 0;
  if (want) {
    const t = Number(want[1]);
    index = 0;
    while (index + 1 < n && pathT[index + 1] <= t + 1e-6) ++index;
  }
  slider.value = String(index);
  slider.dispatchEvent(new Event('input'));
  if (/[#&]follow=1/.test(location.hash)) {  // #follow=1: the view behind the vehicle
    $('follow').checked = true;
    $('follow').dispatchEvent(new Event('change'));
  }
}

try {
  main();
} catch (e) {
  errors.push(String(e && e.stack ? e.stack : e));
  const state = document.getElementById('saga-state');
  if (state) state.textContent = JSON.stringify({ ready: false, errors });
  throw e;
}
