// The lightcast playground: one scene (the JSON in the text box), controls that edit it, and
// two views that follow it: the server's image and a WebGL2 view of its per-vertex colours.
import { apiUrl, Channel, curlCommand, ApiError } from './api.js';
import { formatJson, pointerSpan } from './json-text.js';
import { GlView, cameraMatrices } from './gl-view.js';
import * as m4 from './mat4.js';
import { lightElement, applyLightInput, syncLightInputs, lightView, toSugar, toHex, fromHex, round3 } from './lights.js';
import { decodeBase64 } from './base64.js';
import { showTimings } from './timings.js';
import { explicitCamera, cameraView, orbitCamera, panCamera, zoomCamera } from './camera-controls.js';
import { geometryKey, ownersOf, modelMatrix, meshArray } from './scene-geometry.js';
import { storeModel, postScene } from './stored-models.js';

const $ = (id) => document.getElementById(id);
const ui = {
  status: $('status'), example: $('example'), exampleDescription: $('example-description'),
  modelFile: $('model-file'), uploadStatus: $('upload-status'), lights: $('lights'),
  addLight: $('add-light'), renderView: $('render-view'), renderImage: $('render-image'),
  glView: $('gl-view'), glFrame: $('gl-frame'), canvas: $('gl-canvas'), json: $('scene-json'),
  highlight: $('json-highlight'), jsonStatus: $('json-status'), error: $('error'),
  timings: $('timings'), glTimings: $('gl-timings'), curl: $('curl-command'),
};

const DEFAULT_MATERIAL = { ambient: [0.2, 0.2, 0.2, 1], diffuse: [0.8, 0.8, 0.8, 1], specular: [0, 0, 0, 1],
                           emission: [0, 0, 0, 1], shininess: 0 };

let scene = { objects: [] };
let version = 0;
let examples = [];
let fitPending = false;
let error = null;             // {version, error}
let renderUrl = null;
let lastRender = null;        // the body of the last render shown (for curl)
let lastColors = null;        // the body of the last vertex-colors answer drawn
let glGeometry = { key: null, counts: [], owners: [] };
const gl = new GlView(ui.canvas);

function say(text) { ui.status.textContent = text; }
const clone = (v) => JSON.parse(JSON.stringify(v));

// ---- the scene changed: text, controls, views ----

// source: 'text' (typed JSON), 'controls' (a form field), 'camera' (orbit), 'load' (new scene).
let lastSceneText = null;
function sceneChanged(source) {
  // 'input' and 'change' of one edit, or a drag that does not move, change nothing.
  const text = JSON.stringify(scene);
  if (text === lastSceneText && source !== 'load') return;
  lastSceneText = text;
  version += 1;
  if (source !== 'text') setJsonText(formatJson(scene));
  if (source === 'text' || source === 'load') buildControls();
  layoutViews();
  if (scene.camera?.fit) {
    resolveFit();
    return;
  }
  const state = { version, scene: clone(scene) };
  renderChannel.request(state);
  colorsChannel.request(state);
  updateGizmos();
  requestDraw();
}

// camera.fit -> the explicit camera /v1/validate computes, so that orbiting can start from it.
async function resolveFit() {
  if (fitPending) return;
  fitPending = true;
  const v = version;
  try {
    const { response } = await postScene('v1/validate', scene);
    const fitted = (await response.json()).scene.camera;
    fitPending = false;
    if (scene.camera?.fit) {
      scene.camera = round3Camera(fitted);
      sceneChanged('controls');
    }
  } catch (e) {
    fitPending = false;
    showError(v, e);
  }
}

function round3Camera(c) {
  const out = { ...c };
  for (const k of ['position', 'target', 'up']) if (out[k]) out[k] = out[k].map((x) => Number(x.toPrecision(6)));
  for (const k of ['near', 'far', 'height']) if (typeof out[k] === 'number') out[k] = Number(out[k].toPrecision(6));
  return out;
}

// ---- errors and the JSON text ----

function setJsonText(text) {
  if (ui.json.value !== text) {
    const { scrollTop, scrollLeft } = ui.json;
    ui.json.value = text;
    ui.json.scrollTop = scrollTop;
    ui.json.scrollLeft = scrollLeft;
  }
  updateHighlight();
}

function updateHighlight() {
  const text = ui.json.value;
  const pointer = error?.error.path;
  const span = pointer !== undefined && error?.inScene ? pointerSpan(text, pointer) : null;
  ui.highlight.textContent = '';
  if (!span) {
    ui.highlight.textContent = text + '\n';
    return span;
  }
  const mark = document.createElement('mark');
  mark.textContent = text.slice(span[0], span[1]);
  ui.highlight.append(text.slice(0, span[0]), mark, text.slice(span[1]) + '\n');
  syncScroll();
  return span;
}

