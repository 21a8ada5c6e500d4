// The WebGL2 view: the server's shaded meshes drawn with its per-vertex colours, no lighting
// of our own (the colours are lightcast's, as its GLB answer bakes them). Back faces take
// `back_colors` (two-sided lighting), flat-shaded objects one averaged colour per triangle,
// as the server's flat shading does.
import * as m4 from './mat4.js';

const meshVs = `#version 300 es
uniform mat4 u_mvp;
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec4 a_color;
layout(location = 2) in vec4 a_back;
out vec4 v_color;
out vec4 v_back;
void main() {
  v_color = a_color;
  v_back = a_back;
  gl_Position = u_mvp * vec4(a_position, 1.0);
}`;
const meshFs = `#version 300 es
precision mediump float;
in vec4 v_color;
in vec4 v_back;
out vec4 fragColor;
void main() { fragColor = vec4(gl_FrontFacing ? v_color.rgb : v_back.rgb, 1.0); }`;
const lineVs = `#version 300 es
uniform mat4 u_vp;
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_color;
out vec3 v_color;
void main() { v_color = a_color; gl_Position = u_vp * vec4(a_position, 1.0); }`;
const lineFs = `#version 300 es
precision mediump float;
in vec3 v_color;
out vec4 fragColor;
void main() { fragColor = vec4(v_color, 1.0); }`;

function program(gl, vs, fs) {
  const p = gl.createProgram();
  for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
    const s = gl.createShader(type);
    gl.shaderSource(s, src);
    gl.compileShader(s);
    gl.attachShader(p, s);
  }
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
  return p;
}

// The camera of a scene as matrices (defaults as docs/API.md gives them).
export function cameraMatrices(camera = {}, aspect) {
  const view = camera.view_matrix ||
    m4.lookAt(camera.position || [0, 0, 5], camera.target || [0, 0, 0], camera.up || [0, 1, 0]);
  let proj = camera.projection_matrix;
  if (!proj) {
    const near = camera.near ?? 0.1, far = camera.far ?? 1000;
    proj = camera.projection === 'orthographic'
      ? m4.orthographic(camera.height ?? 2, aspect, near, far)
      : m4.perspective(camera.fov_y ?? 45, aspect, near, far);
  }
  return { view, proj, viewProj: m4.multiply(proj, view) };
}

export class GlView {
  constructor(canvas) {
    this.canvas = canvas;
    const gl = canvas.getContext('webgl2', { preserveDrawingBuffer: true, antialias: true });
    this.gl = gl;
    if (!gl) return;
    this.meshProgram = program(gl, meshVs, meshFs);
    this.lineProgram = program(gl, lineVs, lineFs);
    this.objects = [];
    this.lineBuffer = gl.createBuffer();
    this.lineCount = 0;
  }

  get ok() { return !!this.gl; }

