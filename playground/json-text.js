// The scene as text: a compact pretty-printer (vectors on one line) and the character
// span of the value a JSON Pointer names, so that a server error can be shown in place.

export function formatJson(value, indent = '') {
  if (Array.isArray(value)) {
    if (value.every((v) => v === null || typeof v !== 'object')) {
      return `[${value.map((v) => JSON.stringify(v)).join(', ')}]`;
    }
    const inner = indent + '  ';
    return `[\n${value.map((v) => inner + formatJson(v, inner)).join(',\n')}\n${indent}]`;
  }
  if (value && typeof value === 'object') {
    const keys = Object.keys(value);
    if (!keys.length) return '{}';
    const inner = indent + '  ';
    const flat = keys.every((k) => value[k] === null || typeof value[k] !== 'object' ||
                                   (Array.isArray(value[k]) && value[k].length <= 4));
    const parts = keys.map((k) => `${JSON.stringify(k)}: ${formatJson(value[k], inner)}`);
    const line = `{ ${parts.join(', ')} }`;
    if (flat && line.length + indent.length <= 96) return line;
    return `{\n${parts.map((p) => inner + p).join(',\n')}\n${indent}}`;
  }
  return JSON.stringify(value);
}

export function pointerTokens(pointer) {
  if (!pointer) return [];
  return pointer.split('/').slice(1).map((t) => t.replace(/~1/g, '/').replace(/~0/g, '~'));
}

// [start, end) of the value at `pointer` in `text` (valid JSON), or of the deepest existing
// parent when the pointer goes further than the text (a missing field). null if unparsable.
export function pointerSpan(text, pointer) {
  const tokens = pointerTokens(pointer);
  let i = 0;
  const ws = () => { while (i < text.length && /\s/.test(text[i])) ++i; };
  const fail = () => { throw new Error('bad json'); };
  function skipString() {
    if (text[i] !== '"') fail();
    ++i;
    while (i < text.length && text[i] !== '"') i += text[i] === '\\' ? 2 : 1;
    if (i >= text.length) fail();
    ++i;
  }
  function readString() {
    const start = i;
    skipString();
    return JSON.parse(text.slice(start, i));
  }
  // Parses the value at i; when `depth` tokens are left to follow, returns the span found.
  function value(depth) {
    ws();
    const start = i;
    const c = text[i];
    let found = null;
    if (c === '{') {
      ++i; ws();
      if (text[i] === '}') { ++i; } else {
        for (;;) {
          ws();
          const key = readString();
          ws();
          if (text[i] !== ':') fail();
          ++i;
          const hit = value(depth !== null && depth < tokens.length && key === tokens[depth] ? depth + 1 : null);
          if (hit) found = hit;
          ws();
          if (text[i] === ',') { ++i; continue; }
          if (text[i] === '}') { ++i; break; }
          fail();
        }
      }
    } else if (c === '[') {
      ++i; ws();
      let index = 0;
      if (text[i] === ']') { ++i; } else {
        for (;;) {
          const hit = value(depth !== null && depth < tokens.length && String(index) === tokens[depth] ? depth + 1 : null);
          if (hit) found = hit;
          ++index;
          ws();
          if (text[i] === ',') { ++i; continue; }
          if (text[i] === ']') { ++i; break; }
          fail();
        }
      }
    } else if (c === '"') {
      skipString();
    } else {
      const m = /^-?\d+(\.\d+)?([eE][+-]?\d+)?|^true|^false|^null/.exec(text.slice(i, i + 400));
      if (!m) fail();
      i += m[0].length;
    }
    if (depth === null) return null;
    if (found) return found;
    // Nothing of the pointer is in the text (it points into another body): no span.
    if (depth === 0 && tokens.length > 0) return null;
    return [start, i];
  }
  try {
    return value(0);
  } catch {
    return null;
  }
}

// A deep copy of a JSON value (the scene as sent, kept apart from later edits).
export const clone = (v) => JSON.parse(JSON.stringify(v));