function syncScroll() {
  ui.highlight.scrollTop = ui.json.scrollTop;
  ui.highlight.scrollLeft = ui.json.scrollLeft;
}

// inScene: false when the pointer is into another body than the scene (an upload's).
function showError(v, e, inScene = true) {
  if (!(e instanceof ApiError)) e = new ApiError(0, 'client', String(e?.message || e));
  if (error && error.version > v) return;
  error = { version: v, error: e };
  ui.error.hidden = false;
  ui.error.setAttribute('data-pointer', e.path || '');
  ui.error.textContent = '';
  const code = document.createElement('code');
  code.textContent = e.code;
  ui.error.append(`${e.status ? e.status + ' ' : ''}`, code, `: ${e.message}`);
  if (e.path) {
    const at = document.createElement('code');
    at.textContent = e.path;
    ui.error.append(' at ', at);
  }
  error.inScene = inScene;
  const span = updateHighlight();
  if (span && document.activeElement !== ui.json) {
    ui.json.setSelectionRange(span[0], span[1]);
    const line = ui.json.value.slice(0, span[0]).split('\n').length - 1;
    ui.json.scrollTop = Math.max(0, line * 16.8 - ui.json.clientHeight / 2);
    syncScroll();
  }
  say(`Error: ${e.message}`);
}

function clearError(v) {
  if (!error || error.version > v) return;
  error = null;
  ui.error.hidden = true;
  ui.error.textContent = '';
  ui.error.setAttribute('data-pointer', '');
  updateHighlight();
}

ui.json.addEventListener('input', () => {
  let parsed;
  try {
    parsed = JSON.parse(ui.json.value);
  } catch (e) {
    ui.jsonStatus.textContent = `Not valid JSON yet: ${e.message}`;
    ui.jsonStatus.classList.add('bad');
    updateHighlight();
    return;
  }
  if (!parsed || typeof parsed !== 'object' || Array.isArray(parsed)) {
    ui.jsonStatus.textContent = 'The scene must be a JSON object.';
    ui.jsonStatus.classList.add('bad');
    return;
  }
  ui.jsonStatus.textContent = '';
  ui.jsonStatus.classList.remove('bad');
  scene = parsed;
  sceneChanged('text');
});
ui.json.addEventListener('scroll', syncScroll);

// ---- the server image ----

const renderChannel = new Channel(ui.renderView, async (state) => {
  const { response, timings } = await postScene('v1/render', state.scene);
  // arrayBuffer, not blob(): the bytes then pass through the page, where developer tools
  // (and the browser test) can see them.
  const type = response.headers.get('Content-Type') || 'image/png';
  return { blob: new Blob([await response.arrayBuffer()], { type }), timings };
}, (state, { blob, timings }) => {
  const url = URL.createObjectURL(blob);
  const shown = new Promise((resolve) => {
    ui.renderImage.onload = () => {
      ui.renderView.setAttribute('data-renders', String(Number(ui.renderView.getAttribute('data-renders')) + 1));
      resolve();
    };
    ui.renderImage.onerror = resolve;
  });
  ui.renderImage.src = url;
  if (renderUrl) URL.revokeObjectURL(renderUrl);
  renderUrl = url;
  lastRender = state.scene;
  ui.curl.value = curlCommand('v1/render', lastRender, 'lightcast.png');
  showTimings(ui.timings, timings);
  clearError(state.version);
  const total = timings.find((t) => t.name === 'total');
  say(`Rendered ${state.scene.image?.width ?? 640}×${state.scene.image?.height ?? 480}` +
      (total ? ` in ${total.ms.toFixed(1)} ms` : ''));
  return shown;
}, (state, e) => {
  if (e.timings) showTimings(ui.timings, e.timings);
  showError(state.version, e);
});

// ---- the WebGL view: per-vertex colours ----

function colorsBody(s, fields) {
  const body = clone(s);
  body.vertex_output = { ...(s.vertex_output || {}), encoding: 'base64-unorm8', format: 'json' };
  if (fields) body.vertex_output.fields = fields;
  return body;
}

