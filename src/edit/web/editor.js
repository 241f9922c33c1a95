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

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { Brush, addStroke, clearPaint } from './paint.js';
import { decodeMesh } from './wire.js';
import { pickerOf, shapeOf, uploadSvg } from './shape.js';

const statusLine = document.getElementById('status');
const view = document.getElementById('view');

const COLORS = {
  model: 0xc4c4be, region: 0x78aae6, unit: 0x3c3246, demonstrated: 0xd0206a,
  dropped: 0xe66e1e, bed: 0x8a8a80,
};

// ---- the scene ----------------------------------------------------------------------------
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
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
function addObjects(objects) {
  const box = new THREE.Box3();
  for (const o of objects) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(o.positions, 3));
    geometry.setIndex(new THREE.BufferAttribute(o.triangles, 1));
    geometry.computeVertexNormals();
    geometry.computeBoundingBox();
    const material = new THREE.MeshStandardMaterial({
      color: COLORS.model, roughness: 0.85, flatShading: o.triangles.length < 600000,
      polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
    });
    const mesh = new THREE.Mesh(geometry, material);
    const group = new THREE.Group();
    group.matrixAutoUpdate = false;
    group.matrix.copy(o.matrix);
    group.add(mesh);
    scene.add(group);
    group.updateMatrixWorld(true);
    box.union(geometry.boundingBox.clone().applyMatrix4(o.matrix));
    const region = new THREE.Mesh(new THREE.BufferGeometry(), new THREE.MeshStandardMaterial({
      color: COLORS.region, roughness: 0.8, transparent: true, opacity: 0.55, depthWrite: false,
    }));
    region.geometry.setAttribute('position', geometry.getAttribute('position'));
    region.geometry.setAttribute('normal', geometry.getAttribute('normal'));
    region.visible = false;
    group.add(region);
    shown.push({ label: o.label, group, mesh, geometry, region, triangles: o.triangles.length / 3 });
  }
  markBed(box);
  return box;
}

