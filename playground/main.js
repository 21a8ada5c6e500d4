// The lightcast playground: one scene (the JSON in the text box), controls that edit it, and
// two views that follow it: the server's image and a WebGL2 view of its per-vertex colours.
// This file wires the parts together; each module does one part, given `app`.
import { formatJson } from './json-text.js';
import { ApiError } from './api.js';
import { GlView, cameraMatrices } from './gl-view.js';
import { cameraView } from './camera-controls.js';
import { setupJsonEditor } from './json-editor.js';
import { setupErrors } from './errors.js';
import { setupRenderView } from './render-view.js';
import { setupColorsView } from './colors-view.js';
import { setupCameraInput } from './camera-input.js';
import { setupGizmos } from './gizmos.js';
import { setupViewSize } from './view-size.js';
import { setupLightControls } from './light-controls.js';
import { setupControls } from './controls.js';
import { setupExamples } from './examples.js';
import { setupModelUpload } from './model-upload.js';
import { setupReproduce } from './reproduce.js';
import { setupCameraFit } from './camera-fit.js';

const $ = (id) => document.getElementById(id);
const ui = {
  status: $('status'), example: $('example'), exampleDescription: $('example-description'),
  modelFile: $('model-file'), uploadStatus: $('upload-status'), lights: $('lights'),
  addLight: $('add-light'), renderView: $('render-view'), renderImage: $('render-image'),
  glView: $('gl-view'), glFrame: $('gl-frame'), canvas: $('gl-canvas'), json: $('scene-json'),
  highlight: $('json-highlight'), jsonStatus: $('json-status'), error: $('error'),
  timings: $('timings'), glTimings: $('gl-timings'), curl: $('curl-command'),
};

// What the parts share. They read app.scene when they need it (a new scene replaces the
// object) and call app.sceneChanged after editing it.
const app = {
  ui,
  gl: new GlView(ui.canvas),
  scene: { objects: [] },
  version: 0,                 // one more per change: answers carry theirs, older ones lose
  say(text) { ui.status.textContent = text; },
  sceneChanged,
  showError: (v, e, inScene) => errors.show(v, e, inScene),
  clearError: (v) => errors.clear(v),
  // The scene's camera as matrices at the image's aspect, and its position and target.
  aspect: () => (app.scene.image?.width ?? 640) / (app.scene.image?.height ?? 480),
  camera: () => cameraMatrices(app.scene.camera || {}, app.aspect()),
  cameraView: () => cameraView(app.scene.camera),
};

const editor = setupJsonEditor(app);
const errors = setupErrors(app, editor);
const renderView = setupRenderView(app);
const gizmos = setupGizmos(app);
const colorsView = setupColorsView(app, gizmos.place);
setupCameraInput(app);
const viewSize = setupViewSize(app, colorsView.requestDraw);
const lightControls = setupLightControls(app, gizmos.update);
const controls = setupControls(app, lightControls.build);
const examples = setupExamples(app);
setupModelUpload(app, examples.showUploaded);
setupReproduce(app, renderView, colorsView);
const cameraFit = setupCameraFit(app);

// ---- the scene changed: text, controls, views ----

// source: 'text' (typed JSON), 'controls' (a form field), 'camera' (orbit), 'load' (new scene).
let lastSceneText = null;
function sceneChanged(source) {
  // 'input' and 'change' of one edit, or a drag that does not move, change nothing.
  const text = JSON.stringify(app.scene);
  if (text === lastSceneText && source !== 'load') return;
  lastSceneText = text;
  app.version += 1;
  if (source === 'load') colorsView.forgetGeometry();
  if (source !== 'text') editor.showScene(() => formatJson(app.scene));
  if (source === 'text' || source === 'load') controls.build();
  viewSize.layout();
  // Several views answer several images (multipart/mixed, or an animation): the page shows one.
  const several = ['views', 'turntable'].find((k) => app.scene[k] !== undefined);
  if (several) {
    errors.show(app.version, new ApiError(0, 'playground', `the playground shows one view: remove ` +
      `"${several}" here (curl or the CLI answer every view, docs/API.md)`, `/${several}`));
    return;
  }
  if (app.scene.camera?.fit) {
    cameraFit.resolve();
    return;
  }
  // One copy of the scene as sent, for both views (from the text made above: no second copy).
  const state = { version: app.version, scene: JSON.parse(text) };
  renderView.request(state);
  colorsView.request(state);
  gizmos.update();
  colorsView.requestDraw();
}

if (!app.gl.ok) app.say('WebGL2 is not available in this browser: only the server image is shown.');
examples.loadAll();