const colorsChannel = new Channel(ui.glView, async (state) => {
  const key = geometryKey(state.scene);
  const full = key !== glGeometry.key;
  const body = colorsBody(state.scene, full ? ['colors', 'back_colors', 'positions', 'indices']
                                            : ['colors', 'back_colors']);
  const { response, timings } = await postScene('v1/vertex-colors', body);
  return { answer: await response.json(), timings, full, key, body };
}, (state, result) => {
  showTimings(ui.glTimings, result.timings);
  clearError(state.version);
  if (!gl.ok) return;
  const objects = result.answer.objects;
  if (result.full) {
    setGlGeometry(state.scene, objects, result.key);
  } else if (objects.length !== glGeometry.counts.length ||
             objects.some((o, j) => o.vertex_count !== glGeometry.counts[j])) {
    glGeometry.key = null;   // out of step: ask for the whole answer again
    colorsChannel.request({ version: version, scene: clone(scene) });
    return;
  }
  gl.setColors(objects.map((o) => ({
    colors: decodeBase64(o.colors),
    backColors: o.back_colors ? decodeBase64(o.back_colors) : null,
  })));
  lastColors = result.body;
  drawNow();   // drawn before data-updates counts it, so a reader sees these colours
  ui.glView.setAttribute('data-updates', String(Number(ui.glView.getAttribute('data-updates')) + 1));
}, (state, e) => {
  if (e.timings) showTimings(ui.glTimings, e.timings);
  showError(state.version, e);
});

function setGlGeometry(s, answerObjects, key) {
  const owners = ownersOf(s, answerObjects);
  const list = answerObjects.map((a, j) => {
    const o = s.objects[owners[j]] || {};
    let positions = a.positions ? new Float32Array(decodeBase64(a.positions).buffer) : meshArray(o.mesh, 'positions', Float32Array);
    let indices = a.indices ? new Uint32Array(decodeBase64(a.indices).buffer) : meshArray(o.mesh, 'indices', Uint32Array);
    positions = positions || new Float32Array(0);
    if (!indices) indices = Uint32Array.from({ length: positions.length / 3 }, (_, k) => k);
    return {
      model: modelMatrix(o.transform), positions, indices,
      flat: (o.shading ?? s.shading) === 'flat', frontFace: o.front_face || 'ccw', cull: o.cull || 'none',
    };
  });
  gl.setGeometry(list);
  glGeometry = { key, counts: answerObjects.map((a) => a.vertex_count), owners };
}

let drawQueued = false;
function requestDraw() {
  if (drawQueued) return;
  drawQueued = true;
  requestAnimationFrame(() => {
    drawQueued = false;
    drawNow();
  });
}
function drawNow() {
  if (!gl.ok) return;
  gl.draw(camera().viewProj, scene.image?.background);
  placeGizmos();
}

// ---- camera: orbit, pan, zoom edit the scene's camera ----

function aspect() {
  return (scene.image?.width ?? 640) / (scene.image?.height ?? 480);
}
function camera() {
  return cameraMatrices(scene.camera || {}, aspect());
}

function orbit(dx, dy) {
  orbitCamera(explicitCamera(scene), dx, dy);
  sceneChanged('camera');
}
function pan(dx, dy) {
  panCamera(explicitCamera(scene), dx, dy);
  sceneChanged('camera');
}
function zoom(factor) {
  if (zoomCamera(explicitCamera(scene), factor)) sceneChanged('camera');
}
const explicitCameraView = () => cameraView(scene.camera);

let drag = null;
ui.canvas.addEventListener('contextmenu', (e) => e.preventDefault());
ui.canvas.addEventListener('pointerdown', (e) => {
  ui.canvas.focus();
  ui.canvas.setPointerCapture(e.pointerId);
  drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
});
ui.canvas.addEventListener('pointermove', (e) => {
  if (!drag) return;
  const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
  drag.x = e.clientX;
  drag.y = e.clientY;
  if (drag.pan) pan(dx / ui.canvas.clientHeight, dy / ui.canvas.clientHeight);
  else orbit(dx * 0.01, dy * 0.01);
});
const endDrag = () => { drag = null; };
ui.canvas.addEventListener('pointerup', endDrag);
ui.canvas.addEventListener('pointercancel', endDrag);
ui.canvas.addEventListener('wheel', (e) => {
  e.preventDefault();
  zoom(Math.exp(Math.max(-100, Math.min(100, e.deltaY)) * 0.002));
}, { passive: false });
ui.canvas.addEventListener('keydown', (e) => {
  const step = 5 * Math.PI / 180;
  const keys = {
    ArrowLeft: () => (e.shiftKey ? pan(-0.05, 0) : orbit(-step, 0)),
    ArrowRight: () => (e.shiftKey ? pan(0.05, 0) : orbit(step, 0)),
    ArrowUp: () => (e.shiftKey ? pan(0, -0.05) : orbit(0, -step)),
    ArrowDown: () => (e.shiftKey ? pan(0, 0.05) : orbit(0, step)),
    '+': () => zoom(0.9), '=': () => zoom(0.9), '-': () => zoom(1 / 0.9), _: () => zoom(1 / 0.9),
  };
  const action = keys[e.key];
  if (action) {
    e.preventDefault();
    action();
  }
});

