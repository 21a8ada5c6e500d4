// The playground page (issue 15) in headless Chromium (Debian's /usr/bin/chromium, driven by
// puppeteer-core) against a real lightcast-server: it opens lit and rendered; the bunny loaded
// from the file input goes through the geometry store; moving a light and orbiting change the
// server image, and the WebGL view shows lit pixels where the server image has the surface;
// an invalid spot cutoff shows the server's error at its JSON Pointer, highlighted; "copy as
// curl" reproduces the image byte for byte with curl; the downloads; the keyboard; 1280x720 and
// a phone; no console errors and no request to any other origin. A screenshot of each step goes
// to --work.
//   node playground_test.mjs --npm DIR --work DIR (--server BIN | --url URL) [--chromium PATH]
//                            [--bunny FILE.obj]
import { execFileSync, spawn } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import readline from 'node:readline';
import { check, finish, npmRequire } from './lib.mjs';

const options = {};
for (let i = 2; i < process.argv.length; i += 2) options[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
for (const required of ['npm', 'work']) {
  if (!options[required]) throw new Error(`--${required} is required`);
}
if (!options.server === !options.url) throw new Error('give one of --server and --url');
const work = options.work;
fs.rmSync(work, { recursive: true, force: true });
fs.mkdirSync(work, { recursive: true });
const bunny = options.bunny ?? '/usr/share/glmark2/models/bunny.obj';
const puppeteer = npmRequire(options.npm)('puppeteer-core');

// The server: the binary on an ephemeral loopback port, or one already running (the container).
let server = null;
let origin = options.url?.replace(/\/$/, '');
if (options.server) {
  server = spawn(options.server, ['--host', '127.0.0.1', '--port', '0'],
                 { stdio: ['ignore', 'pipe', 'inherit'] });
  // The "listening" log line says the port; every later line is read and dropped (a full pipe
  // would stop the server).
  origin = await new Promise((resolve, reject) => {
    const lines = readline.createInterface({ input: server.stdout });
    const timer = setTimeout(() => reject(new Error('lightcast-server did not say it listens')), 20000);
    lines.on('line', (line) => {
      try {
        const entry = JSON.parse(line);
        if (entry.event === 'listening') {
          clearTimeout(timer);
          resolve(`http://127.0.0.1:${entry.port}`);
        }
      } catch { /* not JSON */ }
    });
    server.on('exit', (code) => reject(new Error(`lightcast-server exited with ${code}`)));
  });
}
const stopServer = () => server?.kill('SIGTERM');
process.on('exit', stopServer);

const browser = await puppeteer.launch({
  executablePath: options.chromium ?? process.env.CHROMIUM ?? '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--headless=new', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
         '--ignore-gpu-blocklist', '--disable-dev-shm-usage'],
});
await browser.defaultBrowserContext().overridePermissions(origin, ['clipboard-read', 'clipboard-write', 'clipboard-sanitized-write']);
const page = await browser.newPage();
await page.setViewport({ width: 1280, height: 720 });
const downloads = path.join(work, 'downloads');
fs.mkdirSync(downloads);
const cdp = await page.createCDPSession();
await cdp.send('Browser.setDownloadBehavior', { behavior: 'allow', downloadPath: downloads });

// What the console says. A 422 the test provokes on purpose makes Chromium log "Failed to load
// resource: ... 422"; only that one is expected, and only while `expect422` is on.
const consoleErrors = [];
let expect422 = false;
page.on('console', (m) => {
  const text = m.text();
  if (m.type() === 'error') {
    if (expect422 && /status of 422/.test(text)) return;
    consoleErrors.push(text);
  } else if (m.type() === 'warn' || m.type() === 'warning') {
    consoleErrors.push(`warning: ${text}`);
  }
});
page.on('pageerror', (e) => consoleErrors.push(`page error: ${e}`));
page.on('requestfailed', (r) => {
  // A request the page superseded (latest state wins) may be aborted; anything else is a fault.
  if (r.failure()?.errorText !== 'net::ERR_ABORTED') consoleErrors.push(`request failed: ${r.url()} ${r.failure()?.errorText}`);
});
const foreign = [];
const apiCalls = [];
// Behind the load balancer an upload and the renders using it must reach one replica: every API
// request of the page names the same X-Lightcast-Affinity key (docs/API.md).
const affinityKeys = new Set();
page.on('request', (r) => {
  const url = r.url();
  if (!url.startsWith(`${origin}/`) && !url.startsWith('data:') && !url.startsWith('blob:')) foreign.push(url);
  const api = new URL(url, origin).pathname;
  if (api.startsWith('/v1/')) {
    apiCalls.push(`${r.method()} ${api}`);
    affinityKeys.add(r.headers()['x-lightcast-affinity'] ?? '(none)');
  }
});
let shot = 0;
async function screenshot(name) {
  shot += 1;
  const file = path.join(work, `${String(shot).padStart(2, '0')}-${name}.png`);
  await page.screenshot({ path: file, fullPage: true });
  console.log(`screenshot ${file}`);
}

