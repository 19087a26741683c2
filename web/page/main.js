// The page of `mcrsim serve`: connects to /ws, draws the scene and every state, sends the operator's
// commands, and keeps the training metrics.
import { SOFTWARE_GL, View3D, meshGeometry } from './view3d.js';
import { Fluoro } from './fluoro.js';
import { Controls } from './controls.js';

const $ = id => document.getElementById(id);
const view = new View3D($('view3d'));
const fluoro = new Fluoro($('fluoro'));
let socket = null, scene = null, state = null, role = 'watch';
let pending = null;  // the latest state received, drawn at the next frame (older ones are superseded)
let lastSent = '', lastSentAt = 0;
let fluoroOn = true, contrast = false;
// Exposed for the browser test and for a look from the console.
const debug = window.mcrsim = { softwareGl: SOFTWARE_GL, states: 0, received: 0, sent: 0, scenes: 0, errors: [], fps: 0, state: null, latest: null, scene: null };

const metrics = { fluoroTime: 0, maxContact: 0, warnTime: 0, path: 0, lastT: 0, lastTip: null, resets: 0, reached: null };
function resetMetrics() { Object.assign(metrics, { fluoroTime: 0, maxContact: 0, warnTime: 0, path: 0, lastT: 0, lastTip: null, reached: null }); }

function send(msg) {
  if (!socket || socket.readyState !== 1) return;
  socket.send(JSON.stringify(msg));
  debug.sent = (debug.sent || 0) + 1;
}

const controls = new Controls({
  pause: () => send({ type: state && state.paused ? 'resume' : 'pause' }),
  reset: () => { send({ type: 'reset' }); metrics.resets += 1; },
  camera: name => view.setCamera(name),
  fluoro: () => { fluoroOn = !fluoroOn; },
  contrast: on => { contrast = on; fluoro.setContrast(on); },
});

function connect() {
  socket = new WebSocket(`ws://${location.host}/ws`);
  socket.onopen = () => { $('connection').textContent = 'connected'; };
  socket.onclose = () => { $('connection').textContent = 'disconnected, retrying…'; setTimeout(connect, 1000); };
  socket.onmessage = e => {
    const m = JSON.parse(e.data);
    if (m.type === 'state') { pending = m; debug.latest = m; debug.received = (debug.received || 0) + 1; }
    else if (m.type === 'scene') onScene(m);
    else if (m.type === 'hello' || m.type === 'role') { role = m.role; $('connection').textContent = role === 'control' ? 'in control' : 'watching (another client controls)'; }
    else if (m.type === 'error') { debug.errors.push(m.message); console.warn('mcrsim:', m.message); }
  };
}

async function onScene(m) {
  const geometry = m.mesh ? meshGeometry(await (await fetch(m.mesh.url)).arrayBuffer()) : null;
  scene = m;
  debug.scene = m;
  view.setScene(m, geometry);
  fluoro.setScene(m, geometry, view.radius);
  const select = $('scenario');
  select.innerHTML = m.scenarios.map(n => `<option${n === m.scenario ? ' selected' : ''}>${n}</option>`).join('');
  $('currents').classList.toggle('hidden', !m.emns.coils);
  $('current-bars').innerHTML = '<div></div>'.repeat(m.emns.coils);
  resetMetrics();
  state = null;
  pending = null;
  lastSent = '';
  debug.scenes += 1;
}

const fmt = (x, d = 1) => (x === null || x === undefined ? '–' : x.toFixed(d));

function onState(s) {
  if (!scene || s.generation !== scene.generation) return;
  if (!state) controls.setField(s.command.field);
  const dt = s.t - metrics.lastT;
  if (dt > 0) {
    if (fluoroOn) metrics.fluoroTime += dt;
    if (s.contact_force > scene.contact_warning) metrics.warnTime += dt;
    if (metrics.lastTip) metrics.path += Math.hypot(...s.tip.position.map((v, i) => v - metrics.lastTip[i]));
  }
  metrics.lastT = s.t;
  metrics.lastTip = s.tip.position;
  metrics.maxContact = Math.max(metrics.maxContact, s.contact_force);
  if (s.target_reached && metrics.reached === null) metrics.reached = s.t;
  state = s;
  debug.state = s;
  debug.states += 1;
  view.setState(s, Math.max(1e-6, controls.magnitude, Math.hypot(...s.field)));
  fluoro.setState(s);
  $('m-time').textContent = `${fmt(s.t)} s`;
  $('m-fluoro').textContent = `${fmt(metrics.fluoroTime)} s`;
  $('m-target').textContent = s.target_distance === null ? 'no target' : `${fmt(s.target_distance * 1000)} mm`;
  $('g-inserted').value = s.inserted_length / scene.instrument.length;
  $('m-inserted').textContent = `${fmt(s.inserted_length * 1000)} mm`;
  $('g-contact').max = 2 * scene.contact_warning;
  $('g-contact').low = 0.7 * scene.contact_warning;
  $('g-contact').high = scene.contact_warning;
  $('g-contact').value = s.contact_force;
  $('m-contact').textContent = `${fmt(s.contact_force * 1000, 0)} mN`;
  $('g-advancer').value = Math.abs(s.advancer_force);
  $('m-advancer').textContent = `${fmt(s.advancer_force * 1000, 0)} mN`;
  $('warning').classList.toggle('hidden', !(s.contact_force > scene.contact_warning));
  $('banner').classList.toggle('hidden', !s.target_reached);
  const b = s.field, bm = Math.hypot(...b);
  $('m-field').textContent = `${fmt(bm * 1000)} mT, ${fmt(Math.atan2(b[1], b[0]) * 180 / Math.PI, 0)}°, ${fmt(bm > 0 ? Math.asin(b[2] / bm) * 180 / Math.PI : 0, 0)}°`;
  if (s.currents) {
    const imax = Math.max(1e-9, ...s.currents.map(Math.abs));
    [...$('current-bars').children].forEach((el, i) => {
      el.style.height = `${(100 * Math.abs(s.currents[i])) / imax}%`;
      el.classList.toggle('neg', s.currents[i] < 0);
      el.title = `coil ${i + 1}: ${fmt(s.currents[i], 2)} A`;
    });
  }
  $('m-perf').textContent = `${fmt(s.real_time_factor, 2)} · ${fmt(s.steps_per_second, 0)} · ${fmt(s.state_rate, 0)} · ${fmt(debug.fps, 0)}`;
  $('pause').textContent = s.paused ? 'Resume' : 'Pause';
  $('record').classList.toggle('on', s.recording);
  $('record').textContent = s.recording ? 'Recording' : 'Record';
  $('fluoro-state').textContent = fluoroOn ? 'FLUORO' : 'LAST IMAGE HOLD';
  $('contrast-state').textContent = contrast ? '· CONTRAST' : '';
  if (s.failure) $('connection').textContent = `stopped: ${s.failure} (reset to go on)`;
}