// ---- light gizmos: focusable handles over the canvas, dragged or moved by keyboard ----

// A light's handle in world space: its position (point, spot), or for a directional light a
// point on the sphere around the target, on the side the light comes from.
function handleOf(l) {
  const v = lightView(l);
  const { view } = camera();
  const inv = m4.invert(view);
  const c = explicitCameraView();
  const radius = 0.6 * m4.length(m4.sub(c.position, c.target));
  if (v.type === 'directional') {
    let from = m4.normalize(m4.mul(v.direction, -1));
    if (v.space === 'eye') from = m4.normalize(m4.transformPoint(inv, from, 0).slice(0, 3));
    return { type: v.type, world: m4.add(c.target, m4.mul(from, radius)), v };
  }
  let world = v.position;
  if (v.space === 'eye') world = m4.transformPoint(inv, v.position, 1).slice(0, 3);
  return { type: v.type, world, v };
}

// Puts a light's handle at a world point (converted to the light's space).
function moveLight(i, world) {
  const l = toSugar(scene.lights[i]);
  scene.lights[i] = l;
  const v = lightView(l);
  const { view } = camera();
  const c = explicitCameraView();
  if (v.type === 'directional') {
    let dir = m4.normalize(m4.sub(c.target, world));
    if (v.space === 'eye') dir = m4.normalize(m4.transformPoint(view, dir, 0).slice(0, 3));
    l.direction = round3(dir);
  } else {
    l.position = round3(v.space === 'eye' ? m4.transformPoint(view, world, 1).slice(0, 3) : world);
  }
  syncLightInputs(ui.lights, i, l);
  sceneChanged('controls');
}

function toScreen(world) {
  const p = m4.transformPoint(camera().viewProj, world, 1);
  if (p[3] <= 0) return null;
  return [(p[0] / p[3] * 0.5 + 0.5) * ui.canvas.clientWidth, (0.5 - p[1] / p[3] * 0.5) * ui.canvas.clientHeight];
}

// The point under the pointer on the plane facing the camera through `through`.
function unproject(x, y, through) {
  const inv = m4.invert(camera().viewProj);
  const nx = (x / ui.canvas.clientWidth) * 2 - 1, ny = 1 - (y / ui.canvas.clientHeight) * 2;
  const a = m4.transformPoint(inv, [nx, ny, -1], 1), b = m4.transformPoint(inv, [nx, ny, 1], 1);
  const p0 = a.slice(0, 3).map((v) => v / a[3]), p1 = b.slice(0, 3).map((v) => v / b[3]);
  const c = explicitCameraView();
  const n = m4.normalize(m4.sub(c.target, c.position));
  const d = m4.sub(p1, p0);
  const denom = m4.dot(n, d);
  if (Math.abs(denom) < 1e-9) return null;
  const t = m4.dot(n, m4.sub(through, p0)) / denom;
  return m4.add(p0, m4.mul(d, t));
}

let gizmos = [];
function updateGizmos() {
  const lights = scene.lights || [];
  while (gizmos.length > lights.length) gizmos.pop().remove();
  while (gizmos.length < lights.length) {
    const i = gizmos.length;
    const b = document.createElement('button');
    b.type = 'button';
    b.className = 'gizmo';
    b.dataset.index = String(i);
    b.addEventListener('pointerdown', (e) => {
      e.preventDefault();
      b.setPointerCapture(e.pointerId);
      b.focus();
      b.dragging = true;
    });
    b.addEventListener('pointermove', (e) => {
      if (!b.dragging) return;
      const rect = ui.canvas.getBoundingClientRect();
      const h = handleOf(scene.lights[i]);
      const p = unproject(e.clientX - rect.left, e.clientY - rect.top, h.world);
      if (p) moveLight(i, p);
    });
    const stop = () => { b.dragging = false; };
    b.addEventListener('pointerup', stop);
    b.addEventListener('pointercancel', stop);
    b.addEventListener('keydown', (e) => {
      const h = handleOf(scene.lights[i]);
      const c = explicitCameraView();
      const offset = m4.sub(c.position, c.target);
      const forward = m4.normalize(m4.mul(offset, -1));
      const right = m4.normalize(m4.cross(forward, scene.camera?.up || [0, 1, 0]));
      const up = m4.cross(right, forward);
      const step = 0.05 * m4.length(offset) * (e.shiftKey ? 0.2 : 1);
      const dirs = { ArrowLeft: m4.mul(right, -1), ArrowRight: right, ArrowUp: up, ArrowDown: m4.mul(up, -1),
                     PageUp: m4.mul(forward, -1), PageDown: forward };
      const d = dirs[e.key];
      if (!d) return;
      e.preventDefault();
      moveLight(i, m4.add(h.world, m4.mul(d, step)));
    });
    ui.glFrame.append(b);
    gizmos.push(b);
  }
  const lines = [];
  lights.forEach((l, i) => {
    const h = handleOf(l);
    const b = gizmos[i];
    b.className = `gizmo ${h.type}${h.v.space === 'eye' ? ' eye' : ''}`;
    b.style.background = toHex(h.v.diffuse);
    b.setAttribute('aria-label', `Light ${i} (${h.type}${h.v.space === 'eye' ? ', eye space' : ''}) handle: drag, or arrows and Page Up/Down to move`);
    const color = h.v.diffuse.slice(0, 3).map((x) => Math.min(1, x * 0.8 + 0.2));
    if (h.type === 'directional') {
      lines.push({ from: explicitCameraView().target, to: h.world, color });
    } else if (h.type === 'spot') {
      let dir = m4.normalize(h.v.spot_direction);
      if (h.v.space === 'eye') dir = m4.normalize(m4.transformPoint(m4.invert(camera().view), dir, 0).slice(0, 3));
      const c = explicitCameraView();
      lines.push({ from: h.world, to: m4.add(h.world, m4.mul(dir, 0.3 * m4.length(m4.sub(c.position, c.target)))), color });
    }
  });
  if (gl.ok) gl.setLines(lines);
}

