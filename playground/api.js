// Talking to lightcast: URLs relative to the page (so a path prefix works), error answers,
// Server-Timing, "copy as curl", and the one-request-in-flight channel each view uses.

// `?api=<base>` only for trying the page against a server on another origin during
// development; by default the API is the page's own base.
const params = new URLSearchParams(location.search);
export const apiBase = new URL(params.get('api') || '.', document.baseURI);
if (!apiBase.pathname.endsWith('/')) apiBase.pathname += '/';

export function apiUrl(path) {
  return new URL(path, apiBase).href;
}

export class ApiError extends Error {
  constructor(status, code, message, path) {
    super(message);
    this.status = status;
    this.code = code;
    this.path = path || '';
  }
}

async function errorOf(response) {
  const text = await response.text();
  try {
    const e = JSON.parse(text).error;
    return new ApiError(response.status, e.code, e.message, e.path);
  } catch {
    return new ApiError(response.status, `http_${response.status}`, text.slice(0, 200) || response.statusText);
  }
}

// Behind lightcast's load balancer (docker/nginx.conf) every replica has its own geometry
// store: this tab's requests name one key, so that its upload and the renders that use it
// reach the same replica (docs/API.md, X-Lightcast-Affinity). One server ignores the header.
// Kept for the tab's session, so that a reload finds its replica's store warm.
function sessionKey() {
  const make = () => 'playground-' + Array.from(crypto.getRandomValues(new Uint8Array(12)),
                                                (b) => b.toString(16).padStart(2, '0')).join('');
  try {
    const key = sessionStorage.getItem('lightcast-affinity') || make();
    sessionStorage.setItem('lightcast-affinity', key);
    return key;
  } catch {
    return make();   // storage refused (privacy settings): a key for this page only
  }
}
export const affinityKey = sessionKey();

// POSTs JSON (or FormData); answers {response, timings} or throws ApiError.
export async function post(path, body, accept) {
  const headers = { 'X-Lightcast-Affinity': affinityKey };
  if (!(body instanceof FormData)) headers['Content-Type'] = 'application/json';
  if (accept) headers.Accept = accept;
  let response;
  try {
    response = await fetch(apiUrl(path), {
      method: 'POST', headers, body: body instanceof FormData ? body : JSON.stringify(body),
    });
  } catch (e) {
    throw new ApiError(0, 'network', `the server could not be reached (${e.message})`);
  }
  const timings = parseServerTiming(response.headers.get('Server-Timing') || '');
  if (!response.ok) {
    const error = await errorOf(response);
    error.timings = timings;
    throw error;
  }
  return { response, timings };
}

// `read;dur=0.052, bvh;dur=0.9;desc="hit"` -> [{name, ms, desc}].
export function parseServerTiming(header) {
  const out = [];
  for (const entry of header.split(',')) {
    const [name, ...params] = entry.trim().split(';');
    if (!name) continue;
    const item = { name: name.trim(), ms: 0, desc: '' };
    for (const p of params) {
      const [k, v = ''] = p.trim().split('=');
      if (k === 'dur') item.ms = Number(v);
      if (k === 'desc') item.desc = v.replace(/^"|"$/g, '');
    }
    out.push(item);
  }
  return out;
}

const shellQuote = (s) => `'${s.replace(/'/g, `'\\''`)}'`;

export function curlCommand(path, body, output, accept) {
  const parts = ['curl -sS -X POST', shellQuote(apiUrl(path)), "-H 'Content-Type: application/json'",
                 '-H', shellQuote(`X-Lightcast-Affinity: ${affinityKey}`)];
  if (accept) parts.push('-H', shellQuote(`Accept: ${accept}`));
  const json = JSON.stringify(body);
  // One argument may hold at most 128 KiB (Linux's MAX_ARG_STRLEN): a larger body (an inline
  // mesh) goes through standard input, as a here-document (JSON.stringify has no line break).
  if (json.length > 100000) {
    parts.push('--data-binary @-', '-o', output, "<<'LIGHTCAST_SCENE'");
    return `${parts.join(' ')}\n${json}\nLIGHTCAST_SCENE`;
  }
  parts.push('--data-binary', shellQuote(json), '-o', output);
  return parts.join(' ');
}

// At most one request in flight; while it runs, newer states only replace the pending one,
// and when it ends the latest pending state is sent. `send(state)` does the request and
// `show(state, result)` / `fail(state, error)` apply it; answers come back in order, so a
// stale one cannot overwrite a newer one (the version check guards it anyway).
export class Channel {
  constructor(element, send, show, fail) {
    this.element = element;
    this.send = send;
    this.show = show;
    this.fail = fail;
    this.pending = null;
    this.busy = false;
    this.shownVersion = -1;
  }

  request(state) {
    this.pending = state;
    this.element.setAttribute('data-busy', '');
    if (!this.busy) this.pump();
  }

  async pump() {
    this.busy = true;
    while (this.pending) {
      const state = this.pending;
      this.pending = null;
      try {
        const result = await this.send(state);
        if (state.version > this.shownVersion) {
          this.shownVersion = state.version;
          await this.show(state, result);   // e.g. until the image is decoded and shown
        }
      } catch (error) {
        if (state.version > this.shownVersion) this.fail(state, error);
      }
    }
    this.busy = false;
    this.element.removeAttribute('data-busy');
  }
}
