// The page of `tabby edit`: it draws the model and the server's suggestions and sends edits
// of the demonstration. It computes nothing of the pipeline: every unit, region and dropped
// unit drawn here comes from POST suggest, which runs the code of `tabby suggest`.
//
// window.tabby, for tests and scripts (see the README's editor section):
//   placeAt([x, y, z]) -> Promise   a unit at that model-frame point, as a click there would;
//                                   resolves once the new plan is drawn
//   state()            -> object    the hints, and the suggestion's unit, region and dropped counts
//   moveTo(k, [x, y, z]) -> Promise demonstrated unit k moved there, as dragging it would
//   idle()             -> Promise   resolves once the last edit's dropped units are known
//   save()             -> Promise   as the Save button; resolves once written
//   apply()            -> Promise   as the Apply button; resolves with the report
//   uploadSvg(text)    -> Promise   an SVG unit uploaded, as the shape picker's "SVG file…"
//   screenOf([x, y, z]) -> [x, y]   the client pixel where a model-frame point is drawn
//                                   (for driving the brush with real pointer events)
//   select(k)          -> boolean   demonstrated unit k selected, its handles shown
//   handles(deg, f)    -> object    the handles' pixels, and where to drag them to turn the
//                                   selected unit by deg and scale it by f

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { Brush, addStroke, clearPaint } from './paint.js';
import { decodeMesh } from './wire.js';
import { pickerOf, shapeOf, uploadSvg } from './shape.js';
import { SuggestionView, decodeSuggestion, serverTiming } from './suggestion.js';
import { Handles } from './handles.js';
import { addModel, modelOf } from './view.js';

const statusLine = document.getElementById('status');
const view = document.getElementById('view');


// ---- the scene ----------------------------------------------------------------------------
// No multisampling, and Lambert shading: in software rendering (SwiftShader) both cut the cost
// of a frame several times over; the region is drawn instead of (not over) its faces.
const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f3ef);
const camera = new THREE.PerspectiveCamera(40, 1, 0.1, 1e6);
camera.up.set(0, 0, 1);
const controls = new OrbitControls(camera, renderer.domElement);
scene.add(new THREE.HemisphereLight(0xffffff, 0x606060, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.4);
scene.add(sun);
const overlay = new THREE.Group();
scene.add(overlay);
const strokes = new THREE.Group(); // the brush strokes of the hints (paint.js)
scene.add(strokes);
const handles = new Handles(scene); // the selected unit's rotate and scale handles

let frames = 0;
function render() {
  sun.position.copy(camera.position);
  renderer.render(scene, camera);
  frames += 1;
}
controls.addEventListener('change', render);
function resize() {
  renderer.setSize(view.clientWidth, view.clientHeight);
  camera.aspect = view.clientWidth / Math.max(1, view.clientHeight);
  camera.updateProjectionMatrix();
  render();
}
window.addEventListener('resize', resize);

// ---- the model ----------------------------------------------------------------------------
const shown = []; // per object: { group, mesh, geometry, region }
const view3 = new SuggestionView(overlay, shown);
function addObjects(objects) {
  const { box, added } = addModel(scene, objects);
  shown.push(...added);
  return box;
}

let modelBox = new THREE.Box3();
function fit() {
  const sphere = modelBox.getBoundingSphere(new THREE.Sphere());
  const distance = 1.15 * sphere.radius / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2));
  const direction = new THREE.Vector3(1, -1.4, 0.9).normalize();
  camera.position.copy(sphere.center).addScaledVector(direction, distance);
  camera.near = distance / 100;
  camera.far = distance * 100;
  camera.updateProjectionMatrix();
  controls.target.copy(sphere.center);
  controls.update();
  render();
}

// ---- the hints and their history ----------------------------------------------------------
let session = null;
let hints = null;
let pointScale = 1; // hints length per model length
const history = { done: [], undone: [] };
let selected = null; // index of the selected demonstrated unit

function texture() { return hints.textures[0]; }
function newHints() {
  return {
    version: 1, units: 'mm',
    textures: [{
      element: { shape: { circle: { diameter: 4 } }, kind: 'bump', depth: 0.8, profile: 'flat' },
      demonstration: [], region: 'auto',
    }],
  };
}