function placeGizmos() {
  (scene.lights || []).forEach((l, i) => {
    const b = gizmos[i];
    if (!b) return;
    const s = toScreen(handleOf(l).world);
    b.hidden = !s;   // behind the camera
    if (!s) return;
    // A handle outside the view is kept at its edge (dimmed), so it can still be grabbed.
    const w = ui.canvas.clientWidth, h = ui.canvas.clientHeight;
    const x = Math.max(9, Math.min(w - 9, s[0])), y = Math.max(9, Math.min(h - 9, s[1]));
    b.classList.toggle('outside', x !== s[0] || y !== s[1]);
    b.style.left = `${ui.canvas.offsetLeft + x}px`;
    b.style.top = `${ui.canvas.offsetTop + y}px`;
  });
}

// ---- views' size: the scene's aspect on both sides ----

function layoutViews() {
  const a = aspect();
  const frame = ui.glFrame;
  const available = frame.clientWidth;
  const maxHeight = window.innerWidth > 900 ? window.innerHeight * 0.6 : window.innerHeight * 0.45;
  // Content sizes (the 1px border outside them, style.css): the canvas keeps the scene's aspect
  // to the pixel, since the projection is the scene's.
  const width = Math.floor(Math.max(60, Math.min(available - 2, maxHeight * a)));
  for (const e of [ui.renderImage, ui.canvas]) {
    e.style.width = `${width}px`;
    e.style.height = `${Math.max(1, Math.round(width / a))}px`;
  }
  requestDraw();
}
new ResizeObserver(layoutViews).observe(document.querySelector('.views'));

// ---- controls ----

const control = {
  globalAmbient: $('global-ambient'), localViewer: $('local-viewer'), twoSide: $('two-side'),
  separateSpecular: $('separate-specular'), lightingModel: $('lighting-model'), shading: $('shading'),
  interpolation: $('interpolation'), object: $('object'), normalsMode: $('normals-mode'),
  crease: $('crease-angle'), width: $('image-width'), height: $('image-height'), samples: $('image-samples'),
};
const materialInputs = ['ambient', 'diffuse', 'specular', 'emission', 'shininess'].map((k) => $(`mat-${k}`));

function buildControls() {
  const lighting = scene.lighting || {};
  control.globalAmbient.value = toHex(lighting.ambient || [0.2, 0.2, 0.2]);
  control.localViewer.checked = !!lighting.local_viewer;
  control.twoSide.checked = !!lighting.two_side;
  control.separateSpecular.checked = !!lighting.separate_specular;
  control.lightingModel.value = lighting.model || 'opengl';
  control.shading.value = scene.shading || 'gouraud';
  control.interpolation.value = scene.interpolation || 'perspective';
  control.width.value = scene.image?.width ?? 640;
  control.height.value = scene.image?.height ?? 480;
  control.samples.value = scene.image?.samples ?? 1;
  buildLights();
  const objects = scene.objects || [];
  const previous = control.object.value;
  control.object.textContent = '';
  const all = new Option('all objects', 'all');
  control.object.append(all, ...objects.map((o, i) => new Option(o.name ?? `object${i}`, String(i))));
  control.object.value = [...control.object.options].some((o) => o.value === previous) ? previous : 'all';
  showObjectFields();
}

