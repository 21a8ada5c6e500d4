// The GLB answer in three.js's GLTFLoader, in headless Chromium (Debian's /usr/bin/chromium,
// driven by puppeteer-core): per object the meshes, vertex counts and COLOR_0 values of the
// JSON answer of the same scene, unlit materials (MeshBasicMaterial), no console errors; and
// for Gouraud-shaded scenes, three.js's render of the GLB (from its camera, no sRGB encoding)
// against lightcast's own render of the scene, pixel by pixel.
//   node three_glb_test.mjs --npm DIR --lightcast CLI --work DIR [--chromium PATH] SCENE.json...
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { baseName, check, finish, npmRequire, parseArgs, render, vertexColors } from './lib.mjs';

const { options, scenes } = parseArgs(process.argv.slice(2));
const here = path.dirname(fileURLToPath(import.meta.url));
const puppeteer = npmRequire(options.npm)('puppeteer-core');
const chromium = options.chromium ?? process.env.CHROMIUM ?? '/usr/bin/chromium';

// The page, three.js and the answers, from one local origin (module scripts need HTTP).
const types = { '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript',
                '.glb': 'model/gltf-binary', '.json': 'application/json', '.png': 'image/png' };
const server = http.createServer((req, res) => {
  const url = decodeURIComponent(new URL(req.url, 'http://x').pathname);
  let file = null;
  if (url === '/page.html') file = path.join(here, 'three_glb_page.html');
  else if (url.startsWith('/npm/')) file = path.join(options.npm, 'node_modules', url.slice(5));
  else if (url.startsWith('/work/')) file = path.join(options.work, url.slice(6));
  if (!file || file.includes('..') || !fs.existsSync(file)) {
    res.writeHead(404).end();
    return;
  }
  res.writeHead(200, { 'Content-Type': types[path.extname(file)] ?? 'application/octet-stream' });
  res.end(fs.readFileSync(file));
});
await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
const origin = `http://127.0.0.1:${server.address().port}`;

const browser = await puppeteer.launch({
  executablePath: chromium,
  headless: true,
  // Root in CI needs --no-sandbox; WebGL without a GPU is SwiftShader's.
  args: ['--no-sandbox', '--headless=new', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
         '--ignore-gpu-blocklist', '--disable-dev-shm-usage'],
});
const page = await browser.newPage();
const consoleErrors = [];
page.on('console', (m) => {
  if (m.type() === 'error') consoleErrors.push(m.text());
  else if (m.type() === 'warn') console.log(`console warning: ${m.text()}`);  // SwiftShader's notes
});
page.on('pageerror', (e) => consoleErrors.push(String(e)));
page.on('requestfailed', (r) => consoleErrors.push(`request failed: ${r.url()}`));
await page.goto(`${origin}/page.html`);
await page.waitForFunction('window.ready === true');


for (const scenePath of scenes) {
  const name = baseName(scenePath);
  const scene = JSON.parse(fs.readFileSync(scenePath, 'utf8'));
  vertexColors(options.lightcast, scenePath, path.join(options.work, `${name}.glb`));
  const answer = JSON.parse(vertexColors(options.lightcast, scenePath,
                                         path.join(options.work, `${name}.json`)));
  // lightcast's image is comparable where both interpolate vertex colours: Gouraud, 1 sample.
  const gouraud = (scene.shading ?? 'gouraud') === 'gouraud' && (scene.image?.samples ?? 1) === 1 &&
                  scene.objects.every((o) => (o.shading ?? 'gouraud') === 'gouraud');
  const width = scene.image?.width ?? 640, height = scene.image?.height ?? 480;
  if (gouraud) render(options.lightcast, scenePath, path.join(options.work, `${name}.png`));
  const report = await page.evaluate((args) => window.runTest(args), {
    glb: `/work/${name}.glb`, png: gouraud ? `/work/${name}.png` : null, width, height });

  // What the scene asks for, worked out here from the scene itself: one mesh per object
  // piece, two (front and back) for an uncull two-sided one.
  const twoSide = !!scene.lighting?.two_side;
  const objects = answer.objects;
  let expectedMeshes = 0;
  const pieceCull = (k) => {
    // Pieces of a file follow their object: map answer objects back by name prefix.
    const o = scene.objects.find((s) => objects[k].name === (s.name ?? '') ||
                                        objects[k].name.startsWith(`${s.name}/`));
    return o?.cull ?? 'none';
  };
  // Objects without vertices have no node: node j is the j-th object with vertices.
  let j = 0;
  for (let k = 0; k < objects.length; ++k) {
    if (objects[k].vertex_count === 0) continue;
    const cull = pieceCull(k);
    const n = twoSide && cull === 'none' ? 2 : 1;
    expectedMeshes += n;
    const node = report.nodes[j++];
    check(node && node.name === objects[k].name, `${name}: node ${k} is named ${node?.name}, not ${objects[k].name}`);
    if (!node) continue;
    check(node.meshes.length === n, `${name}/${node.name}: ${node.meshes.length} meshes, expected ${n}`);
    node.meshes.forEach((m, p) => {
      const what = `${name}/${node.name} mesh ${p}`;
      check(m.material === 'MeshBasicMaterial', `${what}: material ${m.material}, not unlit`);
      check(m.vertexColors === true, `${what}: vertexColors off`);
      check(m.vertices === objects[k].vertex_count, `${what}: ${m.vertices} vertices, answer has ${objects[k].vertex_count}`);
      check(m.colorItemSize === 4, `${what}: colour attribute of ${m.colorItemSize} components`);
      const back = twoSide && (p === 1 || cull === 'front');
      const want = back ? objects[k].back_colors : objects[k].colors;
      let mismatches = 0;
      for (let c = 0; c < want.length; ++c) {
        if (m.colors[c] !== Math.fround(Math.min(1, Math.max(0, want[c])))) mismatches += 1;
      }
      check(m.colors.length === want.length && mismatches === 0,
            `${what}: ${mismatches} of ${want.length} COLOR_0 values differ from the JSON answer's ${back ? 'back_colors' : 'colors'}`);
    });
  }
  check(report.nodes.length === j + 1 && report.nodes[j].isCamera,
        `${name}: ${report.nodes.length} nodes, expected ${j} objects and the camera`);
  check(report.meshes === expectedMeshes, `${name}: three.js made ${report.meshes} meshes, expected ${expectedMeshes}`);
  check(report.cameras === 1, `${name}: ${report.cameras} cameras`);
  console.log(`${name}: three.js r${report.threeVersion}: ${report.meshes} meshes, ` +
              `${objects.reduce((s, o) => s + o.vertex_count, 0)} vertices`);
  if (report.render) {
    const r = report.render;
    console.log(`${name}: render vs lightcast's: ${r.lit} pixels lit in either, ${r.differ} differ by more ` +
                `than 4 in a channel, mean |diff| ${r.meanDiff.toFixed(3)} (of 255), max ${r.maxDiff}`);
    check(r.lit > 0.05 * width * height, `${name}: only ${r.lit} lit pixels`);
    // Edge pixels may fall either way of a triangle's edge (covered in one image only); inside,
    // both interpolate the same vertex colours perspective-correctly, to rounding.
    check(r.differ <= 0.01 * r.lit, `${name}: ${r.differ} pixels differ by more than 4`);
    check(r.meanDiff <= 1.0, `${name}: mean difference ${r.meanDiff}`);
  }
}
check(consoleErrors.length === 0, `console errors: ${consoleErrors.join(' | ')}`);
await browser.close();
server.close();
finish('three_glb');
