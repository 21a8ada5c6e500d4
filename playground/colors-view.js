// The WebGL view: POST v1/vertex-colors of each scene version (one request in flight), the
// server's per-vertex colours drawn on its geometry. Positions and indices are asked for only
// when the geometry can have changed (scene-geometry.js); otherwise the colours alone.
import { Channel } from './api.js';
import { clone } from './json-text.js';
import { decodeBase64 } from './base64.js';
import { geometryKey, ownersOf, modelMatrix, meshArray } from './scene-geometry.js';
import { postScene } from './stored-models.js';
import { showTimings } from './timings.js';

// The vertex-colors request for a scene: base64 bytes in JSON, only `fields` if given.
export function colorsBody(s, fields) {
  const body = { ...s };   // s is not changed: a shallow copy (a big inline mesh is not copied)
  body.vertex_output = { ...(s.vertex_output || {}), encoding: 'base64-unorm8', format: 'json' };
  if (fields) body.vertex_output.fields = fields;
  return body;
}

// afterDraw: called after each frame (the light handles follow the camera).
export function setupColorsView(app, afterDraw) {
  const { ui, gl } = app;
  let glGeometry = { key: null, counts: [], owners: [] };
  let lastColors = null;        // the body of the last vertex-colors answer drawn

  const channel = new Channel(ui.glView, async (state) => {
    const key = geometryKey(state.scene);
    const full = key !== glGeometry.key;
    const body = colorsBody(state.scene, full ? ['colors', 'back_colors', 'positions', 'indices']
                                              : ['colors', 'back_colors']);
    const { response, timings } = await postScene('v1/vertex-colors', body);
    return { answer: await response.json(), timings, full, key, body };
  }, (state, result) => {
    showTimings(ui.glTimings, result.timings);
    app.clearError(state.version);
    if (!gl.ok) return;
    const objects = result.answer.objects;
    if (result.full) {
      setGlGeometry(state.scene, objects, result.key);
    } else if (objects.length !== glGeometry.counts.length ||
               objects.some((o, j) => o.vertex_count !== glGeometry.counts[j])) {
      glGeometry.key = null;   // out of step: ask for the whole answer again
      channel.request({ version: app.version, scene: clone(app.scene) });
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
    app.showError(state.version, e);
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
    gl.draw(app.camera().viewProj, app.scene.image?.background);
    afterDraw();
  }

  return {
    request: (state) => channel.request(state),
    requestDraw,
    // A new scene (an example, an upload): the next answer brings its whole geometry.
    forgetGeometry() { glGeometry.key = null; },
    get body() { return lastColors; },        // the vertex-colors body of the colours drawn, or null
  };
}