function buildLights(focusName, focusIndex) {
  ui.lights.textContent = '';
  (scene.lights || []).forEach((l, i) => ui.lights.append(lightElement(l, i)));
  if (focusName !== undefined) ui.lights.querySelector(`.light[data-index="${focusIndex}"] [name="${focusName}"]`)?.focus();
  updateGizmos();
}

function targetObjects() {
  const objects = scene.objects || [];
  return control.object.value === 'all' ? objects : [objects[Number(control.object.value)]].filter(Boolean);
}

function materialOf(o) {
  if (typeof o.material === 'string') return { ...DEFAULT_MATERIAL, ...(scene.materials?.[o.material] || {}) };
  return { ...DEFAULT_MATERIAL, ...(o.material || {}) };
}

function showObjectFields() {
  const o = targetObjects()[0] || {};
  const m = materialOf(o);
  for (const input of materialInputs) {
    input.value = input.type === 'color' ? toHex(m[input.name]) : String(m[input.name]);
  }
  control.normalsMode.value = o.normals?.mode || 'auto';
  control.crease.value = o.normals?.crease_angle ?? '';
}

ui.lights.addEventListener('input', onLightInput);
ui.lights.addEventListener('change', onLightInput);
function onLightInput(e) {
  const input = e.target;
  const root = input.closest('.light');
  if (!root || !input.name) return;
  if (e.type === 'input' && input.tagName === 'SELECT') return;
  const i = Number(root.dataset.index);
  if (!applyLightInput(scene.lights, i, input, explicitCameraView().target)) return;
  if (input.name === 'type') {
    const fresh = lightElement(scene.lights[i], i);
    root.replaceWith(fresh);
    fresh.querySelector('[name="type"]').focus();
  } else if (input.type === 'color') {
    root.querySelector('.swatch').style.background = toHex(lightView(scene.lights[i]).diffuse);
  }
  updateGizmos();
  sceneChanged('controls');
}

ui.lights.addEventListener('click', (e) => {
  const button = e.target.closest('.remove-light');
  if (!button) return;
  const i = Number(button.closest('.light').dataset.index);
  scene.lights.splice(i, 1);
  buildLights();
  (ui.lights.querySelector('.remove-light') || $('add-light')).focus();
  say(`Removed light ${i}`);
  sceneChanged('controls');
});

ui.addLight.addEventListener('click', () => {
  scene.lights = scene.lights || [];
  const c = explicitCameraView();
  const offset = m4.sub(c.position, c.target);
  const position = round3(m4.add(c.target, m4.add(m4.mul(offset, 0.6), [1.5, 1.5, 0])));
  scene.lights.push({ type: 'point', position, diffuse: [0.6, 0.6, 0.6], specular: [0.6, 0.6, 0.6] });
  buildLights('type', scene.lights.length - 1);
  say(`Added light ${scene.lights.length - 1}`);
  sceneChanged('controls');
});

function lightingField(key, value, dflt) {
  scene.lighting = scene.lighting || {};
  if (value === dflt) delete scene.lighting[key]; else scene.lighting[key] = value;
  if (!Object.keys(scene.lighting).length) delete scene.lighting;
  sceneChanged('controls');
}
control.globalAmbient.addEventListener('input', () =>
  lightingField('ambient', fromHex(control.globalAmbient.value, [0, 0, 0, 1])));
control.localViewer.addEventListener('change', () => lightingField('local_viewer', control.localViewer.checked, false));
control.twoSide.addEventListener('change', () => lightingField('two_side', control.twoSide.checked, false));
control.separateSpecular.addEventListener('change', () =>
  lightingField('separate_specular', control.separateSpecular.checked, false));
control.lightingModel.addEventListener('change', () => lightingField('model', control.lightingModel.value, 'opengl'));
control.shading.addEventListener('change', () => { scene.shading = control.shading.value; sceneChanged('controls'); });
control.interpolation.addEventListener('change', () => {
  scene.interpolation = control.interpolation.value;
  sceneChanged('controls');
});
control.object.addEventListener('change', showObjectFields);

for (const input of materialInputs) {
  input.addEventListener('input', () => {
    let value;
    if (input.type === 'color') {
      value = null;
    } else {
      value = input.valueAsNumber;
      if (!Number.isFinite(value)) return;
    }
    for (const o of targetObjects()) {
      let m;
      if (typeof o.material === 'string' && scene.materials?.[o.material]) m = scene.materials[o.material];
      else m = o.material = (typeof o.material === 'object' && o.material) || {};
      m[input.name] = value === null ? fromHex(input.value, m[input.name]) : value;
    }
    sceneChanged('controls');
  });
}