/** Records the current hints for undo. */
function remember() {
  history.done.push(JSON.stringify(hints));
  history.undone.length = 0;
}
/** Records the current hints, applies `change` to them, and asks for a suggestion. */
function edit(change) {
  remember();
  change(texture());
  return suggest();
}
function undo() {
  if (!history.done.length) return Promise.resolve();
  history.undone.push(JSON.stringify(hints));
  hints = JSON.parse(history.done.pop());
  selected = null;
  syncControls();
  return suggest();
}
function redo() {
  if (!history.undone.length) return Promise.resolve();
  history.done.push(JSON.stringify(hints));
  hints = JSON.parse(history.undone.pop());
  syncControls();
  return suggest();
}

// ---- the element controls -----------------------------------------------------------------
const inputs = Object.fromEntries(['shape', 'size', 'kind', 'depth', 'profile', 'pattern']
  .map((id) => [id, document.getElementById(id)]));

function syncControls() {
  const e = texture().element;
  const picked = pickerOf(e.shape);
  if (picked) [inputs.shape.value, inputs.size.value] = [picked.name, picked.size];
  inputs.kind.value = e.kind ?? 'bump';
  inputs.depth.value = e.depth ?? 1;
  inputs.profile.value = e.profile ?? 'flat';
  inputs.pattern.value = typeof texture().pattern === 'string' ? texture().pattern : 'auto';
}
// An SVG unit: the uploaded file (the picker asks for one the first time).
const svgPicker = document.getElementById('svg-file');
const svgOf = () => texture().element.shape.svg?.file ?? svgPicker.dataset.uploaded;
for (const id of ['shape', 'size']) {
  inputs[id].addEventListener('change', () => {
    if (inputs.shape.value === 'svg' && !svgOf()) return svgPicker.click();
    return edit((t) => { t.element.shape = shapeOf(inputs.shape.value, Number(inputs.size.value), svgOf()); });
  });
}
/** Uploads an SVG's text and makes it the unit; resolves once suggested. */
async function useSvg(text) {
  const file = await uploadSvg(text).catch((e) => { show(e.message, true); syncControls(); throw e; });
  svgPicker.dataset.uploaded = file;
  inputs.shape.value = 'svg';
  return edit((t) => { t.element.shape = shapeOf('svg', Number(inputs.size.value), file); });
}
svgPicker.addEventListener('cancel', syncControls);
svgPicker.addEventListener('change', async () => {
  const chosen = svgPicker.files[0];
  svgPicker.value = '';
  if (chosen) useSvg(await chosen.text()).catch(() => {});
});
for (const id of ['kind', 'depth', 'profile']) {
  inputs[id].addEventListener('change', () => edit((t) => {
    t.element[id] = id === 'depth' ? Number(inputs.depth.value) : inputs[id].value;
  }));
}
inputs.pattern.addEventListener('change', () => edit((t) => {
  if (inputs.pattern.value === 'auto') delete t.pattern; else t.pattern = inputs.pattern.value;
}));

// ---- placing units ------------------------------------------------------------------------
function round(x) { return Math.round(x * 1e4) / 1e4; }

/** A unit at `point` (model frame of object `k`): the first, or a copy of the last. */
function placeUnit(point, k = 0) {
  return edit((t) => {
    if (shown.length > 1 && !shown[k].label.startsWith('#')) t.object = shown[k].label;
    t.demonstration.push({ at: point.map((x) => round(x * pointScale)) });
    selected = t.demonstration.length - 1;
  });
}
/** Sets demonstrated unit `u`'s rotation and scale, leaving out the defaults. */
function setTransform(u, rotation, scale) {
  rotation = round(rotation);
  scale = round(scale);
  if (rotation) u.rotation = rotation; else delete u.rotation;
  if (scale !== 1) u.scale = scale; else delete u.scale;
}
/** Turns (by `degrees`) or scales (by `factor`) the selected demonstrated unit, or the last. */
function transformUnit(degrees, factor) {
  const d = texture().demonstration;
  if (!d.length) return Promise.resolve();
  const k = selected ?? d.length - 1;
  return edit((t) => {
    const u = t.demonstration[k];
    setTransform(u, (u.rotation ?? 0) + degrees, (u.scale ?? 1) * factor);
  });
}
/** Shows the handles on the selected demonstrated unit as last drawn (none if none). */
function showHandles() {
  if (handles.drag) return;
  handles.show(view3.marks.find((m) => m.k === selected) ?? null);
}
function deleteUnit() {
  const d = texture().demonstration;
  if (!d.length) return Promise.resolve();
  const k = selected ?? d.length - 1;
  selected = null;
  return edit((t) => t.demonstration.splice(k, 1));
}

