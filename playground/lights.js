// The lights list: one `.light` form per scene light, read from either light form of the
// API (the `type` sugar, or GL's raw `position` with w) and written back as the sugar.
import { normalize, mul, sub, add, length, transformPoint, invert } from './mat4.js';

export const DEFAULT_LIGHT = { ambient: [0, 0, 0, 1], diffuse: [1, 1, 1, 1], specular: [1, 1, 1, 1] };

// What a light is, whatever its form: {type, position, direction, spot_direction, ...}.
export function lightView(l) {
  const v = {
    ambient: l.ambient || DEFAULT_LIGHT.ambient,
    diffuse: l.diffuse || DEFAULT_LIGHT.diffuse,
    specular: l.specular || DEFAULT_LIGHT.specular,
    attenuation: { constant: 1, linear: 0, quadratic: 0, ...(l.attenuation || {}) },
    spot_direction: l.spot_direction || [0, 0, -1],
    spot_cutoff: l.spot_cutoff ?? 180,
    spot_exponent: l.spot_exponent ?? 0,
    space: l.space || 'world',
  };
  if (l.type) {
    v.type = l.type;
    // A point or spot position may carry w (not 0): the point is (x/w, y/w, z/w), as the server reads it.
    const p = l.position;
    const w = p && p.length === 4 && p[3] ? p[3] : 1;
    v.position = p ? [p[0] / w, p[1] / w, p[2] / w] : [0, 0, 1];
    v.direction = l.direction || [0, 0, -1];
  } else {
    const p = l.position || [0, 0, 1, 0];
    const w = p.length === 4 ? p[3] : 1;
    if (w === 0) {
      v.type = 'directional';
      v.direction = [-p[0], -p[1], -p[2]];
      v.position = [p[0], p[1], p[2]];
    } else {
      v.type = v.spot_cutoff !== 180 ? 'spot' : 'point';
      v.position = [p[0] / w, p[1] / w, p[2] / w];
      v.direction = mul(v.position, -1);
    }
  }
  return v;
}

// The light rewritten in the sugar form, keeping what the user gave.
export function toSugar(l) {
  if (l.type) return l;
  const v = lightView(l);
  const out = { type: v.type };
  if (v.type === 'directional') out.direction = v.direction; else out.position = v.position;
  for (const k of ['ambient', 'diffuse', 'specular', 'attenuation', 'space']) if (k in l) out[k] = l[k];
  if (v.type === 'spot') {
    out.spot_direction = v.spot_direction;
    out.spot_cutoff = v.spot_cutoff;
    out.spot_exponent = v.spot_exponent;
  }
  return out;
}

// The camera as the light forms need it: {view (matrix), target (world), distance (eye to target)}.
// A point of the camera's target, in the light's own space (an eye-space light's is the view's).
function targetIn(v, camera) {
  const target = camera.target || [0, 0, 0];
  return v.space === 'eye' && camera.view ? transformPoint(camera.view, target, 1).slice(0, 3) : target;
}

// A light changed to `type`, placed sensibly relative to the camera's target (in the light's
// space): a directional light becomes a light where its handle was, on the side it came from.
export function withType(l, type, camera = {}) {
  const v = lightView(l);
  const out = { type };
  for (const k of ['ambient', 'diffuse', 'specular', 'space']) if (k in l) out[k] = l[k];
  const target = targetIn(v, camera);
  const position = v.type === 'directional'
    ? add(target, mul(normalize(v.direction), -0.6 * (camera.distance || 5))) : v.position;
  if (type === 'directional') {
    out.direction = v.type === 'directional' ? v.direction
      : round3(length(sub(target, position)) ? normalize(sub(target, position)) : [0, 0, -1]);
  } else {
    out.position = round3(position);
    if (l.attenuation) out.attenuation = l.attenuation;
  }
  if (type === 'spot') {
    out.spot_direction = v.type === 'spot' ? v.spot_direction
      : round3(length(sub(target, position)) ? normalize(sub(target, position)) : [0, 0, -1]);
    out.spot_cutoff = v.spot_cutoff !== 180 ? v.spot_cutoff : 30;
    out.spot_exponent = v.spot_exponent || 4;
  }
  return out;
}

// The light (sugar form) moved to `space`, staying where it is for the current camera: eye
// coordinates are the world's under the view matrix (GL_POSITION under the ModelView).
export function withSpace(l, space, camera = {}) {
  const v = lightView(l);
  const from = v.space, to = space;
  if (from === to) return l;
  if (to === 'world') delete l.space; else l.space = to;
  if (!camera.view) return l;
  const m = to === 'eye' ? camera.view : invert(camera.view);
  const vec = (p, w) => transformPoint(m, p, w).slice(0, 3);
  if (v.type === 'directional') l.direction = round3(normalize(vec(v.direction, 0)));
  else l.position = round3(vec(v.position, 1));
  if (v.type === 'spot') l.spot_direction = round3(normalize(vec(v.spot_direction, 0)));
  return l;
}

export const round3 = (a) => a.map((x) => Math.round(x * 1000) / 1000);

