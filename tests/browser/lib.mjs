// Shared by the browser tests (tests/browser/README.md): arguments, the npm packages of the
// build folder (tools/browser-deps.sh), and lightcast's CLI making the answers under test.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';

// --name value pairs, then the rest (scene files).
export function parseArgs(argv) {
  const options = {};
  const rest = [];
  for (let i = 0; i < argv.length; ++i) {
    if (argv[i].startsWith('--')) options[argv[i].slice(2)] = argv[++i];
    else rest.push(argv[i]);
  }
  for (const required of ['npm', 'lightcast', 'work']) {
    if (!options[required]) throw new Error(`--${required} is required`);
  }
  fs.mkdirSync(options.work, { recursive: true });
  return { options, scenes: rest };
}

// require() of a package installed in the npm folder, whatever this script's location.
export function npmRequire(npmDir) {
  return createRequire(path.resolve(npmDir, 'package.json'));
}

// The parts a scene names, from its sibling SCENE.parts (NAME=FILE lines, as examples/ has).
function partArgs(scene) {
  const parts = scene.replace(/\.json$/, '.parts');
  if (!fs.existsSync(parts)) return [];
  return fs.readFileSync(parts, 'utf8').split('\n').filter((l) => l.trim())
    .flatMap((l) => ['--part', l.trim()]);
}

// Runs `lightcast vertex-colors SCENE -o OUT` (the format from OUT's extension).
export function vertexColors(lightcast, scene, out) {
  execFileSync(lightcast, ['vertex-colors', scene, '-o', out, ...partArgs(scene)],
               { stdio: ['ignore', 'inherit', 'inherit'] });
  return fs.readFileSync(out);
}

export function render(lightcast, scene, out) {
  execFileSync(lightcast, ['render', scene, '-o', out, ...partArgs(scene)],
               { stdio: ['ignore', 'inherit', 'inherit'] });
  return fs.readFileSync(out);
}

export function baseName(scene) {
  return path.basename(scene).replace(/\.json$/, '');
}

let failures = 0;
export function check(ok, message) {
  if (ok) return;
  failures += 1;
  console.error(`FAIL: ${message}`);
}
export function finish(name) {
  if (failures) {
    console.error(`${name}: ${failures} failure(s)`);
    process.exit(1);
  }
  console.log(`${name}: ok`);
}