function setNormals(key, value) {
  for (const o of targetObjects()) {
    o.normals = { ...(o.normals || {}) };
    if (value === null) delete o.normals[key]; else o.normals[key] = value;
    if (!Object.keys(o.normals).length) delete o.normals;
  }
  sceneChanged('controls');
}
control.normalsMode.addEventListener('change', () =>
  setNormals('mode', control.normalsMode.value === 'auto' ? null : control.normalsMode.value));
control.crease.addEventListener('input', () => {
  if (control.crease.value === '') setNormals('crease_angle', null);
  else if (Number.isFinite(control.crease.valueAsNumber)) setNormals('crease_angle', control.crease.valueAsNumber);
});

for (const [input, key] of [[control.width, 'width'], [control.height, 'height'], [control.samples, 'samples']]) {
  input.addEventListener('input', () => {
    const value = input.valueAsNumber;
    if (!Number.isFinite(value)) return;
    scene.image = { ...(scene.image || {}), [key]: value };
    sceneChanged('controls');
  });
}

// ---- examples ----

async function loadExamples() {
  try {
    const response = await fetch(new URL('playground/examples.json', document.baseURI));
    examples = await response.json();
  } catch (e) {
    say(`Could not load the example list: ${e.message}`);
    return;
  }
  ui.example.textContent = '';
  for (const ex of examples) ui.example.append(new Option(ex.title, ex.name));
  const wanted = new URLSearchParams(location.search).get('example');
  if (wanted && examples.some((e) => e.name === wanted)) ui.example.value = wanted;
  await loadExample(ui.example.value);
}

// The picker says the scene is now the uploaded model, not the example it was.
function showUploadedInPicker(fileName) {
  let option = ui.example.querySelector('option[value=""]');
  if (!option) {
    option = new Option('', '');
    ui.example.prepend(option);
  }
  option.textContent = `Your model: ${fileName}`;
  ui.example.value = '';
  ui.exampleDescription.textContent = 'Your model, stored on the server once and used by its id (ref); pick an example to go back.';
}

async function loadExample(name) {
  if (!name) return;
  ui.example.querySelector('option[value=""]')?.remove();
  const ex = examples.find((e) => e.name === name);
  ui.exampleDescription.textContent = ex?.description || '';
  try {
    const response = await fetch(new URL(`playground/examples/${encodeURIComponent(name)}.json`, document.baseURI));
    if (!response.ok) throw new Error(`${response.status} ${response.statusText}`);
    scene = await response.json();
  } catch (e) {
    say(`Could not load example ${name}: ${e.message}`);
    return;
  }
  glGeometry.key = null;
  say(`Loaded example: ${ex?.title || name}`);
  sceneChanged('load');
}
ui.example.addEventListener('change', () => loadExample(ui.example.value));

// ---- model files: uploaded once, then used by reference ----

const MODEL_FORMATS = ['obj', 'ply', 'stl', 'gltf', 'glb'];
const extension = (name) => name.toLowerCase().split('.').pop();

async function uploadFiles(fileList) {
  const files = [...fileList];
  const main = files.find((f) => MODEL_FORMATS.includes(extension(f.name)));
  if (!main) {
    ui.uploadStatus.textContent = 'No model file among those: give an .obj, .ply, .stl, .gltf or .glb.';
    say(ui.uploadStatus.textContent);
    return;
  }
  const file = { format: extension(main.name), part: main.name };
  const mtl = files.find((f) => extension(f.name) === 'mtl');
  if (mtl && file.format === 'obj') file.mtl_part = mtl.name;
  const form = new FormData();
  form.append('scene', JSON.stringify({ file }));
  for (const f of files) form.append(f.name, f, f.name);
  ui.uploadStatus.textContent = `Uploading ${main.name} (${Math.round(main.size / 1024)} KiB)…`;
  say(ui.uploadStatus.textContent);
  let stored;
  try {
    stored = await storeModel(form);
  } catch (e) {
    ui.uploadStatus.textContent = `Upload failed: ${e.message}`;
    showError(version, e, false);
    return;
  }
  const previousObjects = scene.objects || [];
  ui.uploadStatus.textContent = `Stored as ${stored.id}: ${stored.vertices} vertices, ` +
    `${stored.triangles} triangles, ${stored.bytes} bytes`;
  say(`Uploaded ${main.name}: ${stored.vertices} vertices, ${stored.triangles} triangles`);
  const name = main.name.replace(/\.[^.]*$/, '') || 'model';
  scene.objects = [{ name, ref: stored.id }];
  // A file with its own materials (MTL, glTF) keeps them; others get the current material.
  if (!file.mtl_part && !['gltf', 'glb'].includes(file.format)) {
    const current = previousObjects[0];
    scene.objects[0].material = clone(current ? materialOf(current) : { ...DEFAULT_MATERIAL, diffuse: [0.85, 0.82, 0.76, 1] });
  }
  showUploadedInPicker(main.name);
  // Model files are y-up by convention (glTF requires it, most OBJ and PLY files follow it).
  scene.camera = { fit: { azimuth: 20, elevation: 15 }, fov_y: scene.camera?.fov_y ?? 40 };
  glGeometry.key = null;
  sceneChanged('load');
}
ui.modelFile.addEventListener('change', () => {
  if (ui.modelFile.files.length) uploadFiles(ui.modelFile.files);
});
document.addEventListener('dragover', (e) => {
  e.preventDefault();
  document.body.classList.add('drop-target');
});
document.addEventListener('dragleave', (e) => {
  if (!e.relatedTarget) document.body.classList.remove('drop-target');
});
document.addEventListener('drop', (e) => {
  e.preventDefault();
  document.body.classList.remove('drop-target');
  if (e.dataTransfer?.files.length) uploadFiles(e.dataTransfer.files);
});

