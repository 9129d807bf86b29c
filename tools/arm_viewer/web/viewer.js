// The viewer page: draws what the bridge (arm-viewer) sends over /ws and sends the controls
// back. The bridge does the work (decoding, forward kinematics, the replay clock); this file
// only draws: three.js for the arm, uPlot for the plots. window.armViewer exposes what was
// drawn last, for the browser tests (tests/viewer).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import uPlot from '/lib/uplot/uPlot.esm.js';

const $ = (id) => document.getElementById(id);
const viewer = (window.armViewer = {
  mode: null, hello: null, state: null, drawn: null, status: null, lyapunov: null,
  replay: null, replies: [], framesDrawn: 0, statesSeen: 0, obstacles: [], contactsDrawn: [],
});

// ---- messages on the page ------------------------------------------------------------------
function note(text, isError = false) {
  const li = document.createElement('li');
  li.textContent = `${new Date().toLocaleTimeString()} ${text}`;
  if (isError) li.className = 'error';
  const list = $('messages');
  list.prepend(li);
  while (list.children.length > 100) list.lastChild.remove();
}
// Times print with fixed decimals; values with significant digits, small and large ones in
// exponent notation (1.2e-5, not 0.0000), so that a value near zero is never shown as 0.
const fmt = (x, d = 4) => (x === null || x === undefined || Number.isNaN(x) ? '-' : Number(x).toFixed(d));
function num(x, digits = 3) {
  if (x === null || x === undefined || Number.isNaN(Number(x))) return '-';
  x = Number(x);
  if (x === 0 || !Number.isFinite(x)) return String(x);
  const a = Math.abs(x);
  if (a < 1e-3 || a >= 1e5) return x.toExponential(digits - 1).replace(/\.?0+e/, 'e').replace('e+', 'e');
  return String(Number(x.toPrecision(digits)));
}
// A gain from the bridge's status (gains_json): a scalar, a vector, diag(..) or [[..], ..].
function gainText(g) {
  const list = (v) => v.map((x) => num(x)).join(', ');
  if (g.shape === 'scalar') return `${g.name}=${num(g.values[0])}`;
  if (g.shape === 'vector') return `${g.name}=[${list(g.values)}]`;
  if (g.shape === 'diagonal') return `${g.name}=diag(${list(g.values)})`;
  return `${g.name}=[${g.values.map((row) => `[${list(row)}]`).join(', ')}]`;
}
viewer.num = num;            // for the browser tests
viewer.gainText = gainText;

// ---- 3D view ---------------------------------------------------------------------------------
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xffffff);
const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 50);
camera.up.set(0, 0, 1);  // the robot's base frame has z up
camera.position.set(1.6, -1.6, 1.2);
scene.add(new THREE.HemisphereLight(0xffffff, 0x888888, 2.0));
const sun = new THREE.DirectionalLight(0xffffff, 1.5);
sun.position.set(2, -1, 3);
scene.add(sun);
const grid = new THREE.GridHelper(2, 20, 0x999999, 0xdddddd);
grid.rotation.x = Math.PI / 2;  // into the xy plane
scene.add(grid);
scene.add(new THREE.AxesHelper(0.2));

let renderer = null;
let controls = null;
try {
  renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  $('view').appendChild(renderer.domElement);
  controls = new OrbitControls(camera, renderer.domElement);
  controls.target.set(0, 0, 0.3);
} catch (e) {
  note(`no WebGL in this browser (${e.message}); the arm is not drawn, the plots are`, true);
}
function resize() {
  const el = $('view');
  const w = el.clientWidth, h = el.clientHeight;
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  if (renderer) renderer.setSize(w, h);
}
window.addEventListener('resize', resize);
resize();