/** The bed: the plane z = lowest point of the plate, under the model, with a grid. */
function markBed(box) {
  const size = box.getSize(new THREE.Vector3());
  const centre = box.getCenter(new THREE.Vector3());
  const side = 1.4 * Math.max(size.x, size.y, 1);
  const grid = new THREE.GridHelper(side, 10, COLORS.bed, 0xbdbdb4);
  grid.rotation.x = Math.PI / 2;
  grid.position.set(centre.x, centre.y, box.min.z - 1e-3 * side);
  scene.add(grid);
  const plate = new THREE.Mesh(new THREE.PlaneGeometry(side, side),
    new THREE.MeshBasicMaterial({ color: 0xdddcd4, transparent: true, opacity: 0.5, side: THREE.DoubleSide }));
  plate.position.copy(grid.position).setZ(grid.position.z - 1e-3 * side);
  scene.add(plate);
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
/** Turns (by `degrees`) or scales (by `factor`) the selected demonstrated unit, or the last. */
function transformUnit(degrees, factor) {
  const d = texture().demonstration;
  if (!d.length) return Promise.resolve();
  const k = selected ?? d.length - 1;
  return edit((t) => {
    const u = t.demonstration[k];
    const rotation = round((u.rotation ?? 0) + degrees);
    const scale = round((u.scale ?? 1) * factor);
    if (rotation) u.rotation = rotation; else delete u.rotation;
    if (scale !== 1) u.scale = scale; else delete u.scale;
  });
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
/** The surface point under a pointer event: its object and model-frame point. */
function pick(e) {
  const r = renderer.domElement.getBoundingClientRect();
  const ndc = new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
  raycaster.setFromCamera(ndc, camera);
  const hits = raycaster.intersectObjects(shown.map((s) => s.mesh), false);
  if (!hits.length) return null;
  const k = shown.findIndex((s) => s.mesh === hits[0].object);
  return { object: k, world: hits[0].point, local: shown[k].group.worldToLocal(hits[0].point.clone()).toArray() };
}
/** The demonstrated unit drawn under a world point, if any (within its outline's reach). */
function demonstratedAt(world) {
  let best = null;
  for (const m of demonstratedMarks) {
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
renderer.domElement.addEventListener('pointerdown', (e) => {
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
  if (!was || was.unit !== null || Math.hypot(e.clientX - was.x, e.clientY - was.y) > 4) return;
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
// `apply` would drop) and draws that. Requests go one at a time; one that a newer edit has
// made stale is skipped.
const empty = { units: 0, region_faces: 0, dropped: 0, geometry: false, error: null, latency_ms: null, seconds: null };
let last = { ...empty };
let queue = Promise.resolve(); // the requests in order
let settled = Promise.resolve(); // the last edit's geometry
let generation = 0; // edits so far

/** Asks for a suggestion of the current hints; resolves once its plan is drawn. */
function suggest() {
  hideResult();
  drawStrokes();
  generation += 1;
  const mine = generation;
  const started = performance.now();
  const body = JSON.stringify(hints, null, 2);
  const planned = (queue = queue.then(() => ask('suggest?plan', body, mine, started)));
  settled = (queue = queue.then((ok) => (ok ? ask('suggest', body, mine, started) : false)));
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
    const response = await fetch(route, { method: 'POST', body });
    const answer = await response.json();
    if (mine !== generation) return false;
    if (!response.ok) {
      clearOverlay();
      last = { ...empty, error: answer.error };
      show(answer.error.message, true);
      return false;
    }
    pointScale = answer.hints_per_model_unit;
    draw(answer);
    await new Promise((done) => requestAnimationFrame(() => { render(); done(); }));
    const report = answer.report.textures;
    const latency = performance.now() - started;
    last = {
      units: report.reduce((n, t) => n + t.pattern.units, 0),
      region_faces: report.reduce((n, t) => n + t.region.faces, 0),
      dropped: report.reduce((n, t) => n + t.dropped.length, 0),
      geometry: answer.geometry,
      error: null,
      latency_ms: answer.geometry ? last.latency_ms : latency,
      geometry_latency_ms: answer.geometry ? latency : null,
      seconds: answer.seconds,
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
  for (const child of [...overlay.children]) {
    overlay.remove(child);
    child.geometry?.dispose();
  }
  for (const s of shown) s.region.visible = false;
  render();
}

let demonstratedMarks = []; // per demonstrated unit drawn: { k, center (world), reach }

/** Draws a suggestion: the region tinted, each unit's outline, the demonstrated ones marked. */
function draw(answer) {
  clearOverlay();
  demonstratedMarks = [];
  const lift = 0.004 * modelBox.getSize(new THREE.Vector3()).length();
  const groups = { unit: [], demonstrated: [], dropped: [] };
  for (const t of answer.textures) {
    const s = shown[t.object];
    if (t.region_faces) {
      const index = new Uint32Array(3 * t.region_faces.length);
      const all = s.geometry.index.array;
      t.region_faces.forEach((f, i) => index.set(all.subarray(3 * f, 3 * f + 3), 3 * i));
      s.region.geometry.setIndex(new THREE.BufferAttribute(index, 1));
      s.region.visible = true;
    }
    for (const u of t.units) {
      const key = u.dropped ? 'dropped' : u.demonstrated !== null ? 'demonstrated' : 'unit';
      const n = new THREE.Vector3(...u.normal).multiplyScalar(lift);
      if (u.demonstrated !== null && t === answer.textures[0]) {
        const center = new THREE.Vector3(...u.center).applyMatrix4(s.group.matrix);
        const reach = Math.max(lift, ...u.outline.flat().map((p) => center.distanceTo(
          new THREE.Vector3(...p).applyMatrix4(s.group.matrix))));
        demonstratedMarks.push({ k: u.demonstrated, center, reach });
      }
      for (const piece of u.outline) {
        for (let i = 0; i + 1 < piece.length; i++) {
          const a = new THREE.Vector3(...piece[i]).add(n).applyMatrix4(s.group.matrix);
          const b = new THREE.Vector3(...piece[i + 1]).add(n).applyMatrix4(s.group.matrix);
          groups[key].push(a.x, a.y, a.z, b.x, b.y, b.z);
        }
      }
    }
  }
  for (const [key, points] of Object.entries(groups)) {
    if (!points.length) continue;
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(points, 3));
    overlay.add(new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ color: COLORS[key] })));
  }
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
  result = new THREE.Group();
  for (const o of objects) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(o.positions, 3));
    geometry.setIndex(new THREE.BufferAttribute(o.triangles, 1));
    geometry.computeVertexNormals();
    const mesh = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({ color: 0xd8b46a, roughness: 0.6, flatShading: true }));
    mesh.matrixAutoUpdate = false;
    mesh.matrix.copy(o.matrix);
    result.add(mesh);
  }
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
  }),
  save, apply, undo, redo, fit,
  /** The text of an SVG file uploaded as the unit, as the picker's "SVG file…" does. */
  uploadSvg: (text) => useSvg(text),
  /** The client pixel [x, y] where the model-frame point `p` of object `object` is drawn. */
  screenOf: (p, object = 0) => {
    const v = new THREE.Vector3(...p).applyMatrix4(shown[object].group.matrix).project(camera);
    const r = renderer.domElement.getBoundingClientRect();
    return [r.left + ((v.x + 1) / 2) * r.width, r.top + ((1 - v.y) / 2) * r.height];
  },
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