// Both views idle, with at least `renders` images and `updates` colour answers shown.
async function settled(renders, updates, what, polling = 100) {
  try {
    await page.waitForFunction((r, u) => {
      const rv = document.querySelector('#render-view');
      const gv = document.querySelector('#gl-view');
      return rv && gv && !rv.hasAttribute('data-busy') && !gv.hasAttribute('data-busy') &&
             Number(rv.dataset.renders) >= r && Number(gv.dataset.updates) >= u;
    }, { timeout: 60000, polling }, renders, updates);
  } catch (e) {
    const state = await page.evaluate(() => ({
      render: document.querySelector('#render-view')?.outerHTML.slice(0, 200),
      gl: document.querySelector('#gl-view')?.outerHTML.slice(0, 200),
      error: document.querySelector('#error')?.textContent }));
    throw new Error(`${what}: the views did not settle (${JSON.stringify(state)}): ${e.message}`);
  }
  return counts();
}
async function counts() {
  return page.evaluate(() => ({
    renders: Number(document.querySelector('#render-view').dataset.renders),
    updates: Number(document.querySelector('#gl-view').dataset.updates) }));
}

// In the page: the server image and the WebGL canvas drawn into 2D canvases of one size, so that
// they can be compared; the scene's background as 8-bit RGB.
await page.evaluateOnNewDocument(() => {
  // Whether a PNG (base64) has exactly the pixels of the server image shown, at its own size.
  window.__samePixels = (base64) => new Promise((resolve) => {
    const shown = document.querySelector('#render-image');
    const other = new Image();
    other.onload = () => {
      if (other.naturalWidth !== shown.naturalWidth || other.naturalHeight !== shown.naturalHeight) {
        resolve(`size ${other.naturalWidth}x${other.naturalHeight}, shown ${shown.naturalWidth}x${shown.naturalHeight}`);
        return;
      }
      const w = shown.naturalWidth, h = shown.naturalHeight;
      const a = window.__pixels(shown, w, h), b = window.__pixels(other, w, h);
      let differ = 0;
      for (let i = 0; i < a.length; ++i) differ += a[i] !== b[i];
      resolve(differ === 0 ? 'same' : `${differ} of ${a.length} channel values differ`);
    };
    other.onerror = () => resolve('not an image');
    other.src = `data:image/png;base64,${base64}`;
  });
  window.__pixels = (element, width, height) => {
    const canvas = document.createElement('canvas');
    canvas.width = width;
    canvas.height = height;
    const ctx = canvas.getContext('2d', { willReadFrequently: true });
    ctx.drawImage(element, 0, 0, width, height);
    return ctx.getImageData(0, 0, width, height).data;
  };
});
async function views() {
  return page.evaluate(() => {
    const img = document.querySelector('#render-image');
    const gl = document.querySelector('#gl-canvas');
    const scene = JSON.parse(document.querySelector('#scene-json').value);
    const bg = (scene.image?.background ?? [0, 0, 0, 1]).slice(0, 3).map((c) => Math.round(c * 255));
    const w = 160;
    const h = Math.max(1, Math.round(w * img.naturalHeight / img.naturalWidth));
    const a = window.__pixels(img, w, h);
    const b = window.__pixels(gl, w, h);
    let serverLit = 0, glLit = 0, both = 0, disagree = 0;
    const glColours = new Set();
    const near = (p, i) => Math.abs(p[i] - bg[0]) <= 6 && Math.abs(p[i + 1] - bg[1]) <= 6 && Math.abs(p[i + 2] - bg[2]) <= 6;
    for (let i = 0; i < a.length; i += 4) {
      const sa = !near(a, i), sb = !near(b, i);
      serverLit += sa;
      glLit += sb;
      both += sa && sb;
      disagree += sa !== sb;
      if (sb) glColours.add((b[i] << 16) | (b[i + 1] << 8) | b[i + 2]);
    }
    // Where both have the surface: how far apart the colours are (the largest channel's
    // difference), for scenes whose server image interpolates vertex colours as WebGL does.
    const diffs = [];
    for (let i = 0; i < a.length; i += 4) {
      if (near(a, i) || near(b, i)) continue;
      diffs.push(Math.max(Math.abs(a[i] - b[i]), Math.abs(a[i + 1] - b[i + 1]), Math.abs(a[i + 2] - b[i + 2])));
    }
    diffs.sort((x, y) => x - y);
    const meanDiff = diffs.reduce((t, d) => t + d, 0) / Math.max(1, diffs.length);
    const p90Diff = diffs.length ? diffs[Math.floor(0.9 * (diffs.length - 1))] : 0;
    const vertexLit = (scene.shading ?? 'gouraud') !== 'phong' &&
                      scene.objects.every((o) => (o.shading ?? scene.shading ?? 'gouraud') !== 'phong');
    return { w, h, pixels: w * h, serverLit, glLit, both, disagree, glColours: glColours.size,
             meanDiff, p90Diff, vertexLit,
             glSize: [gl.width, gl.height], imgSize: [img.naturalWidth, img.naturalHeight],
             server: Array.from(a) };
  });
}
function pixelsDiffer(a, b) {
  let n = 0;
  for (let i = 0; i < a.length; i += 4) {
    if (Math.abs(a[i] - b[i]) + Math.abs(a[i + 1] - b[i + 1]) + Math.abs(a[i + 2] - b[i + 2]) > 6) n += 1;
  }
  return n;
}
async function sceneJson() {
  return JSON.parse(await page.$eval('#scene-json', (t) => t.value));
}
// A field typed into as a person would: select what is there, type, Tab away (change fires).
async function typeInto(selector, text) {
  const field = await page.$(selector);
  check(field, `no ${selector}`);
  if (!field) return;
  await field.click({ clickCount: 3 });
  await page.keyboard.press('End');
  await page.keyboard.down('Shift');
  await page.keyboard.press('Home');
  await page.keyboard.up('Shift');
  await page.keyboard.type(text);
  await page.keyboard.press('Tab');
}
// The views agree where the surface is: the WebGL side covers the server image's silhouette.
function checkViewsAgree(v, what) {
  console.log(`${what}: server ${v.imgSize.join('x')}, WebGL ${v.glSize.join('x')}; of ${v.pixels} pixels ` +
              `${v.serverLit} lit on the server, ${v.glLit} in WebGL (${v.glColours} colours), ${v.disagree} disagree`);
  check(v.glLit > 0.03 * v.pixels, `${what}: the WebGL view has only ${v.glLit} lit pixels of ${v.pixels}`);
  check(v.glColours >= 50, `${what}: the WebGL view is near uniform (${v.glColours} colours)`);
  check(Math.abs(v.glSize[0] / v.glSize[1] - v.imgSize[0] / v.imgSize[1]) < 0.02,
        `${what}: the views' aspect ratios differ (${v.glSize} vs ${v.imgSize})`);
  // Silhouette edges fall either way at this scale; the same camera puts them in the same place.
  check(v.disagree <= 0.02 * v.pixels,
        `${what}: ${v.disagree} of ${v.pixels} pixels are surface in one view and background in the other`);
  if (v.vertexLit) {
    // Flat and Gouraud: the server interpolates the same vertex colours perspective-correctly, so
    // inside the surface the two agree to rounding and resampling (both scaled to 160 wide).
    console.log(`${what}: colours where both have the surface: mean difference ${v.meanDiff.toFixed(2)}, 90th percentile ${v.p90Diff} (of 255)`);
    check(v.meanDiff <= 3 && v.p90Diff <= 6, `${what}: the WebGL colours are not the server's (mean ${v.meanDiff.toFixed(2)}, p90 ${v.p90Diff})`);
  }
}