/** Moves demonstrated unit `k` to `point` (model frame) without a new history entry. */
function moveUnit(k, point) {
  texture().demonstration[k].at = point.map((x) => round(x * pointScale));
  return suggest();
}

const raycaster = new THREE.Raycaster();
/** Points the raycaster through a pointer event's pixel. */
function aim(e) {
  const r = renderer.domElement.getBoundingClientRect();
  const ndc = new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
  raycaster.setFromCamera(ndc, camera);
  return raycaster;
}
/** The surface point under a pointer event: its object and model-frame point. */
function pick(e) {
  aim(e);
  const hits = raycaster.intersectObjects(shown.flatMap((s) => [s.mesh, s.region]), false)
    .filter((h) => h.object.visible);
  if (!hits.length) return null;
  const k = shown.findIndex((s) => s.mesh === hits[0].object || s.region === hits[0].object);
  return { object: k, world: hits[0].point, local: shown[k].group.worldToLocal(hits[0].point.clone()).toArray() };
}
/** The demonstrated unit drawn under a world point, if any (within its outline's reach). */
function demonstratedAt(world) {
  let best = null;
  for (const m of view3.marks) {
    const d = m.center.distanceTo(world);
    if (d <= m.reach && (!best || d < best.d)) best = { k: m.k, d };
  }
  return best?.k ?? null;
}

// The brush: with a mode chosen, a drag on the model paints a stroke instead of turning the view.
const brush = new Brush({ mode: document.getElementById('brush'), radius: document.getElementById('brush-radius') },
  strokes, (side, points, radius, k) => edit((t) => {
    if (shown.length > 1 && !shown[k].label.startsWith('#')) t.object = shown[k].label;
    addStroke(t, side, points.map((p) => p.map((x) => round(x * pointScale))), radius);
  }));
/** The object the first texture is on (its index among the shown objects). */
function textureObject() { return Math.max(0, shown.findIndex((s) => s.label === texture().object)); }
function drawStrokes() {
  if (shown.length) brush.draw(texture(), shown[textureObject()].group.matrix, pointScale);
}

let down = null; // where the pointer went down, and the unit it grabbed
let dragging = false;
let turning = null; // a handle's drag: the unit and its rotation and scale when grabbed
renderer.domElement.addEventListener('pointerdown', (e) => {
  if (e.button === 0 && handles.grab(aim(e))) {
    const k = handles.unit.k;
    const u = texture().demonstration[k];
    controls.enabled = false;
    remember();
    turning = { k, rotation: u.rotation ?? 0, scale: u.scale ?? 1 };
    return;
  }
  const hit = e.button === 0 ? pick(e) : null;
  if (hit && brush.mode() && texture().demonstration.length && hit.object !== textureObject()) {
    show(`the brush paints the region of the textured object, ${shown[textureObject()].label}`, true);
    return;
  }
  if (hit && brush.mode()) {
    controls.enabled = false;
    brush.down(hit, shown[hit.object].group.matrix);
    drawStrokes();
    render();
    return;
  }
  const k = hit ? demonstratedAt(hit.world) : null;
  down = { x: e.clientX, y: e.clientY, unit: k };
  if (k !== null) {
    controls.enabled = false;
    selected = k;
  }
});
renderer.domElement.addEventListener('pointermove', (e) => {
  if (turning) {
    const swept = handles.move(aim(e));
    if (swept) {
      const u = texture().demonstration[turning.k];
      setTransform(u, turning.rotation + swept.degrees, turning.scale * swept.factor);
      suggest();
    }
    render();
    return;
  }
  if (brush.stroke) {
    if (brush.move(pick(e), pointScale)) {
      drawStrokes();
      render();
    }
    return;
  }
  if (!down || down.unit === null) return;
  if (!dragging && Math.hypot(e.clientX - down.x, e.clientY - down.y) > 4) {
    dragging = true;
    remember();
  }
  const hit = dragging ? pick(e) : null;
  if (hit) moveUnit(down.unit, hit.local);
});
window.addEventListener('pointerup', (e) => {
  if (turning) {
    turning = null;
    handles.release();
    controls.enabled = true;
    showHandles();
    render();
    return;
  }
  if (brush.up()) {
    controls.enabled = true;
    return;
  }
  const was = down;
  down = null;
  controls.enabled = true;
  if (dragging) {
    dragging = false;
    return;
  }
  if (was?.unit !== null && was?.unit !== undefined) {
    showHandles();
    render();
    return;
  }
  if (!was || Math.hypot(e.clientX - was.x, e.clientY - was.y) > 4) return;
  const hit = pick(e);
  if (hit) placeUnit(hit.local, hit.object);
});
window.addEventListener('keydown', (e) => {
  if (e.target.tagName === 'INPUT') return;
  if (e.key === 'Delete' || e.key === 'Backspace') deleteUnit();
  else if ((e.ctrlKey || e.metaKey) && e.key.toLowerCase() === 'z') (e.shiftKey ? redo : undo)();
  else if (e.key === 'f') fit();
  else if (e.key === 'r' || e.key === 'R') transformUnit(e.key === 'r' ? 15 : -15, 1);
  else if (e.key === '+' || e.key === '=') transformUnit(0, 1.25);
  else if (e.key === '-') transformUnit(0, 0.8);
  else if (e.key === 'Escape') document.getElementById('brush').value = '';
});

