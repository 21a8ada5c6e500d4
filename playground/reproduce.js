// Reproducing what the page did outside it: the render and vertex-colors requests as curl
// commands, and downloads of the image, the scene JSON and the baked GLB.
import { curlCommand } from './api.js';
import { clone } from './json-text.js';
import { postScene } from './stored-models.js';
import { colorsBody } from './colors-view.js';

const $ = (id) => document.getElementById(id);

// renderView, colorsView: what the two views last showed (render-view.js, colors-view.js).
export function setupReproduce(app, renderView, colorsView) {
  const { ui } = app;

  async function copy(text, what) {
    ui.curl.value = text;
    try {
      if (!navigator.clipboard) throw new Error('no clipboard');
      await navigator.clipboard.writeText(text);
      app.say(`Copied the ${what} request as curl`);
    } catch {
      // No asynchronous clipboard (permission, insecure origin): the selection's copy command,
      // which the click that got us here allows.
      ui.curl.focus();
      ui.curl.select();
      const copied = document.execCommand?.('copy');
      app.say(copied ? `Copied the ${what} request as curl`
                     : `The ${what} request as curl is in the box below, selected (the clipboard is not available here)`);
    }
  }
  $('copy-curl').addEventListener('click', () => {
    if (renderView.scene) copy(curlCommand('v1/render', renderView.scene, 'lightcast.png'), 'render');
  });
  $('copy-curl-colors').addEventListener('click', () => {
    const body = colorsView.body || colorsBody(app.scene);
    copy(curlCommand('v1/vertex-colors', body, 'lightcast-colors.json'), 'vertex-colors');
  });

  function download(url, name) {
    const a = document.createElement('a');
    a.href = url;
    a.download = name;
    document.body.append(a);
    a.click();
    a.remove();
  }
  $('download-image').addEventListener('click', () => {
    if (!renderView.url) return;
    // The format the server answered (output.format may ask for jpeg, tiff, exr or webp).
    const format = renderView.scene?.output?.format || 'png';
    download(renderView.url, `lightcast.${format === 'jpeg' ? 'jpg' : format}`);
  });
  $('download-scene').addEventListener('click', () => {
    const url = URL.createObjectURL(new Blob([ui.json.value], { type: 'application/json' }));
    download(url, 'scene.json');
    setTimeout(() => URL.revokeObjectURL(url), 10000);
  });
  $('download-glb').addEventListener('click', async () => {
    const body = clone(app.scene);
    body.vertex_output = { ...(body.vertex_output || {}), format: 'glb' };
    app.say('Baking the GLB…');
    try {
      const { response } = await postScene('v1/vertex-colors', body, 'model/gltf-binary');
      const url = URL.createObjectURL(await response.blob());
      download(url, 'lightcast.glb');
      setTimeout(() => URL.revokeObjectURL(url), 10000);
      app.say('GLB downloaded: the lit colours baked into COLOR_0');
    } catch (e) {
      app.showError(app.version, e);
    }
  });
}