// 1. It opens with an example already lit and rendered.
await page.goto(`${origin}/`, { waitUntil: 'load' });
let c = await settled(1, 1, 'opening');
await screenshot('open');
let v = await views();
checkViewsAgree(v, 'opening scene');
check(v.serverLit > 0.03 * v.pixels, `opening scene: the server image has only ${v.serverLit} lit pixels`);
const examples = await page.$$eval('#example option', (o) => o.map((x) => x.value).filter(Boolean));
check(examples.length >= 4, `only ${examples.length} examples to pick from`);

// Every control has a name a screen reader can say, and the canvas takes the keyboard.
const unnamed = await page.evaluate(() => [...document.querySelectorAll('input, select, button, textarea, canvas[tabindex]')]
  .filter((e) => e.type !== 'hidden' && !(e.labels?.length) && !e.getAttribute('aria-label') &&
                 !e.getAttribute('aria-labelledby') && !e.getAttribute('title') && !(e.tagName === 'BUTTON' && e.textContent.trim()))
  .map((e) => e.id || e.name || e.outerHTML.slice(0, 60)));
check(unnamed.length === 0, `controls without an accessible name: ${unnamed.join(', ')}`);
check(await page.$eval('#gl-canvas', (e) => e.tabIndex >= 0), 'the WebGL canvas is not focusable');
// 1280x720: both views in the first screen.
const rects = await page.evaluate(() => ['#render-image', '#gl-canvas'].map((s) => {
  const r = document.querySelector(s).getBoundingClientRect();
  return { s, top: r.top, bottom: r.bottom, width: r.width, left: r.left, right: r.right };
}));
for (const r of rects) {
  check(r.width >= 200 && r.top >= 0 && r.top < 720 - 100 && r.right <= 1280,
        `1280x720: ${r.s} is not in the first screen (${JSON.stringify(r)})`);
}
check(await page.evaluate(() => document.documentElement.scrollWidth <= window.innerWidth),
      '1280x720: the page scrolls sideways');

