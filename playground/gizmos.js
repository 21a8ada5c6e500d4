// Light gizmos: focusable handles over the canvas, dragged or moved by keyboard, and the
// lines the WebGL view draws for a light's direction.
import * as m4 from './mat4.js';
import { syncLightInputs, lightView, toSugar, toHex, round3 } from './lights.js';

export function setupGizmos(app) {
  const { ui, gl } = app;

  // A light's handle in world space: its position (point, spot), or for a directional light a
  // point on the sphere around the target, on the side the light comes from.
  function handleOf(l) {
    const v = lightView(l);
    const { view } = app.camera();
    const inv = m4.invert(view);
    const c = app.cameraView();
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
    const l = toSugar(app.scene.lights[i]);
    app.scene.lights[i] = l;
    const v = lightView(l);
    const { view } = app.camera();
    const c = app.cameraView();
    if (v.type === 'directional') {
      let dir = m4.normalize(m4.sub(c.target, world));
      if (v.space === 'eye') dir = m4.normalize(m4.transformPoint(view, dir, 0).slice(0, 3));
      l.direction = round3(dir);
    } else {
      l.position = round3(v.space === 'eye' ? m4.transformPoint(view, world, 1).slice(0, 3) : world);
    }
    syncLightInputs(ui.lights, i, l);
    app.sceneChanged('controls');
  }

  function toScreen(world) {
    const p = m4.transformPoint(app.camera().viewProj, world, 1);
    if (p[3] <= 0) return null;
    return [(p[0] / p[3] * 0.5 + 0.5) * ui.canvas.clientWidth, (0.5 - p[1] / p[3] * 0.5) * ui.canvas.clientHeight];
  }

  // The point under the pointer on the plane facing the camera through `through`.
  function unproject(x, y, through) {
    const inv = m4.invert(app.camera().viewProj);
    const nx = (x / ui.canvas.clientWidth) * 2 - 1, ny = 1 - (y / ui.canvas.clientHeight) * 2;
    const a = m4.transformPoint(inv, [nx, ny, -1], 1), b = m4.transformPoint(inv, [nx, ny, 1], 1);
    const p0 = a.slice(0, 3).map((v) => v / a[3]), p1 = b.slice(0, 3).map((v) => v / b[3]);
    const c = app.cameraView();
    const n = m4.normalize(m4.sub(c.target, c.position));
    const d = m4.sub(p1, p0);
    const denom = m4.dot(n, d);
    if (Math.abs(denom) < 1e-9) return null;
    const t = m4.dot(n, m4.sub(through, p0)) / denom;
    return m4.add(p0, m4.mul(d, t));
  }

  const gizmos = [];

  // One handle per light of the scene, styled as its light; the direction lines for the view.
  function update() {
    const lights = app.scene.lights || [];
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
        const h = handleOf(app.scene.lights[i]);
        const p = unproject(e.clientX - rect.left, e.clientY - rect.top, h.world);
        if (p) moveLight(i, p);
      });
      const stop = () => { b.dragging = false; };
      b.addEventListener('pointerup', stop);
      b.addEventListener('pointercancel', stop);
      b.addEventListener('keydown', (e) => {
        const h = handleOf(app.scene.lights[i]);
        const c = app.cameraView();
        const offset = m4.sub(c.position, c.target);
        const forward = m4.normalize(m4.mul(offset, -1));
        const right = m4.normalize(m4.cross(forward, app.scene.camera?.up || [0, 1, 0]));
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
        lines.push({ from: app.cameraView().target, to: h.world, color });
      } else if (h.type === 'spot') {
        let dir = m4.normalize(h.v.spot_direction);
        if (h.v.space === 'eye') dir = m4.normalize(m4.transformPoint(m4.invert(app.camera().view), dir, 0).slice(0, 3));
        const c = app.cameraView();
        lines.push({ from: h.world, to: m4.add(h.world, m4.mul(dir, 0.3 * m4.length(m4.sub(c.position, c.target)))), color });
      }
    });
    if (gl.ok) gl.setLines(lines);
  }

  // The handles at their lights' places on the canvas (after each frame).
  function place() {
    (app.scene.lights || []).forEach((l, i) => {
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

  return { update, place };
}
