// The server image: POST v1/render of each scene version (one request in flight), shown once
// decoded; the image and the scene it is of are kept for the curl box and the download.
import { Channel, curlCommand } from './api.js';
import { postScene } from './stored-models.js';
import { showTimings } from './timings.js';

export function setupRenderView(app) {
  const { ui } = app;
  let renderUrl = null;
  let lastRender = null;        // the body of the last render shown (for curl)

  const channel = new Channel(ui.renderView, async (state) => {
    const { response, timings } = await postScene('v1/render', state.scene);
    // arrayBuffer, not blob(): the bytes then pass through the page, where developer tools
    // (and the browser test) can see them.
    const type = response.headers.get('Content-Type') || 'image/png';
    return { blob: new Blob([await response.arrayBuffer()], { type }), timings };
  }, (state, { blob, timings }) => {
    const url = URL.createObjectURL(blob);
    const shown = new Promise((resolve) => {
      ui.renderImage.onload = () => {
        ui.renderView.setAttribute('data-renders', String(Number(ui.renderView.getAttribute('data-renders')) + 1));
        resolve();
      };
      ui.renderImage.onerror = resolve;
    });
    ui.renderImage.src = url;
    if (renderUrl) URL.revokeObjectURL(renderUrl);
    renderUrl = url;
    lastRender = state.scene;
    // A large body (an inline mesh) is put in the box by the copy button only: megabytes of
    // wrapped text laid out again per image would stall a drag.
    const command = curlCommand('v1/render', lastRender, 'lightcast.png');
    ui.curl.value = command.length < 200000 ? command
      : `The render request is ${(command.length / 1e6).toFixed(1)} MB: "Copy render as curl" puts it here.`;
    showTimings(ui.timings, timings);
    app.clearError(state.version);
    const total = timings.find((t) => t.name === 'total');
    app.say(`Rendered ${state.scene.image?.width ?? 640}×${state.scene.image?.height ?? 480}` +
            (total ? ` in ${total.ms.toFixed(1)} ms` : ''));
    return shown;
  }, (state, e) => {
    if (e.timings) showTimings(ui.timings, e.timings);
    app.showError(state.version, e);
  });

  return {
    request: (state) => channel.request(state),
    get url() { return renderUrl; },          // the object URL of the image shown, or null
    get scene() { return lastRender; },       // the render body it answered, or null
  };
}
