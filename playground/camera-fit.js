// camera.fit: a scene that asks for it gets the explicit camera the server fits, and the
// Frame the scene button asks for a fit from the current side.
import * as m4 from './mat4.js';
import { explicitCamera } from './camera-controls.js';
import { postScene } from './stored-models.js';

function round3Camera(c) {
  const out = { ...c };
  for (const k of ['position', 'target', 'up']) if (out[k]) out[k] = out[k].map((x) => Number(x.toPrecision(6)));
  for (const k of ['near', 'far', 'height']) if (typeof out[k] === 'number') out[k] = Number(out[k].toPrecision(6));
  return out;
}

export function setupCameraFit(app) {
  let fitPending = false;

  // camera.fit -> the explicit camera /v1/validate computes, so that orbiting can start from it.
  async function resolve() {
    if (fitPending) return;
    fitPending = true;
    const v = app.version;
    try {
      const { response } = await postScene('v1/validate', app.scene);
      const fitted = (await response.json()).scene.camera;
      fitPending = false;
      if (app.scene.camera?.fit) {
        app.scene.camera = round3Camera(fitted);
        app.sceneChanged('controls');
      }
    } catch (e) {
      fitPending = false;
      app.showError(v, e);
    }
  }

  // camera.fit from the current direction, resolved by /v1/validate to an explicit camera.
  document.getElementById('frame-scene').addEventListener('click', () => {
    const scene = app.scene;
    const c = explicitCamera(scene);
    const up = m4.normalize(c.up);
    const from = m4.normalize(m4.sub(c.position, c.target));
    const elevation = (Math.asin(Math.max(-1, Math.min(1, m4.dot(from, up)))) * 180) / Math.PI;
    // Azimuth in fit's orbit frame (docs/API.md, camera.fit): from +z at 0 and from +x at 90 for
    // up +y, both turned by the shortest rotation taking +y to up (up +z: 0 from -y, 90 from +x).
    let zero = [0, 0, 1], ninety = [1, 0, 0];
    const axis = m4.cross([0, 1, 0], up);
    const s = m4.length(axis);
    if (s > 1e-9) {
      const n = m4.mul(axis, 1 / s), angle = Math.atan2(s, up[1]);
      zero = m4.rotateAbout(zero, n, angle);
      ninety = m4.rotateAbout(ninety, n, angle);
    }
    // up -y: no single shortest rotation; the side stays fit's default.
    const azimuth = s > 1e-9 || up[1] > 0
      ? (Math.atan2(m4.dot(from, ninety), m4.dot(from, zero)) * 180) / Math.PI : 0;
    const fit = { azimuth: Math.round(azimuth * 100) / 100, elevation: Math.round(Math.max(-89, Math.min(89, elevation)) * 100) / 100 };
    scene.camera = { fit, up: c.up };
    for (const k of ['projection', 'fov_y']) if (c[k] !== undefined) scene.camera[k] = c[k];
    if (c.projection === 'orthographic') delete scene.camera.fov_y;
    app.say('Framing the scene (camera.fit)…');
    app.sceneChanged('controls');
  });

  return { resolve };
}
