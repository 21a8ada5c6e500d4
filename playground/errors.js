// The error box under the JSON: the latest failed answer's status, code, message and pointer
// (data-pointer), with the value it points at marked in the text. An answer for the same or a
// later version clears it; one for an earlier version cannot replace it.
import { ApiError } from './api.js';

export function setupErrors(app, editor) {
  const { ui } = app;
  let error = null;   // {version, error}

  // inScene: false when the pointer is into another body than the scene (an upload's).
  function show(v, e, inScene = true) {
    if (!(e instanceof ApiError)) e = new ApiError(0, 'client', String(e?.message || e));
    if (error && error.version > v) return;
    error = { version: v, error: e };
    ui.error.hidden = false;
    ui.error.setAttribute('data-pointer', e.path || '');
    ui.error.textContent = '';
    const code = document.createElement('code');
    code.textContent = e.code;
    ui.error.append(`${e.status ? e.status + ' ' : ''}`, code, `: ${e.message}`);
    if (e.path) {
      const at = document.createElement('code');
      at.textContent = e.path;
      ui.error.append(' at ', at);
    }
    editor.reveal(editor.mark(inScene ? e.path : undefined));
    app.say(`Error: ${e.message}`);
  }

  function clear(v) {
    if (!error || error.version > v) return;
    error = null;
    ui.error.hidden = true;
    ui.error.textContent = '';
    ui.error.setAttribute('data-pointer', '');
    editor.mark(undefined);
  }

  return { show, clear };
}