// ---- suggestions ----------------------------------------------------------------------------
// After each edit the page asks for the plan alone (POST suggest?plan: the region and every
// unit, quick), draws it, then asks for the geometry's verdict (POST suggest: which units
// `apply` would drop) and draws that, once no edit has followed for QUIET_MS (a drag's plans
// then follow the pointer without waiting behind the geometry of each step). Requests go one
// at a time, in the binary form (POST suggest?wire, src/edit/wire/suggestion.rs) naming the
// region the page holds; one that a newer edit has made stale is skipped.
const QUIET_MS = 250;
const empty = { units: 0, region_faces: 0, dropped: 0, geometry: false, error: null, latency_ms: null, seconds: null };
let last = { ...empty };
let queue = Promise.resolve(); // the requests in order
let settled = Promise.resolve(); // the last edit's geometry
let generation = 0; // edits so far
let wake = null; // ends the wait for a quiet moment early, when a new edit comes

/** Resolves true after QUIET_MS with no newer edit than `mine`, false as soon as one comes. */
function quiet(mine) {
  return new Promise((done) => {
    const timer = setTimeout(() => { wake = null; done(mine === generation); }, QUIET_MS);
    wake = () => { clearTimeout(timer); wake = null; done(false); };
  });
}

/** Asks for a suggestion of the current hints; resolves once its plan is drawn. */
function suggest() {
  hideResult();
  drawStrokes();
  wake?.();
  generation += 1;
  const mine = generation;
  const started = performance.now();
  const body = JSON.stringify(hints, null, 2);
  const planned = (queue = queue.then(() => ask('suggest?plan', body, mine, started)));
  settled = (queue = queue.then((ok) => (ok ? quiet(mine) : false))
    .then((ok) => (ok ? ask('suggest', body, mine, started) : false)));
  return planned.then(() => undefined);
}