// ---- curl and downloads ----

async function copy(text, what) {
  ui.curl.value = text;
  try {
    if (!navigator.clipboard) throw new Error('no clipboard');
    await navigator.clipboard.writeText(text);
    say(`Copied the ${what} request as curl`);
  } catch {
    // No asynchronous clipboard (permission, insecure origin): the selection's copy command,
    // which the click that got us here allows.
    ui.curl.focus();
    ui.curl.select();
    const copied = document.execCommand?.('copy');
    say(copied ? `Copied the ${what} request as curl`
               : `The ${what} request as curl is in the box below, selected (the clipboard is not available here)`);
  }
}
$('copy-curl').addEventListener('click', () => {
  if (lastRender) copy(curlCommand('v1/render', lastRender, 'lightcast.png'), 'render');
});
$('copy-curl-colors').addEventListener('click', () => {
  const body = lastColors || colorsBody(scene);
  copy(curlCommand('v1/vertex-colors', body, 'lightcast-colors.json'), 'vertex-colors');
});

function download(url, name) {
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
}
$('download-image').addEventListener('click', () => {
  if (!renderUrl) return;
  // The format the server answered (output.format may ask for jpeg, tiff, exr or webp).
  const format = lastRender?.output?.format || 'png';
  download(renderUrl, `lightcast.${format === 'jpeg' ? 'jpg' : format}`);
});
$('download-scene').addEventListener('click', () => {
  const url = URL.createObjectURL(new Blob([ui.json.value], { type: 'application/json' }));
  download(url, 'scene.json');
  setTimeout(() => URL.revokeObjectURL(url), 10000);
});
$('download-glb').addEventListener('click', async () => {
  const body = clone(scene);
  body.vertex_output = { ...(body.vertex_output || {}), format: 'glb' };
  say('Baking the GLB…');
  try {
    const { response } = await postScene('v1/vertex-colors', body, 'model/gltf-binary');
    const url = URL.createObjectURL(await response.blob());
    download(url, 'lightcast.glb');
    setTimeout(() => URL.revokeObjectURL(url), 10000);
    say('GLB downloaded: the lit colours baked into COLOR_0');
  } catch (e) {
    showError(version, e);
  }
});

// camera.fit from the current direction, resolved by /v1/validate to an explicit camera.
$('frame-scene').addEventListener('click', () => {
  const c = explicitCamera(scene);
  const up = m4.normalize(c.up);
  const from = m4.normalize(m4.sub(c.position, c.target));
  const elevation = (Math.asin(Math.max(-1, Math.min(1, m4.dot(from, up)))) * 180) / Math.PI;
  // Azimuth in fit's orbit frame (docs/API.md, camera.fit): from +z at 0 for up +y, from -y for
  // up +z, 90 from +x; for another up, from fit's default side.
  let azimuth = 0;
  if (up[1] > 0.999) azimuth = (Math.atan2(from[0], from[2]) * 180) / Math.PI;
  else if (up[2] > 0.999) azimuth = (Math.atan2(from[0], -from[1]) * 180) / Math.PI;
  const fit = { azimuth: Math.round(azimuth * 100) / 100, elevation: Math.round(Math.max(-89, Math.min(89, elevation)) * 100) / 100 };
  scene.camera = { fit, up: c.up };
  for (const k of ['projection', 'fov_y']) if (c[k] !== undefined) scene.camera[k] = c[k];
  if (c.projection === 'orthographic') delete scene.camera.fov_y;
  say('Framing the scene (camera.fit)…');
  sceneChanged('controls');
});

window.addEventListener('resize', layoutViews);
if (!gl.ok) say('WebGL2 is not available in this browser: only the server image is shown.');
loadExamples();