// 2. The bunny from the file input: uploaded once to /v1/meshes, then used by reference.
const before = { renders: c.renders, updates: c.updates };
apiCalls.length = 0;
const input = await page.$('#model-file');
check(input, 'no #model-file input');
await input.uploadFile(bunny);
await page.waitForFunction(() => /[0-9a-f]{64}/.test(document.querySelector('#upload-status')?.textContent ?? ''),
                           { timeout: 60000 });
const id = (await page.$eval('#upload-status', (e) => e.textContent)).match(/[0-9a-f]{64}/)[0];
c = await settled(before.renders + 1, before.updates + 1, 'bunny');
let scene = await sceneJson();
check(scene.objects?.some((o) => o.ref === id), `the scene does not refer to the stored bunny ${id}`);
check(!JSON.stringify(scene).includes('"data"'), 'the scene still carries the model file inline');
check(apiCalls.filter((a) => a === 'POST /v1/meshes').length === 1,
      `the bunny was uploaded ${apiCalls.filter((a) => a === 'POST /v1/meshes').length} times`);
// The server holds it: as many triangles as the OBJ has faces (counted here from the file).
const faces = fs.readFileSync(bunny, 'utf8').split('\n').filter((l) => /^f\s/.test(l)).length;
const stored = await (await fetch(`${origin}/v1/meshes/${id}`)).json();
check(stored.triangles === faces, `stored bunny: ${stored.triangles} triangles, the OBJ has ${faces} faces`);
await screenshot('bunny');
v = await views();
checkViewsAgree(v, 'bunny');
let previous = v.server;

// 3. Move a light by its field: the server image changes, the JSON follows.
const lightCount = await page.$$eval('#lights .light', (l) => l.length);
check(lightCount >= 1, 'no light in the list');
const firstLight = '#lights .light[data-index="0"]';
const hasPosition = await page.$(`${firstLight} [name="position-x"]`);
const field = hasPosition ? 'position-x' : 'direction-x';
const moved = hasPosition ? '-4' : '0.9';
apiCalls.length = 0;
const moveStart = Date.now();
await typeInto(`${firstLight} [name="${field}"]`, moved);
c = await settled(c.renders + 1, c.updates + 1, 'light moved', 5);
console.log(`light moved: both views updated ${Date.now() - moveStart} ms after the value was typed ` +
            '(the bunny, 560x420 Phong, headless Chromium on SwiftShader)');
