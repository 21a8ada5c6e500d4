// The canvas moves the scene's camera: drag orbits, right or shift drag pans, the wheel zooms;
// arrows orbit, shift+arrows pan, + and - zoom (camera-controls.js does the math).
import { explicitCamera, orbitCamera, panCamera, zoomCamera } from './camera-controls.js';

export function setupCameraInput(app) {
  const { canvas } = app.ui;

  function orbit(dx, dy) {
    orbitCamera(explicitCamera(app.scene), dx, dy);
    app.sceneChanged('camera');
  }
  function pan(dx, dy) {
    panCamera(explicitCamera(app.scene), dx, dy);
    app.sceneChanged('camera');
  }
  function zoom(factor) {
    if (zoomCamera(explicitCamera(app.scene), factor)) app.sceneChanged('camera');
  }

  let drag = null;
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    canvas.focus();
    canvas.setPointerCapture(e.pointerId);
    drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX;
    drag.y = e.clientY;
    if (drag.pan) pan(dx / canvas.clientHeight, dy / canvas.clientHeight);
    else orbit(dx * 0.01, dy * 0.01);
  });
  const endDrag = () => { drag = null; };
  canvas.addEventListener('pointerup', endDrag);
  canvas.addEventListener('pointercancel', endDrag);
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    zoom(Math.exp(Math.max(-100, Math.min(100, e.deltaY)) * 0.002));
  }, { passive: false });
  canvas.addEventListener('keydown', (e) => {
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
}