/** One suggestion request for edit `mine`, drawn; resolves with whether it succeeded. */
async function ask(route, body, mine, started) {
  if (mine !== generation) return false;
  try {
    if (!texture().demonstration.length) {
      clearOverlay();
      last = { ...empty };
      show('click on the surface to place the first unit');
      return false;
    }
    const sent = performance.now();
    const query = `${route.includes('?') ? '&' : '?'}wire&have=${view3.held().join(',')}`;
    const response = await fetch(route + query, { method: 'POST', body });
    if (!response.ok) {
      const failed = await response.json();
      if (mine !== generation) return false;
      clearOverlay();
      last = { ...empty, error: failed.error };
      show(failed.error.message, true);
      return false;
    }
    const buffer = await response.arrayBuffer();
    const received = performance.now();
    if (mine !== generation) return false;
    const answer = decodeSuggestion(buffer);
    const decoded = performance.now();
    pointScale = answer.hints_per_model_unit;
    draw(answer);
    const drawn = performance.now();
    await new Promise((done) => requestAnimationFrame(() => { render(); done(); }));
    const report = answer.report.textures;
    const latency = performance.now() - started;
    const server = serverTiming(response);
    const stages = {
      queued: sent - started, server: server.suggest ?? null, encode: server.encode ?? null,
      transfer: received - sent - (server.suggest ?? 0) - (server.encode ?? 0), decode: decoded - received,
      draw: drawn - decoded, render: performance.now() - drawn, bytes: buffer.byteLength,
      server_stages: answer.stages,
    };
    last = {
      units: report.reduce((n, t) => n + t.pattern.units, 0),
      region_faces: report.reduce((n, t) => n + t.region.faces, 0),
      dropped: report.reduce((n, t) => n + t.dropped.length, 0),
      geometry: answer.geometry,
      error: null,
      latency_ms: answer.geometry ? last.latency_ms : latency,
      geometry_latency_ms: answer.geometry ? latency : null,
      seconds: answer.seconds,
      stages: answer.geometry ? last.stages : stages,
      geometry_stages: answer.geometry ? stages : null,
    };
    const t0 = report[0];
    show(`${last.units} units (${t0.pattern.pattern}), region ${t0.region.method}: ${last.region_faces} faces, `
      + (answer.geometry ? `${last.dropped} dropped` : 'checking which units can be made…')
      + `; shown ${last.latency_ms.toFixed(0)} ms after the edit`
      + (answer.geometry ? `, checked after ${latency.toFixed(0)} ms` : '') + warnings(answer.report.warnings));
    return true;
  } catch (e) {
    show(String(e), true);
    return false;
  }
}
function warnings(list) { return list.length ? `\nwarning: ${list.join('\nwarning: ')}` : ''; }
function show(text, error = false) {
  statusLine.textContent = text;
  statusLine.classList.toggle('error', error);
}

function clearOverlay() {
  view3.clear();
  showHandles();
  render();
}

/** Draws a suggestion: the region tinted, each unit's outline, the demonstrated ones marked. */
function draw(answer) {
  view3.draw(answer, 0.004 * modelBox.getSize(new THREE.Vector3()).length());
  showHandles();
}

// ---- saving and applying ------------------------------------------------------------------
async function post(route) {
  const response = await fetch(route, { method: 'POST', body: JSON.stringify(hints, null, 2) });
  const answer = await response.json();
  if (!response.ok) {
    show(answer.error.message, true);
    throw new Error(answer.error.message);
  }
  return answer;
}
async function save() {
  const answer = await post('save');
  show(`saved ${answer.written.join(' and ')}`);
  return answer;
}
let result = null; // the applied model, shown until the next edit
function showResult(objects) {
  hideResult();
  result = modelOf(objects);
  for (const s of shown) s.group.visible = false;
  overlay.visible = false;
  scene.add(result);
  render();
}
function hideResult() {
  if (!result) return;
  scene.remove(result);
  result.traverse((o) => o.geometry?.dispose());
  result = null;
  for (const s of shown) s.group.visible = true;
  overlay.visible = true;
  render();
}
async function apply() {
  show('applying…');
  const answer = await post('apply');
  const report = answer.report;
  const ok = report.verification.every((v) => v.ok);
  const textured = await fetch('result');
  if (textured.ok) showResult(decodeMesh(await textured.arrayBuffer()));
  show(`${ok ? 'verified' : 'FAILED verification'} by ${report.verification[0]?.checkers.join(', ')}: wrote ${answer.output}`
    + ` (${report.textures.reduce((n, t) => n + t.pattern.units, 0)} units, `
    + `${report.textures.reduce((n, t) => n + t.dropped.length, 0)} dropped); the next edit shows the model again`
    + warnings(report.warnings));
  return report;
}
document.getElementById('fit').addEventListener('click', fit);
document.getElementById('undo').addEventListener('click', undo);
document.getElementById('redo').addEventListener('click', redo);
document.getElementById('delete').addEventListener('click', deleteUnit);
document.getElementById('clear-paint').addEventListener('click', () => edit(clearPaint));
document.getElementById('brush-radius').addEventListener('input', (e) => {
  document.getElementById('brush-radius-value').textContent = e.target.value;
});
document.getElementById('save').addEventListener('click', () => save().catch(() => {}));
document.getElementById('apply').addEventListener('click', () => apply().catch(() => {}));