scene = await sceneJson();
const light = scene.lights[0];
const x = hasPosition ? light.position[0] : (light.direction ? light.direction[0] : -light.position[0]);
check(Math.abs(x - Number(moved)) < 1e-9, `the JSON's light 0 ${field} is ${x}, not ${moved}`);
v = await views();
const changed = pixelsDiffer(previous, v.server);
console.log(`light moved: ${changed} of ${v.pixels} server pixels changed`);
check(changed > 0.01 * v.pixels, `moving light 0 changed only ${changed} pixels of the server image`);
// A light change relights: the colours only, no new upload and no geometry sent again.
check(!apiCalls.includes('POST /v1/meshes'), 'moving a light uploaded the model again');
await screenshot('light-moved');
previous = v.server;

// 3a. The server forgets the bunny (as an eviction or a restart would): the next change is
// answered 422 unknown_ref, and the page uploads it again and retries, showing no error.
const deleted = await fetch(`${origin}/v1/meshes/${id}`, { method: 'DELETE' });
check(deleted.status === 204, `DELETE of the stored bunny: ${deleted.status}`);
apiCalls.length = 0;
expect422 = true;
await typeInto(`${firstLight} [name="${field}"]`, hasPosition ? '-3' : '0.8');
c = await settled(c.renders + 1, c.updates + 1, 'after the bunny was deleted');
expect422 = false;
check(apiCalls.filter((a) => a === 'POST /v1/meshes').length >= 1, 'the page did not upload the lost bunny again');
check((await fetch(`${origin}/v1/meshes/${id}`)).status === 200, 'the server does not hold the bunny again');
check(!(await page.$eval('#error', (e) => e.dataset.pointer || e.textContent.trim())),
      `an error is shown after the re-upload: ${await page.$eval('#error', (e) => e.textContent)}`);
previous = (await views()).server;

// 3b. The shading modes: Gouraud and flat interpolate or repeat vertex colours, so the WebGL
// view has the server's colours there; the JSON says the mode picked.
for (const mode of ['gouraud', 'flat']) {
  await page.select('#shading', mode);
  c = await settled(c.renders + 1, c.updates + 1, `shading ${mode}`);
  check((await sceneJson()).shading === mode, `the JSON's shading is not ${mode}`);
  v = await views();
  checkViewsAgree(v, `bunny, ${mode}`);
  check(v.vertexLit, `bunny, ${mode}: the comparison of colours did not run`);
}
await page.select('#shading', 'phong');
c = await settled(c.renders + 1, c.updates + 1, 'shading phong');
previous = (await views()).server;

// 4. Orbit with the mouse, then with the keyboard: the camera moves, the server image follows.
const box = await (await page.$('#gl-canvas')).boundingBox();
const camBefore = JSON.stringify((await sceneJson()).camera);
await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
await page.mouse.down();
for (let k = 1; k <= 8; ++k) await page.mouse.move(box.x + box.width / 2 + 10 * k, box.y + box.height / 2 + 3 * k);
await page.mouse.up();
c = await settled(c.renders + 1, c.updates + 1, 'orbit');
const camAfter = JSON.stringify((await sceneJson()).camera);
check(camAfter !== camBefore, 'dragging in the WebGL view did not move the scene camera');
v = await views();
checkViewsAgree(v, 'after orbiting');
check(pixelsDiffer(previous, v.server) > 0.01 * v.pixels, 'orbiting did not change the server image');
await page.focus('#gl-canvas');
await page.keyboard.press('ArrowLeft');
await page.keyboard.press('ArrowLeft');
c = await settled(c.renders + 1, c.updates + 1, 'keyboard orbit');
check(JSON.stringify((await sceneJson()).camera) !== camAfter, 'arrow keys on the canvas did not move the camera');
v = await views();
checkViewsAgree(v, 'after the keyboard');
await screenshot('orbit');

// 5. An invalid spot cutoff: the server's error at its pointer, highlighted in the JSON.
await page.select(`${firstLight} select[name="type"]`, 'spot');
c = await settled(c.renders + 1, 0, 'spot light');
expect422 = true;
await typeInto(`${firstLight} [name="spot_cutoff"]`, '120');
try {
  await page.waitForFunction(() => document.querySelector('#error')?.dataset.pointer === '/lights/0/spot_cutoff',
                             { timeout: 30000 });
} catch {
  check(false, `no error at /lights/0/spot_cutoff (#error: ${await page.$eval('#error', (e) => `${e.dataset.pointer} ${e.textContent}`)})`);
}
const errorText = await page.$eval('#error', (e) => e.textContent);
check(/spot_cutoff/.test(errorText) && /180|90/.test(errorText), `the error does not say what is wrong: ${errorText}`);
check(await page.$eval('#error', (e) => e.getAttribute('role') === 'alert' && e.offsetParent !== null),
      'the error is not a visible alert');