const linkMaterial = new THREE.MeshStandardMaterial({ color: 0x546e7a, metalness: 0.2, roughness: 0.6 });
const jointMaterial = new THREE.MeshStandardMaterial({ color: 0xff8f00 });
const shapeMaterial = new THREE.MeshStandardMaterial({ color: 0x90a4ae, transparent: true, opacity: 0.35 });
const visualMaterial = new THREE.MeshStandardMaterial({ color: 0xb0bec5, metalness: 0.1, roughness: 0.7 });
const obstacleMaterial = new THREE.MeshStandardMaterial({ color: 0xc62828, transparent: true, opacity: 0.5 });
const goalMaterial = new THREE.MeshStandardMaterial({ color: 0x2e7d32 });
const arm = { root: new THREE.Group(), bodies: [], links: [], joints: [], ee: null, parents: [] };
scene.add(arm.root);
const taskGroup = new THREE.Group();
scene.add(taskGroup);
const contactGroup = new THREE.Group();  // the plant's contact points and force arrows
scene.add(contactGroup);
const contactMaterial = new THREE.MeshStandardMaterial({ color: 0xffd600 });
const contactPoint = new THREE.SphereGeometry(0.008, 12, 8);
let pathLine = null;

function shapeMesh(s, material) {
  let g;
  if (s.kind === 'box') g = new THREE.BoxGeometry(s.size[0], s.size[1], s.size[2]);
  else if (s.kind === 'cylinder') {
    g = new THREE.CylinderGeometry(s.size[0], s.size[0], s.size[1], 20);
    g.rotateX(Math.PI / 2);  // three's cylinders run along y; the model's along z
  } else if (s.kind === 'mesh') {
    // A collision hull or a visual mesh: the bridge's vertices (body frame units, m) and triangles.
    g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(s.vertices, 3));
    g.setIndex(s.triangles);
    g.computeVertexNormals();
  } else g = new THREE.SphereGeometry(s.size[0], 20, 12);
  const m = new THREE.Mesh(g, material);
  if (s.pose) {
    m.position.set(s.pose[0], s.pose[1], s.pose[2]);
    m.quaternion.set(s.pose[4], s.pose[5], s.pose[6], s.pose[3]);
  }
  return m;
}

function buildArm(robot) {
  arm.root.clear();
  arm.bodies = []; arm.links = []; arm.joints = []; arm.parents = [];
  if (!robot) return;
  for (const s of robot.base_shapes) arm.root.add(shapeMesh(s, shapeMaterial));
  for (const s of robot.base_visual_meshes || []) arm.root.add(shapeMesh(s, visualMaterial));
  const linkGeometry = new THREE.CylinderGeometry(0.02, 0.02, 1, 12);
  const jointGeometry = new THREE.SphereGeometry(0.035, 16, 10);
  for (const b of robot.bodies) {
    const group = new THREE.Group();
    for (const s of b.shapes) group.add(shapeMesh(s, shapeMaterial));
    for (const s of b.visual_meshes || []) group.add(shapeMesh(s, visualMaterial));
    group.add(new THREE.Mesh(jointGeometry, jointMaterial));
    arm.root.add(group);
    arm.bodies.push(group);
    const link = new THREE.Mesh(linkGeometry, linkMaterial);
    arm.root.add(link);
    arm.links.push(link);
    arm.parents.push(b.parent);
  }
  arm.ee = new THREE.AxesHelper(0.08);
  arm.root.add(arm.ee);
}

