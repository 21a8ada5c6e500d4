// The playground's JSON Pointer -> text span (playground/json-text.js), which marks a server
// error's value in the scene text, against JSON.parse as the oracle: for random documents
// printed three ways (the page's printer, JSON.stringify indented and compact) and every
// pointer into them, the span's text parses to the value the pointer names (RFC 6901, keys with
// "/" and "~" escaped); a pointer past the document's end gives its deepest existing parent's
// span, and one into nothing no span.
//   node json_pointer_test.mjs
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

// The page's module is a .js file without a package.json saying "module" (node 18 reads it as
// CommonJS): imported from a copy named .mjs.
const source = path.join(path.dirname(fileURLToPath(import.meta.url)), '../../playground/json-text.js');
const copy = path.join(fs.mkdtempSync(path.join(os.tmpdir(), 'lc-json-text-')), 'json-text.mjs');
fs.copyFileSync(source, copy);
const { formatJson, pointerSpan } = await import(pathToFileURL(copy).href);
fs.rmSync(path.dirname(copy), { recursive: true });

let seed = 12345;
const random = () => ((seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648);
const pick = (list) => list[Math.floor(random() * list.length)];
const keys = ['a', 'lights', 'spot_cutoff', 'a/b', 'm~n', '~1', '', 'é ü', 'quote"d', 'back\\slash', '0'];

function randomValue(depth) {
  const r = random();
  if (depth > 3 || r < 0.35) {
    return pick([0, -1.5, 1e-7, 120, 3.25e21, true, false, null, 'text', 'a "q" \\ /', '', 'ünï']);
  }
  if (r < 0.65) return Array.from({ length: Math.floor(random() * 4) }, () => randomValue(depth + 1));
  const object = {};
  for (let k = Math.floor(random() * 4); k > 0; --k) object[pick(keys)] = randomValue(depth + 1);
  return object;
}

const escape = (token) => token.replace(/~/g, '~0').replace(/\//g, '~1');
function pointers(value, prefix, out) {
  out.push([prefix, value]);
  if (value && typeof value === 'object') {
    for (const [k, v] of Object.entries(value)) pointers(v, `${prefix}/${escape(String(k))}`, out);
  }
  return out;
}

let checked = 0;
for (let n = 0; n < 3000; ++n) {
  const doc = { objects: [randomValue(0)], lights: [randomValue(1), { spot_cutoff: 120 }] };
  for (const text of [formatJson(doc), JSON.stringify(doc, null, 2), JSON.stringify(doc)]) {
    assert.deepEqual(JSON.parse(text), doc);
    for (const [pointer, value] of pointers(doc, '', [])) {
      const span = pointerSpan(text, pointer);
      assert.ok(span, `no span for ${pointer} in ${text}`);
      assert.deepEqual(JSON.parse(text.slice(span[0], span[1])), value, `${pointer} in ${text}`);
      checked += 1;
    }
    // A field the document lacks (a required one the server names): its parent's span.
    const parent = pointerSpan(text, '/lights/1');
    assert.deepEqual(pointerSpan(text, '/lights/1/no_such_field'), parent);
    // A pointer into another body (an upload's /file/data): nothing to mark.
    assert.equal(pointerSpan(text, '/file/data'), null);
  }
}
assert.equal(pointerSpan('{"a": [1, 2', '/a/0'), null);  // not JSON: no span
console.log(`json_pointer: ok (${checked} pointers)`);