// The report at the end: the metrics as JSON and the two views as one picture.
function report() {
  send({ type: 'pause' });
  const r = {
    scene: scene && scene.scenario, simulated_time: state && state.t, fluoroscopy_time: metrics.fluoroTime,
    target: scene && scene.target && scene.target.name, target_reached: !!(state && state.target_reached),
    time_to_target: metrics.reached, final_target_distance: state && state.target_distance,
    max_contact_force: metrics.maxContact, time_above_contact_warning: metrics.warnTime, contact_warning: scene && scene.contact_warning,
    tip_path_length: metrics.path, inserted_length: state && state.inserted_length, resets: metrics.resets,
    date: new Date().toISOString(),
  };
  const download = (url, name) => { const a = document.createElement('a'); a.href = url; a.download = name; a.click(); };
  download(URL.createObjectURL(new Blob([JSON.stringify(r, null, 2)], { type: 'application/json' })), 'mcrsim-report.json');
  const a = view.renderer.domElement, f = fluoro.renderer.domElement;
  const c = document.createElement('canvas');
  c.width = a.width + a.height;
  c.height = a.height;
  const g = c.getContext('2d');
  g.drawImage(a, 0, 0);
  g.drawImage(f, a.width, 0, a.height, a.height);
  g.fillStyle = '#fff';
  g.font = `${Math.round(a.height / 30)}px sans-serif`;
  g.fillText(`${r.scene}: ${r.target_reached ? 'target reached at ' + fmt(r.time_to_target) + ' s' : 'target not reached'}, fluoroscopy ${fmt(r.fluoroscopy_time)} s, max contact ${fmt(r.max_contact_force * 1000, 0)} mN`, 12, a.height / 20);
  download(c.toDataURL('image/png'), 'mcrsim-report.png');
  debug.report = r;
  return r;
}

$('pause').onclick = () => send({ type: state && state.paused ? 'resume' : 'pause' });
$('reset').onclick = () => { send({ type: 'reset' }); metrics.resets += 1; };
$('record').onclick = () => send({ type: 'record', on: !(state && state.recording) });
$('speed').onchange = e => send({ type: 'speed', factor: Number(e.target.value) });
$('scenario').onchange = e => send({ type: 'scenario', name: e.target.value });
$('report').onclick = report;
for (const b of document.querySelectorAll('[data-camera]')) b.onclick = () => view.setCamera(b.dataset.camera);

// Inputs and commands on a timer of their own (30 Hz), so that steering does not depend on the frame rate.
let previous = performance.now();
setInterval(() => {
  const now = performance.now();
  const dt = Math.min(0.25, (now - previous) / 1000);
  previous = now;
  controls.update(dt);
  if (state && role === 'control') {
    const msg = { type: 'command', field: controls.field(), insertion_speed: controls.speed };
    const text = JSON.stringify(msg);
    if (text !== lastSent || now - lastSentAt > 1000) { send(msg); lastSent = text; lastSentAt = now; }
  }
  $('gamepad').textContent = controls.padName ? `gamepad: ${controls.padName}` : 'no gamepad (press a button on it to connect)';
}, 33);

// Drawing: the 3-D view every frame, the fluoroscopy view pulsed at 15 images per second (as pulsed
// fluoroscopy does), or not at all while it is off (last image hold).
let frames = 0, fpsFrom = performance.now(), lastPulse = 0;
function frame(now) {
  if (pending) { const s = pending; pending = null; onState(s); }
  view.render();
  if (fluoroOn && now - lastPulse >= 1000 / 15) { fluoro.render(); lastPulse = now; }
  frames += 1;
  if (now - fpsFrom >= 1000) { debug.fps = (frames * 1000) / (now - fpsFrom); frames = 0; fpsFrom = now; }
  requestAnimationFrame(frame);
}
connect();
requestAnimationFrame(frame);
