// The scene's camera as the mouse and keyboard move it: orbit, pan and zoom edit its
// position/target/up (and a fitted camera's near/far), which the server image then follows.
import * as m4 from './mat4.js';

// The eye and the point a view_matrix camera orbits: on its view axis, at the depth of the
// world's origin (where models usually are) when that is in front of it, else 5 ahead (the
// default camera's distance), so that orbiting turns about the scene and not about the eye.
function viewMatrixLook(v) {
  const inv = m4.invert(v);
  const eye = [inv[12], inv[13], inv[14]];
  const forward = m4.normalize([-v[2], -v[6], -v[10]]);
  const depth = m4.dot(m4.sub([0, 0, 0], eye), forward);
  return { eye, target: m4.add(eye, m4.mul(forward, depth > 1e-3 ? depth : 5)) };
}

// position/target/up of the scene's camera, made explicit (a view_matrix becomes its look-at).
export function explicitCamera(scene) {
  const c = scene.camera || (scene.camera = {});
  if (c.view_matrix) {
    const v = c.view_matrix;
    const { eye, target } = viewMatrixLook(v);
    c.position = r4(eye);
    c.target = r4(target);
    c.up = r4(m4.normalize([v[1], v[5], v[9]]));
    delete c.view_matrix;
  }
  c.position = c.position || [0, 0, 5];
  c.target = c.target || [0, 0, 0];
  c.up = c.up || [0, 1, 0];
  return c;
}

// Camera numbers kept short in the JSON, relative to their size (a tiny model keeps its near > 0).
const sig = (x) => Number(x.toPrecision(6));
const r4 = (a) => a.map(sig);

// Turns the eye about the target: dx about `up`, dy about the camera's right axis (radians).
export function orbitCamera(c, dx, dy) {
  const up = m4.normalize(c.up);
  let offset = m4.sub(c.position, c.target);
  offset = m4.rotateAbout(offset, up, -dx);
  const right = m4.normalize(m4.cross(up, offset));
  const turned = m4.rotateAbout(offset, right, dy);
  // Stop short of the poles, where the view direction would meet `up`.
  if (Math.abs(m4.dot(m4.normalize(turned), up)) < 0.995) offset = turned;
  c.position = r4(m4.add(c.target, offset));
}

// Moves eye and target together by fractions of the view's height.
export function panCamera(c, dx, dy) {
  const offset = m4.sub(c.position, c.target);
  const dist = m4.length(offset);
  const forward = m4.normalize(m4.mul(offset, -1));
  const right = m4.normalize(m4.cross(forward, c.up));
  const up = m4.cross(right, forward);
  const k = (c.projection === 'orthographic' ? (c.height ?? 2) : 2 * dist * Math.tan(((c.fov_y ?? 45) * Math.PI) / 360));
  const move = m4.add(m4.mul(right, -dx * k), m4.mul(up, dy * k));
  c.position = r4(m4.add(c.position, move));
  c.target = r4(m4.add(c.target, move));
}

// Scales the eye's distance to the target (or an orthographic height); false if it cannot.
export function zoomCamera(c, factor) {
  if (c.projection === 'orthographic') {
    c.height = sig((c.height ?? 2) * factor);
  } else {
    const offset = m4.mul(m4.sub(c.position, c.target), factor);
    if (m4.length(offset) < 1e-3) return false;
    c.position = r4(m4.add(c.target, offset));
    // A fitted camera's near and far bracket the model: they move with the eye.
    for (const k of ['near', 'far']) if (typeof c[k] === 'number') c[k] = sig(c[k] * factor);
  }
  return true;
}

// The camera's position/target without changing the scene (for display).
export function cameraView(camera) {
  const c = camera || {};
  if (c.view_matrix) {
    const { eye, target } = viewMatrixLook(c.view_matrix);
    return { position: eye, target };
  }
  return { position: c.position || [0, 0, 5], target: c.target || [0, 0, 0] };
}