export function toHex(c) {
  return '#' + [0, 1, 2].map((k) => Math.max(0, Math.min(255, Math.round((c?.[k] ?? 0) * 255)))
    .toString(16).padStart(2, '0')).join('');
}
export function fromHex(hex, old) {
  const rgb = [1, 3, 5].map((k) => Math.round((parseInt(hex.slice(k, k + 2), 16) / 255) * 1000) / 1000);
  return old && old.length === 4 ? [...rgb, old[3]] : rgb;
}

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'text') e.textContent = v; else e.setAttribute(k, v);
  }
  e.append(...children);
  return e;
}

function numberInput(name, value, label, attrs = {}) {
  const input = el('input', { type: 'number', step: 'any', name, ...attrs });
  input.value = String(value);
  return el('label', {}, el('span', { text: label }), input);
}

function vecRow(title, name, vec) {
  return el('div', { class: 'vec', role: 'group', 'aria-label': title }, el('span', { text: title }),
    ...['x', 'y', 'z'].map((axis, k) => numberInput(`${name}-${axis}`, vec[k], axis)));
}

function select(name, value, options, label) {
  const s = el('select', { name });
  for (const o of options) s.append(el('option', { value: o, text: o }));
  s.value = value;
  return el('label', {}, el('span', { text: label + ' ' }), s);
}

function colorInput(name, value, label) {
  const input = el('input', { type: 'color', name });
  input.value = toHex(value);
  return el('label', {}, el('span', { text: label }), input);
}

export function lightElement(l, i) {
  const v = lightView(l);
  const swatch = el('span', { class: 'swatch', 'aria-hidden': 'true' });
  swatch.style.background = toHex(v.diffuse);
  const root = el('div', { class: 'light', 'data-index': String(i), role: 'group', 'aria-label': `Light ${i}` },
    el('div', { class: 'light-head' }, swatch, el('h3', { text: `Light ${i}: ${v.type}` }),
      el('button', { type: 'button', class: 'remove-light', 'aria-label': `Remove light ${i}`, text: 'Remove' })),
    el('div', { class: 'row' }, select('type', v.type, ['directional', 'point', 'spot'], 'Type'),
      select('space', v.space, ['world', 'eye'], 'Space')));
  if (v.type === 'directional') {
    root.append(vecRow('Direction (the way the light travels)', 'direction', v.direction));
  } else {
    root.append(vecRow('Position', 'position', v.position));
  }
  if (v.type === 'spot') {
    root.append(vecRow('Spot direction', 'spot_direction', v.spot_direction),
      el('div', { class: 'vec' }, numberInput('spot_cutoff', v.spot_cutoff, 'cutoff ° (0..90)'),
        numberInput('spot_exponent', v.spot_exponent, 'exponent (0..128)')));
  }
  root.append(el('div', { class: 'colors' }, colorInput('ambient', v.ambient, 'ambient'),
    colorInput('diffuse', v.diffuse, 'diffuse'), colorInput('specular', v.specular, 'specular')));
  if (v.type !== 'directional') {
    root.append(el('div', { class: 'vec', role: 'group', 'aria-label': 'Attenuation' }, el('span', { text: 'Attenuation 1 / (c + l·d + q·d²)' }),
      numberInput('attenuation-constant', v.attenuation.constant, 'c'),
      numberInput('attenuation-linear', v.attenuation.linear, 'l'),
      numberInput('attenuation-quadratic', v.attenuation.quadratic, 'q')));
  }
  return root;
}

// Applies one edited input to the scene's light; false when the value is not usable yet
// (an empty number field while typing).
// camera: {view, target, distance} (withType).
export function applyLightInput(lights, i, input, camera) {
  const name = input.name;
  if (name === 'type') {
    lights[i] = withType(lights[i], input.value, camera);
    return true;
  }
  let l = toSugar(lights[i]);
  lights[i] = l;
  if (name === 'space') {
    withSpace(l, input.value, camera);
    return true;
  }
  if (input.type === 'color') {
    l[name] = fromHex(input.value, l[name]);
    return true;
  }
  const value = input.valueAsNumber;
  if (!Number.isFinite(value)) return false;
  const m = /^(position|direction|spot_direction)-([xyz])$/.exec(name);
  if (m) {
    const v = lightView(l);
    const key = m[1];
    const vec = v[key].slice(0, 3);   // a position with w as the point it is
    vec['xyz'.indexOf(m[2])] = value;
    l[key] = vec;
  } else if (name.startsWith('attenuation-')) {
    l.attenuation = { ...(l.attenuation || {}), [name.slice(12)]: value };
  } else {
    l[name] = value;
  }
  return true;
}

// Puts a light's position/direction values into its existing inputs (after a gizmo drag),
// leaving the focused one alone.
export function syncLightInputs(container, i, l) {
  const root = container.querySelector(`.light[data-index="${i}"]`);
  if (!root) return;
  const v = lightView(l);
  for (const key of ['position', 'direction', 'spot_direction']) {
    ['x', 'y', 'z'].forEach((axis, k) => {
      const input = root.querySelector(`[name="${key}-${axis}"]`);
      if (input && input !== document.activeElement) input.value = String(v[key][k]);
    });
  }
}