const yAxis = new THREE.Vector3(0, 1, 0);
// frames: [x, y, z, qw, qx, qy, qz] of every body, then the end effector (from the bridge).
function applyFrames(frames) {
  if (!frames || frames.length !== arm.bodies.length + 1) return false;
  const origin = (i) => (i < 0 ? new THREE.Vector3(0, 0, 0) : new THREE.Vector3(frames[i][0], frames[i][1], frames[i][2]));
  arm.bodies.forEach((g, i) => {
    const f = frames[i];
    g.position.set(f[0], f[1], f[2]);
    g.quaternion.set(f[4], f[5], f[6], f[3]);
    // The link: a rod from the parent's frame origin to this body's.
    const a = origin(arm.parents[i]), b = origin(i);
    const d = b.clone().sub(a);
    const link = arm.links[i];
    link.visible = d.length() > 1e-6;
    if (link.visible) {
      link.position.copy(a.clone().add(b).multiplyScalar(0.5));
      link.scale.set(1, d.length(), 1);
      link.quaternion.setFromUnitVectors(yAxis, d.normalize());
    }
  });
  const e = frames[frames.length - 1];
  arm.ee.position.set(e[0], e[1], e[2]);
  arm.ee.quaternion.set(e[4], e[5], e[6], e[3]);
  return true;
}

// Once per robot: look at the arm from a distance that fits its reach.
function fitCamera(frames) {
  const reach = Math.max(0.2, ...frames.map((f) => Math.hypot(f[0], f[1], f[2])));
  camera.position.set(2.2 * reach, -2.2 * reach, 1.6 * reach);
  if (controls) controls.target.set(0, 0, 0.3 * reach);
  viewer.fitted = true;
}

function drawTask(m) {
  taskGroup.clear();
  if (m.goal_position) {
    const g = new THREE.Mesh(new THREE.SphereGeometry(0.025, 16, 10), goalMaterial);
    g.position.set(...m.goal_position);
    taskGroup.add(g);
  }
  for (const o of m.obstacles) {
    const kind = o.shape;
    const size = kind === 'box' ? o.dims : kind === 'cylinder' ? [o.dims[0], o.dims[1], 0] : [o.dims[0], 0, 0];
    taskGroup.add(shapeMesh({ kind, size, pose: [...o.position, ...o.quaternion] }, obstacleMaterial));
  }
}

// Each contact of the state: a yellow dot on the link's surface and an arrow along the force on
// the link, 0.05 m per decade of newtons (0.015 m at 1 N, 0.1 m at 100 N, at most 0.3 m).
function drawContacts(contacts) {
  contactGroup.clear();
  viewer.contactsDrawn = [];
  for (const c of contacts || []) {
    const at = new THREE.Vector3(...c.position);
    const dot = new THREE.Mesh(contactPoint, contactMaterial);
    dot.position.copy(at);
    contactGroup.add(dot);
    const f = new THREE.Vector3(...c.force);
    const newtons = f.length();
    const length = Math.min(0.3, 0.05 * Math.log10(1 + newtons));
    if (newtons > 0 && length > 1e-4) {
      contactGroup.add(new THREE.ArrowHelper(f.clone().normalize(), at, length, 0xff6f00, 0.4 * Math.min(length, 0.05), 0.25 * Math.min(length, 0.05)));
    }
    viewer.contactsDrawn.push({ position: c.position.slice(), force: c.force.slice(), length });
  }
}

function drawPath(m) {
  if (pathLine) scene.remove(pathLine);
  pathLine = null;
  if (!m.ee_path || m.ee_path.length < 2) return;
  const geometry = new THREE.BufferGeometry().setFromPoints(m.ee_path.map((p) => new THREE.Vector3(...p)));
  pathLine = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: 0x1565c0 }));
  scene.add(pathLine);
}

function renderLoop() {
  if (renderer) {
    controls.update();
    renderer.render(scene, camera);
    viewer.framesDrawn++;
  }
  requestAnimationFrame(renderLoop);
}
requestAnimationFrame(renderLoop);