const marked = await page.$$eval('#json-highlight mark', (m) => m.map((x) => x.textContent));
check(marked.length === 1 && marked[0].trim() === '120', `highlighted in the JSON: ${JSON.stringify(marked)}, not the 120`);
await screenshot('error');
await new Promise((r) => setTimeout(r, 300));  // no request in flight before the 422s stop being expected
expect422 = false;
await typeInto(`${firstLight} [name="spot_cutoff"]`, '35');
await page.waitForFunction(() => !document.querySelector('#error')?.dataset.pointer, { timeout: 30000 });
c = await settled(c.renders + 1, 0, 'fixed cutoff');
check(await page.$$eval('#json-highlight mark', (m) => m.length) === 0, 'the highlight stays after the fix');
scene = await sceneJson();
check(scene.lights[0].spot_cutoff === 35, `the JSON's spot_cutoff is ${scene.lights[0].spot_cutoff}`);

// 6. Editing the JSON moves the controls: the light's cutoff field follows.
await page.$eval('#scene-json', (t, s) => {
  const value = JSON.parse(t.value);
  value.lights[0].spot_cutoff = 25;
  t.value = JSON.stringify(value, null, 2);
  t.dispatchEvent(new Event('input', { bubbles: true }));
}, null);
c = await settled(c.renders + 1, 0, 'JSON edited');
check(await page.$eval(`${firstLight} [name="spot_cutoff"]`, (e) => Number(e.value)) === 25,
      'the spot_cutoff field did not follow the JSON');
await screenshot('json-edited');
// A turntable (several images in one answer) is said to be beyond the page, at its pointer.
const editJson = (edit) => page.$eval('#scene-json', (t, body) => {
  const value = JSON.parse(t.value);
  new Function('scene', body)(value);
  t.value = JSON.stringify(value, null, 2);
  t.dispatchEvent(new Event('input', { bubbles: true }));
}, edit);
await editJson('scene.turntable = { frames: 4 };');
await page.waitForFunction(() => document.querySelector('#error')?.dataset.pointer === '/turntable', { timeout: 10000 })
  .catch(() => check(false, 'a turntable scene shows no error at /turntable'));
check((await page.$$eval('#json-highlight mark', (m) => m.map((x) => x.textContent.replace(/\s/g, ''))))[0] === '{"frames":4}',
      'the turntable is not marked in the JSON');
await editJson('delete scene.turntable;');
await page.waitForFunction(() => !document.querySelector('#error')?.dataset.pointer, { timeout: 30000 });
c = await settled(c.renders + 1, 0, 'turntable removed');

// 7. "Copy as curl": the command, run by bash, gives the image the page shows, byte for byte.
await page.bringToFront();  // the clipboard takes writes from the focused page only
await page.click('#copy-curl');
await page.waitForFunction(() => {
  const e = document.querySelector('#curl-command');
  return e && (e.value ?? e.textContent).includes('curl');
}, { timeout: 10000 });
const curl = await page.$eval('#curl-command', (e) => e.value ?? e.textContent);
const clipboard = await page.evaluate(() => navigator.clipboard.readText().catch((e) => `(unreadable: ${e})`));
check(clipboard === curl, `the clipboard holds another text than the command shown: "${clipboard.slice(0, 200)}" ` +
      `(the page said: ${await page.$eval('#status', (e) => e.textContent)})`);
check(curl.includes('X-Lightcast-Affinity: playground-'), 'the curl command does not name the page\'s affinity key');
const curlDir = path.join(work, 'curl');
fs.mkdirSync(curlDir);
fs.writeFileSync(path.join(work, 'curl-command.sh'), `${curl}\n`);
execFileSync('bash', ['-c', curl], { cwd: curlDir, stdio: ['ignore', 'inherit', 'inherit'] });
const made = fs.readdirSync(curlDir);
check(made.length === 1, `curl made ${made.join(', ') || 'no file'}`);
let curlImage = null;
if (made.length === 1) {
  curlImage = fs.readFileSync(path.join(curlDir, made[0]));
  const same = await page.evaluate((b64) => window.__samePixels(b64), curlImage.toString('base64'));
  check(same === 'same', `curl's ${made[0]} is not the image the page shows: ${same}`);
}
await screenshot('curl');