// ---- the automation object ----------------------------------------------------------------
/** The client pixel [x, y] where the world point `w` is drawn. */
function pixelOf(w) {
  const v = w.clone().project(camera);
  const r = renderer.domElement.getBoundingClientRect();
  return [r.left + ((v.x + 1) / 2) * r.width, r.top + ((1 - v.y) / 2) * r.height];
}

window.tabby = {
  /** A unit at the model-frame point `p` of the first object; resolves once suggested. */
  placeAt: (p, object = 0) => placeUnit(p, object),
  /** Demonstrated unit `k` moved to the model-frame point `p`, as dragging it there would. */
  moveTo: (k, p) => {
    remember();
    return moveUnit(k, p);
  },
  /** The current hints, and the last suggestion's counts. */
  state: () => ({
    hints: JSON.parse(JSON.stringify(hints)),
    units: last.units, region_faces: last.region_faces, dropped: last.dropped,
    geometry: last.geometry, error: last.error, latency_ms: last.latency_ms,
    geometry_latency_ms: last.geometry_latency_ms ?? null, server_seconds: last.seconds, frames,
    stages: last.stages ?? null, geometry_stages: last.geometry_stages ?? null,
  }),
  save, apply, undo, redo, fit,
  /** The text of an SVG file uploaded as the unit, as the picker's "SVG file…" does. */
  uploadSvg: (text) => useSvg(text),
  /** The client pixel [x, y] where the model-frame point `p` of object `object` is drawn. */
  screenOf: (p, object = 0) => pixelOf(new THREE.Vector3(...p).applyMatrix4(shown[object].group.matrix)),
  /** Selects demonstrated unit `k` (as clicking it would), showing its handles. */
  select: (k) => {
    selected = k;
    showHandles();
    render();
    return handles.unit !== null;
  },
  /**
   * The selected unit's handles in client pixels: `rotate` and `scale` (the knobs), and where
   * to drag them for a turn of `degrees` and a scale `factor`; null when none is shown.
   */
  handles: (degrees = 0, factor = 1) => (handles.unit ? {
    unit: handles.unit.k,
    rotate: pixelOf(handles.rotateKnob.position), scale: pixelOf(handles.scaleKnob.position),
    rotate_to: pixelOf(handles.target('rotate', degrees)), scale_to: pixelOf(handles.target('scale', factor)),
    rotate_path: [1, 2, 3, 4, 5, 6].map((i) => pixelOf(handles.target('rotate', (degrees * i) / 6))),
  } : null),
  /** Resolves once the last edit's suggestion, geometry included, is drawn. */
  idle: () => settled.then(() => undefined),
  /** Renders `n` frames turning the view about the model; resolves with the mean frame time in ms. */
  orbitFrames: async (n = 30) => {
    const gl = renderer.getContext();
    const pixel = new Uint8Array(4);
    const started = performance.now();
    for (let i = 0; i < n; i++) {
      camera.position.sub(controls.target).applyAxisAngle(new THREE.Vector3(0, 0, 1), 0.05).add(controls.target);
      controls.update();
      render();
      // Reading a pixel back waits until the frame is drawn.
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
    }
    return (performance.now() - started) / n;
  },
  ready: false,
};

// ---- start --------------------------------------------------------------------------------
(async () => {
  session = await (await fetch('session')).json();
  document.getElementById('model').textContent = session.model;
  document.title = `tabby edit: ${session.model}`;
  const objects = decodeMesh(await (await fetch('mesh')).arrayBuffer());
  modelBox = addObjects(objects);
  resize();
  fit();
  const existing = await fetch('hints');
  hints = existing.ok ? await existing.json() : newHints();
  pointScale = session.unit_mm; // new hints are in mm; a loaded file's suggestion corrects it
  syncControls();
  await suggest();
  await settled;
  window.tabby.loaded_ms = performance.now();
  window.tabby.triangles = shown.reduce((n, o) => n + o.triangles, 0);
  window.tabby.ready = true;
})().catch((e) => show(`cannot load the model: ${e}`, true));
