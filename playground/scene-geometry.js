// What the WebGL view needs to know of a scene's objects: when the shaded vertex set can have
// changed, which scene object an answer object comes from, model matrices, inline arrays.
import * as m4 from './mat4.js';
import { decodeBase64 } from './base64.js';

// What decides the shaded vertex set and the model matrices: everything of the objects but
// their materials (a change of those, of lights or of the camera needs the colours only).
export function geometryKey(s) {
  return JSON.stringify((s.objects || []).map((o) => {
    const { material, back_material, color_material, flat_color, interpolation, ...rest } = o;
    return rest;
  })) + JSON.stringify(s.shading ?? null);
}

// The scene object each answer object comes from (files expand to "<name>/<piece>").
export function ownersOf(s, answerObjects) {
  const names = (s.objects || []).map((o, i) => o.name ?? `object${i}`);
  let i = 0;
  return answerObjects.map((a) => {
    for (let k = i; k < names.length; ++k) {
      if (a.name === names[k] || a.name.startsWith(names[k] + '/')) { i = k; return k; }
    }
    return Math.min(i, names.length - 1);
  });
}

export function modelMatrix(t) {
  if (Array.isArray(t)) return t;
  if (!t) return m4.identity();
  let m = m4.identity();
  if (t.translate) m = m4.multiply(m, m4.translate(t.translate));
  if (t.rotate) m = m4.multiply(m, m4.rotate(t.rotate[0], t.rotate.slice(1)));
  if (t.scale) m = m4.multiply(m, m4.scale(t.scale));
  return m;
}

export function meshArray(mesh, key, Type) {
  if (mesh?.[key + '_b64']) return new Type(decodeBase64(mesh[key + '_b64']).buffer);
  if (Array.isArray(mesh?.[key])) return new Type(mesh[key]);
  return null;
}