// ---- plots -----------------------------------------------------------------------------------
const WINDOW = 10;  // [s sim] shown
const palette = ['#1565c0', '#c62828', '#2e7d32', '#6a1b9a', '#ef6c00', '#00838f', '#4e342e', '#ad1457'];
class Plot {
  constructor(title, yLabel, names, dashed = []) {
    this.el = document.createElement('div');
    this.el.className = 'plot';
    $('plots').appendChild(this.el);
    this.data = [[], ...names.map(() => [])];
    const series = [{}, ...names.map((n, i) => ({ label: n, stroke: palette[i % palette.length], dash: dashed.includes(i) ? [6, 4] : undefined, spanGaps: false }))];
    // Both axes with ticks and labels; tick values in significant digits (see num).
    const ticks = (u, splits) => splits.map((x) => num(x));
    const axes = [
      { label: 't [s sim]', labelSize: 18, size: 34, values: ticks },
      { label: yLabel, labelSize: 18, size: 56, values: ticks },
    ];
    const width = Math.max(320, $('plots').clientWidth - 16);  // the column's width
    this.plot = new uPlot({ title, width, height: 190, series, axes, scales: { x: { time: false } }, legend: { live: false } }, this.data, this.el);
  }
  clear() { this.data.forEach((a) => (a.length = 0)); }
  push(t, values) {
    const x = this.data[0];
    if (x.length && t < x[x.length - 1]) this.clear();  // time went back: a reset or a seek
    x.push(t);
    values.forEach((v, i) => this.data[i + 1].push(v === null || v === undefined ? null : v));
    while (x.length && x[0] < t - WINDOW) this.data.forEach((a) => a.shift());
  }
  redraw() { this.plot.setData(this.data); }
  destroy() { this.plot.destroy(); this.el.remove(); }
}
let plots = null;
function makePlots(dof, names) {
  if (plots) Object.values(plots).forEach((p) => p.destroy());
  const joints = names && names.length === dof ? names : Array.from({ length: dof }, (_, i) => `q${i + 1}`);
  plots = {
    error: new Plot('joint error q - q_d', 'rad', joints),
    torque: new Plot('torque applied', 'N m', joints),
    v: new Plot('V (Lyapunov function)', 'V', ['V']),
    vdot: new Plot("V' (rate of V)", 'V unit/s', ["V' measured", "V' predicted", 'tolerance'], [1, 2]),
    envelope: new Plot('|e| and its predicted envelope', 'rad', ['|e|', 'bound', 'ultimate bound'], [1, 2]),
  };
}
let redrawPending = false;
function scheduleRedraw() {
  if (redrawPending || !plots) return;
  redrawPending = true;
  setTimeout(() => { redrawPending = false; Object.values(plots).forEach((p) => p.redraw()); }, 100);
}
function plotState(s) {
  if (!plots) makePlots(s.q.length, s.joint_names);
  plots.error.push(s.t, s.joint_error || s.q.map(() => null));
  plots.torque.push(s.t, s.tau_applied);
}
function plotReport(l) {
  if (!plots || l.t === undefined) return;
  plots.v.push(l.t, [l.v]);
  plots.vdot.push(l.t, [l.vdot_measured, l.vdot_predicted, l.vdot_tolerance]);
  plots.envelope.push(l.t, [l.error_norm, l.error_bound, l.ultimate_bound]);
}
function clearPlots() { if (plots) Object.values(plots).forEach((p) => p.clear()); }
// What a plot holds now ([t[], series 1[], ...]), for the browser tests.
viewer.plotted = (name) => (plots && plots[name] ? plots[name].data.map((a) => a.slice()) : null);
// Every plot's axes as drawn last: {plot: [{label, ticks: [tick text, ..]}, ..]}.
viewer.axes = () => Object.fromEntries(Object.entries(plots || {}).map(([name, p]) => [name,
  p.plot.axes.map((x) => ({ label: x.label, ticks: (x._values || []).map(String) }))]));

