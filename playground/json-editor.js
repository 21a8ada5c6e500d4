// The scene's JSON text box: valid JSON typed there becomes the scene; the layer under it
// shows the same text with the value an error's pointer names marked.
import { pointerSpan } from './json-text.js';

export function setupJsonEditor(app) {
  const { ui } = app;
  let marked;   // the JSON Pointer into the scene to mark, or undefined
  let pending = 0;   // the timer of a deferred setText

  // The scene's text, from make() (it formats the scene): at once for a usual scene; for a large
  // one (a big inline mesh) once the changes pause, since formatting and laying out megabytes of
  // text per pointer move would freeze a drag.
  function showScene(make) {
    clearTimeout(pending);
    pending = 0;
    if (ui.json.value.length < 200000) {
      setText(make());
      return;
    }
    pending = setTimeout(() => {
      pending = 0;
      setText(make());
    }, 400);
  }

  function setText(text) {
    if (ui.json.value !== text) {
      const { scrollTop, scrollLeft } = ui.json;
      ui.json.value = text;
      ui.json.scrollTop = scrollTop;
      ui.json.scrollLeft = scrollLeft;
    }
    updateHighlight();
  }

  function updateHighlight() {
    const text = ui.json.value;
    const span = marked !== undefined ? pointerSpan(text, marked) : null;
    ui.highlight.textContent = '';
    if (!span) {
      ui.highlight.textContent = text + '\n';
      return span;
    }
    const mark = document.createElement('mark');
    mark.textContent = text.slice(span[0], span[1]);
    ui.highlight.append(text.slice(0, span[0]), mark, text.slice(span[1]) + '\n');
    syncScroll();
    return span;
  }

  function syncScroll() {
    ui.highlight.scrollTop = ui.json.scrollTop;
    ui.highlight.scrollLeft = ui.json.scrollLeft;
  }

  // Marks the value at `pointer` (undefined: nothing); answers its [start, end) or null.
  function mark(pointer) {
    marked = pointer;
    return updateHighlight();
  }

  // Selects a span and scrolls it into the middle of the box, unless the box is being typed in.
  function reveal(span) {
    if (!span || document.activeElement === ui.json) return;
    ui.json.setSelectionRange(span[0], span[1]);
    const line = ui.json.value.slice(0, span[0]).split('\n').length - 1;
    ui.json.scrollTop = Math.max(0, line * 16.8 - ui.json.clientHeight / 2);
    syncScroll();
  }

  ui.json.addEventListener('input', () => {
    clearTimeout(pending);   // what is typed wins over a deferred rewrite
    pending = 0;
    let parsed;
    try {
      parsed = JSON.parse(ui.json.value);
    } catch (e) {
      ui.jsonStatus.textContent = `Not valid JSON yet: ${e.message}`;
      ui.jsonStatus.classList.add('bad');
      updateHighlight();
      return;
    }
    if (!parsed || typeof parsed !== 'object' || Array.isArray(parsed)) {
      ui.jsonStatus.textContent = 'The scene must be a JSON object.';
      ui.jsonStatus.classList.add('bad');
      updateHighlight();
      return;
    }
    ui.jsonStatus.textContent = '';
    ui.jsonStatus.classList.remove('bad');
    app.scene = parsed;
    app.sceneChanged('text');
  });
  ui.json.addEventListener('scroll', syncScroll);

  return { setText, showScene, mark, reveal };
}