  // objects: [{model, positions (Float32Array), indices (Uint32Array), flat, frontFace, cull}]
  setGeometry(objects) {
    const gl = this.gl;
    for (const o of this.objects) {
      for (const b of [o.vao, o.posBuffer, o.colorBuffer, o.backBuffer, o.indexBuffer]) {
        if (b instanceof WebGLVertexArrayObject) gl.deleteVertexArray(b); else if (b) gl.deleteBuffer(b);
      }
    }
    this.objects = objects.map((src) => {
      const o = { ...src };
      let positions = src.positions;
      o.triangles = src.indices.length / 3;
      if (src.flat) {
        // One vertex per triangle corner so each triangle can have its own colour.
        positions = new Float32Array(src.indices.length * 3);
        src.indices.forEach((v, k) => positions.set(src.positions.subarray(v * 3, v * 3 + 3), k * 3));
      }
      o.vao = gl.createVertexArray();
      gl.bindVertexArray(o.vao);
      o.posBuffer = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, o.posBuffer);
      gl.bufferData(gl.ARRAY_BUFFER, positions, gl.STATIC_DRAW);
      gl.enableVertexAttribArray(0);
      gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
      o.colorBuffer = gl.createBuffer();
      o.backBuffer = gl.createBuffer();
      if (!src.flat) {
        o.indexBuffer = gl.createBuffer();
        gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, o.indexBuffer);
        gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, src.indices, gl.STATIC_DRAW);
      }
      gl.bindVertexArray(null);
      o.hasColors = false;
      return o;
    });
  }

  // colors[i] = {colors: Uint8Array RGBA8, backColors: Uint8Array | null} for object i.
  setColors(colors) {
    const gl = this.gl;
    this.objects.forEach((o, i) => {
      const c = colors[i];
      if (!c) return;
      let front = c.colors, back = c.backColors || c.colors;
      if (o.flat) {
        front = perTriangle(o.indices, front);
        back = back === c.colors ? front : perTriangle(o.indices, back);
      }
      gl.bindVertexArray(o.vao);
      gl.bindBuffer(gl.ARRAY_BUFFER, o.colorBuffer);
      gl.bufferData(gl.ARRAY_BUFFER, front, gl.DYNAMIC_DRAW);
      gl.enableVertexAttribArray(1);
      gl.vertexAttribPointer(1, 4, gl.UNSIGNED_BYTE, true, 0, 0);
      gl.bindBuffer(gl.ARRAY_BUFFER, o.backBuffer);
      gl.bufferData(gl.ARRAY_BUFFER, back, gl.DYNAMIC_DRAW);
      gl.enableVertexAttribArray(2);
      gl.vertexAttribPointer(2, 4, gl.UNSIGNED_BYTE, true, 0, 0);
      gl.bindVertexArray(null);
      o.hasColors = true;
    });
  }

  // Gizmo lines in world space: [{from, to, color}].
  setLines(lines) {
    const gl = this.gl;
    const data = new Float32Array(lines.length * 12);
    lines.forEach((l, k) => data.set([...l.from, ...l.color, ...l.to, ...l.color], k * 12));
    gl.bindBuffer(gl.ARRAY_BUFFER, this.lineBuffer);
    gl.bufferData(gl.ARRAY_BUFFER, data, gl.DYNAMIC_DRAW);
    this.lineCount = lines.length * 2;
  }

  resize() {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(this.canvas.clientWidth * dpr));
    const h = Math.max(1, Math.round(this.canvas.clientHeight * dpr));
    if (this.canvas.width !== w || this.canvas.height !== h) {
      this.canvas.width = w;
      this.canvas.height = h;
    }
  }

  draw(viewProj, background) {
    const gl = this.gl;
    if (!gl) return;
    this.resize();
    gl.viewport(0, 0, this.canvas.width, this.canvas.height);
    const [r, g, b] = background || [0, 0, 0, 1];
    gl.clearColor(r, g, b, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.useProgram(this.meshProgram);
    const loc = gl.getUniformLocation(this.meshProgram, 'u_mvp');
    for (const o of this.objects) {
      if (!o.hasColors) continue;
      gl.uniformMatrix4fv(loc, false, m4.multiply(viewProj, o.model));
      gl.frontFace(o.frontFace === 'cw' ? gl.CW : gl.CCW);
      if (o.cull === 'back' || o.cull === 'front') {
        gl.enable(gl.CULL_FACE);
        gl.cullFace(o.cull === 'back' ? gl.BACK : gl.FRONT);
      } else {
        gl.disable(gl.CULL_FACE);
      }
      gl.bindVertexArray(o.vao);
      if (o.flat) gl.drawArrays(gl.TRIANGLES, 0, o.indices.length);
      else gl.drawElements(gl.TRIANGLES, o.indices.length, gl.UNSIGNED_INT, 0);
    }
    gl.bindVertexArray(null);
    gl.frontFace(gl.CCW);
    gl.disable(gl.CULL_FACE);
    if (this.lineCount) {
      gl.disable(gl.DEPTH_TEST);
      gl.useProgram(this.lineProgram);
      gl.uniformMatrix4fv(gl.getUniformLocation(this.lineProgram, 'u_vp'), false, viewProj);
      gl.bindBuffer(gl.ARRAY_BUFFER, this.lineBuffer);
      gl.enableVertexAttribArray(0);
      gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 24, 0);
      gl.enableVertexAttribArray(1);
      gl.vertexAttribPointer(1, 3, gl.FLOAT, false, 24, 12);
      gl.drawArrays(gl.LINES, 0, this.lineCount);
      gl.disableVertexAttribArray(0);
      gl.disableVertexAttribArray(1);
    }
  }
}

function perTriangle(indices, colors) {
  const out = new Uint8Array(indices.length * 4);
  for (let t = 0; t < indices.length; t += 3) {
    for (let ch = 0; ch < 4; ++ch) {
      const v = Math.round((colors[indices[t] * 4 + ch] + colors[indices[t + 1] * 4 + ch] +
                            colors[indices[t + 2] * 4 + ch]) / 3);
      out[t * 4 + ch] = out[t * 4 + 4 + ch] = out[t * 4 + 8 + ch] = v;
    }
  }
  return out;
}