// 8. Downloads: the image, the scene JSON, the baked GLB.
async function download(button, test) {
  const had = new Set(fs.readdirSync(downloads));
  await page.click(button);
  const deadline = Date.now() + 30000;
  for (;;) {
    const fresh = fs.readdirSync(downloads).filter((f) => !had.has(f) && !f.endsWith('.crdownload'));
    if (fresh.length) return test(fs.readFileSync(path.join(downloads, fresh[0])), fresh[0]);
    if (Date.now() > deadline) return check(false, `${button}: nothing downloaded`);
    await new Promise((r) => setTimeout(r, 100));
  }
}
await download('#download-image', (bytes, name) =>
  check(curlImage && bytes.equals(curlImage), `${name}: not the bytes curl got for the scene shown`));
const shown = await sceneJson();
await download('#download-scene', (bytes, name) => {
  let parsed = null;
  try { parsed = JSON.parse(bytes.toString('utf8')); } catch { /* checked below */ }
  check(parsed && JSON.stringify(parsed) === JSON.stringify(shown), `${name}: not the scene shown`);
});
await download('#download-glb', (bytes, name) =>
  check(bytes.length > 1000 && bytes.toString('latin1', 0, 4) === 'glTF' && bytes.readUInt32LE(4) === 2 &&
        bytes.readUInt32LE(8) === bytes.length, `${name}: not a glTF 2.0 binary (${bytes.length} bytes)`));

// 9. Stage timings of the last answer, from Server-Timing.
const stages = await page.$$eval('#timings [data-stage]', (s) => s.map((e) => [e.dataset.stage, Number(e.dataset.ms)]));
const names = stages.map((s) => s[0]);
check(names.includes('total') && names.includes('parse') && names.includes('shade'),
      `timings shown: ${names.join(', ')}`);
check(stages.every(([, ms]) => Number.isFinite(ms) && ms >= 0), `timings: ${JSON.stringify(stages)}`);

// 10. Every example from the picker: the scene changes, and the WebGL view (its transforms,
// camera and vertex colours) covers what the server renders.
for (const example of examples) {
  const jsonBefore = await page.$eval('#scene-json', (t) => t.value);
  const selected = await page.$eval('#example', (e) => e.value);
  if (selected === example) continue;
  await page.select('#example', example);
  c = await settled(c.renders + 1, c.updates + 1, `example ${example}`);
  check(await page.$eval('#scene-json', (t) => t.value) !== jsonBefore, `picking ${example} did not change the scene`);
  v = await views();
  checkViewsAgree(v, `example ${example}`);
  await screenshot(`example-${example}`);
}

// 11. A phone: one column, nothing wider than the screen, both views there.
await page.setViewport({ width: 390, height: 844, deviceScaleFactor: 2, isMobile: true, hasTouch: true });
await page.reload({ waitUntil: 'load' });
await settled(1, 1, 'phone');
check(await page.evaluate(() => document.documentElement.scrollWidth <= window.innerWidth + 1),
      `390x844: the page scrolls sideways (${await page.evaluate(() => document.documentElement.scrollWidth)} px)`);
for (const s of ['#render-image', '#gl-canvas', '#lights', '#scene-json']) {
  const r = await page.$eval(s, (e) => { const b = e.getBoundingClientRect(); return { w: b.width, l: b.left, r: b.right }; });
  check(r.w >= 150 && r.l >= -1 && r.r <= 391, `390x844: ${s} does not fit (${JSON.stringify(r)})`);
}
await screenshot('phone');

check(foreign.length === 0, `requests to other origins: ${foreign.join(', ')}`);
check(affinityKeys.size === 1 && !affinityKeys.has('(none)') && !affinityKeys.has(''),
      `the page's API requests name ${affinityKeys.size} affinity keys: ${[...affinityKeys].join(', ')}`);
check(consoleErrors.length === 0, `console: ${consoleErrors.join(' | ')}`);
await browser.close();
stopServer();
finish('playground');