// ---- what the bridge sends -------------------------------------------------------------------
function showState(s) {
  viewer.state = s;
  viewer.statesSeen++;
  $('state-t').textContent = fmt(s.t, 6);
  $('state-q').textContent = `[${s.q.map((x) => num(x, 6)).join(', ')}] rad`;
  const drawn = applyFrames(s.frames);
  if (drawn && !viewer.fitted) fitCamera(s.frames);
  viewer.drawn = { t: s.t, q: s.q.slice(), seq: s.seq, frames: drawn ? s.frames : null };
  $('status-watchdog').textContent = `${s.watchdog ? 'FALLBACK (commands stale)' : 'ok'}; trips ${s.watchdog_trips}; commands applied ${s.commands_applied}, refused ${s.commands_refused}`;
  $('status-watchdog').className = s.watchdog ? 'warn' : '';
  $('status-flags').textContent = s.flags.length ? s.flags.join(' | ') : 'none';
  $('status-plant').textContent = `session nonce ${s.session_nonce}`;  // hex: 64 bits
  const contacts = s.contacts || [];
  drawContacts(contacts);
  $('status-contacts').textContent = contacts.length
    ? `${contacts.length}: ${contacts.map((c) => `link ${c.link} on ${c.other_kind}${c.other_kind === 'base' ? '' : ' ' + c.other} ${num(c.normal_force)} N, depth ${num(c.depth)} m`).join('; ')}`
    : 'none';
  plotState(s);
  scheduleRedraw();
}

function showStatus(c) {
  viewer.status = c;
  $('status-law').textContent = c.law || 'none';
  $('status-lifecycle').textContent = c.lifecycle + (c.note ? ` (${c.note})` : '');
  $('status-params').textContent = (c.gains || []).map(gainText).join(' ') || '-';
  followActiveLaw(c.law);
  $('status-guard').textContent = c.guard === 'TRIPPED'
    ? `TRIPPED at t = ${fmt(c.guard_trip_t, 4)} s, ${c.guard_law} holds the arm: ${c.guard_reason}`
    : (c.guard === 'watching' ? `watching (${c.guard_law} if it trips)` : c.guard || 'off');
  $('status-guard').className = c.guard === 'TRIPPED' ? 'warn' : '';
  $('status-swaps').textContent = String(c.swaps);
  $('status-refused').textContent = `${c.refused} selections${c.last_refusal_reason ? ` (last: ${c.last_refusal_reason})` : ''}; inputs refused ${c.inputs_refused}`;
  const ours = viewer.hello && c.last_request_sender_id === viewer.hello.session ? ' (from this page)' : '';
  $('status-request').textContent = c.last_request_id ? `${c.last_request_id} ${c.last_request_result}${ours}` : 'none';
}

function showReport(l) {
  viewer.lyapunov = l;
  $('status-certificate').textContent = `${l.certificate} (${l.law}, ${l.citation}); V = ${num(l.v, 4)} ${l.v_unit}${l.reason ? '; ' + l.reason : ''}`;
  $('status-certificate').className = l.certificate === 'VIOLATED' ? 'warn' : '';
  plotReport(l);
  scheduleRedraw();
}

function showReplay(r) {
  viewer.replay = r;
  $('replay-t').textContent = fmt(r.t, 4);
  $('replay-range').textContent = `${fmt(r.start, 3)} .. ${fmt(r.end, 3)} s (${r.playing ? 'playing' : 'paused'}, x${r.speed})`;
  const slider = $('replay-slider');
  slider.min = r.start; slider.max = r.end;
  if (document.activeElement !== slider) slider.value = r.t;
}

function showHello(h) {
  viewer.hello = h;
  viewer.mode = h.mode;
  $('title').textContent = h.mode === 'live' ? `live: ${h.prefix}` : `replay: ${h.log} (${h.prefix})`;
  // What ran, from the log's provenance (a replay of a log the launcher wrote).
  const p = h.provenance;
  $('provenance').textContent = p
    ? `scenario ${p.scenario}, robot ${p.robot}${p.actuators_assumed ? ' (actuator data ASSUMED)' : ''}, lyapunov-arm ${p.version} (${p.revision.slice(0, 12)})`
    : '';
  $('provenance').title = p ? `${p.scenario_path} (sha256 ${p.scenario_sha256})\n${p.robot_path} (sha256 ${p.robot_sha256})\n${p.run_mode}` : '';
  $('live-controls').hidden = h.mode !== 'live';
  $('replay-controls').hidden = h.mode !== 'replay';
  buildArm(h.robot);
  viewer.fitted = false;
  plots = null;
  $('plots').replaceChildren();
  if (h.robot) makePlots(h.robot.dof, h.robot.bodies.map((b) => b.joint));
  const select = $('law-select');
  select.replaceChildren(...h.laws.map((l) => new Option(l.name, l.name)));
  lawPicked = false;
  followedLaw = null;
  followActiveLaw(viewer.status && viewer.status.law);
  showGains();
}

function handle(m) {
  switch (m.type) {
    case 'batch': m.items.forEach(handle); break;
    case 'hello': showHello(m); break;
    case 'state': showState(m); break;
    case 'lyapunov': showReport(m); break;
    case 'status': showStatus(m); break;
    case 'task': drawTask(m); break;
    case 'trajectory': drawPath(m); break;
    case 'plan_status':
      $('status-plan').textContent = `${m.method}: ${m.result}${m.reason ? ' (' + m.reason + ')' : ''}`;
      break;
    case 'refusal': note(`${m.node} refused ${m.type_name} on ${m.channel}: ${m.field ? m.field + ': ' : ''}${m.reason}`, true); break;
    case 'reply':
      viewer.replies.push(m);
      if (m.ok) note(`${m.cmd}: sent${m.request_id ? ' (request ' + m.request_id + ')' : ''}`);
      else note(`${m.cmd || 'command'} refused by the bridge: ${m.error}`, true);
      break;
    case 'replay': showReplay(m); break;
    case 'reset': clearPlots(); break;
    case 'history':
      clearPlots();
      if (m.states.length && !plots) makePlots(m.states[0].q.length, m.states[0].joint_names);
      m.states.forEach(plotState);
      m.lyapunov.forEach(plotReport);
      scheduleRedraw();
      break;
    case 'bridge':
      $('status-bridge').textContent = `bad inputs ${m.bad_inputs}, malformed messages ${m.malformed}, commands sent ${m.commands_sent}, pages ${m.clients}`;
      break;
    case 'error': note(m.error, true); break;
    default: break;
  }
}

// ---- the connection ---------------------------------------------------------------------------
let ws = null;
let nextId = 1;
function connect() {
  ws = new WebSocket(`ws://${location.host}/ws`);
  ws.onopen = () => { $('connection').textContent = 'connected'; $('connection').className = 'ok'; };
  ws.onclose = () => {
    $('connection').textContent = 'disconnected'; $('connection').className = 'bad';
    setTimeout(connect, 1000);
  };
  ws.onmessage = (e) => {
    try { handle(JSON.parse(e.data)); } catch (err) { note(`bad message from the bridge: ${err.message}`, true); }
  };
}
function send(cmd) {
  cmd.id = nextId++;
  if (!ws || ws.readyState !== WebSocket.OPEN) { note('not connected', true); return null; }
  ws.send(JSON.stringify(cmd));
  return cmd.id;
}
viewer.send = send;  // for the tests' bad-input check
connect();

// ---- controls ----------------------------------------------------------------------------------
function showGains() {
  const law = viewer.hello && viewer.hello.laws.find((l) => l.name === $('law-select').value);
  const box = $('gains');
  box.replaceChildren();
  $('law-equation').textContent = law ? `${law.equation}: ${law.description}` : '';
  if (!law) return;
  // The active law's form starts from the values in use (so Update gains changes only what is
  // edited); another law's from its defaults.
  const inUse = viewer.status && viewer.status.law === law.name ? viewer.status.gains || [] : [];
  for (const p of law.params) {
    const label = document.createElement('label');
    label.title = `${p.description} (${p.shape}: one value, or a comma-separated list: per joint, ` +
      `a matrix's diagonal or its rows; range ${p.lower} .. ${p.upper})`;
    label.append(`${p.name} [${p.unit}] `);
    const input = document.createElement('input');
    input.type = 'text';
    const current = inUse.find((g) => g.name === p.name);
    input.value = current ? gainInput(current) : String(p.default);
    input.style.width = `${Math.min(40, Math.max(6, input.value.length + 1))}ch`;  // a list shows whole
    input.dataset.gain = p.name;
    label.append(input);
    box.append(label);
  }
}
// The selector shows the active law, its form the gains in use: on the first status, and
// whenever the active law changes (a swap from anywhere). A law picked on the page stays
// picked, and typed gains stay, until then.
let lawPicked = false;
let followedLaw = null;
function followActiveLaw(law) {
  const select = $('law-select');
  if (!law || ![...select.options].some((o) => o.value === law)) return;
  if (lawPicked && law === followedLaw) return;
  if (law === followedLaw && select.value === law) return;  // the inputs may be being edited
  followedLaw = law;
  lawPicked = false;
  select.value = law;
  showGains();
}
// A gain in use as the form's text: one value when every entry is the same (the law
// broadcasts it), else the list (full precision: it is sent back as typed).
function gainInput(g) {
  const flat = g.values.flat();
  return flat.every((x) => x === flat[0]) ? String(flat[0]) : flat.map(String).join(', ');
}
$('law-select').addEventListener('change', () => { lawPicked = true; showGains(); });
function gains() {
  const out = {};
  for (const input of $('gains').querySelectorAll('input[data-gain]')) {
    // NaN -> null: the bridge refuses it. A comma-separated list goes as a list.
    const parts = input.value.split(',').map((x) => x.trim());
    if (input.value.trim() !== '') out[input.dataset.gain] = parts.length > 1 ? parts.map(Number) : Number(parts[0]);
  }
  return out;
}
const select = (action) => send({ cmd: 'select', action, law: $('law-select').value, gains: gains() });
$('law-apply').onclick = () => select('select');
$('law-validate').onclick = () => select('validate');
$('law-update').onclick = () => select('update');
$('law-deactivate').onclick = () => send({ cmd: 'select', action: 'deactivate' });

const goalPosition = () => ['goal-x', 'goal-y', 'goal-z'].map((id) => Number($(id).value));
const sendGoal = () => send({ cmd: 'goal', position: goalPosition(), method: $('goal-method').value, obstacles: viewer.obstacles });
$('goal-send').onclick = sendGoal;
$('obstacle-add').onclick = () => {
  viewer.obstacles.push({
    shape: $('obstacle-shape').value,
    position: ['obstacle-x', 'obstacle-y', 'obstacle-z'].map((id) => Number($(id).value)),
    dims: $('obstacle-dims').value.split(',').map(Number),
  });
  sendGoal();  // the planner's obstacles are replaced by each request's
};
$('obstacle-clear').onclick = () => { viewer.obstacles = []; sendGoal(); };
$('set-point-send').onclick = () => send({ cmd: 'set_point', q: $('set-point-q').value.split(',').map(Number) });
$('sim-pause').onclick = () => send({ cmd: 'pause' });
$('sim-resume').onclick = () => send({ cmd: 'resume' });
$('sim-step').onclick = () => send({ cmd: 'step', n: Number($('sim-step-n').value) });
$('sim-reset').onclick = () => send({ cmd: 'reset' });

$('replay-play').onclick = () => send({ cmd: 'play' });
$('replay-pause').onclick = () => send({ cmd: 'pause' });
$('replay-speed').onchange = () => send({ cmd: 'speed', value: Number($('replay-speed').value) });
$('replay-step').onclick = () => send({ cmd: 'step', n: Number($('replay-step-n').value) });
$('seek-button').onclick = () => send({ cmd: 'seek', t: Number($('seek-t').value) });
$('replay-slider').onchange = () => send({ cmd: 'seek', t: Number($('replay-slider').value) });
