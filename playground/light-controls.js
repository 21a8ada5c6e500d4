// The light list: one form per light of the scene (lights.js builds and reads them), the
// remove buttons and Add light.
import * as m4 from './mat4.js';
import { lightElement, applyLightInput, lightView, syncLightInputs, toHex, round3 } from './lights.js';

// updateGizmos: the light handles follow the list.
export function setupLightControls(app, updateGizmos) {
  const { ui } = app;

  // The list from the scene; then focuses field focusName of light focusIndex, if given.
  function build(focusName, focusIndex) {
    ui.lights.textContent = '';
    (app.scene.lights || []).forEach((l, i) => ui.lights.append(lightElement(l, i)));
    if (focusName !== undefined) ui.lights.querySelector(`.light[data-index="${focusIndex}"] [name="${focusName}"]`)?.focus();
    updateGizmos();
  }

  ui.lights.addEventListener('input', onLightInput);
  ui.lights.addEventListener('change', onLightInput);
  function onLightInput(e) {
    const input = e.target;
    const root = input.closest('.light');
    if (!root || !input.name) return;
    if (e.type === 'input' && input.tagName === 'SELECT') return;
    const i = Number(root.dataset.index);
    const c = app.cameraView();
    const camera = { view: app.camera().view, target: c.target, distance: m4.length(m4.sub(c.position, c.target)) };
    if (!applyLightInput(app.scene.lights, i, input, camera)) return;
    if (input.name === 'type') {
      const fresh = lightElement(app.scene.lights[i], i);
      root.replaceWith(fresh);
      fresh.querySelector('[name="type"]').focus();
    } else if (input.name === 'space') {
      syncLightInputs(ui.lights, i, app.scene.lights[i]);   // the same place in the other space's numbers
    } else if (input.type === 'color') {
      root.querySelector('.swatch').style.background = toHex(lightView(app.scene.lights[i]).diffuse);
    }
    updateGizmos();
    app.sceneChanged('controls');
  }

  ui.lights.addEventListener('click', (e) => {
    const button = e.target.closest('.remove-light');
    if (!button) return;
    const i = Number(button.closest('.light').dataset.index);
    app.scene.lights.splice(i, 1);
    build();
    (ui.lights.querySelector('.remove-light') || ui.addLight).focus();
    app.say(`Removed light ${i}`);
    app.sceneChanged('controls');
  });

  ui.addLight.addEventListener('click', () => {
    const scene = app.scene;
    scene.lights = scene.lights || [];
    const c = app.cameraView();
    const offset = m4.sub(c.position, c.target);
    const position = round3(m4.add(c.target, m4.add(m4.mul(offset, 0.6), [1.5, 1.5, 0])));
    scene.lights.push({ type: 'point', position, diffuse: [0.6, 0.6, 0.6], specular: [0.6, 0.6, 0.6] });
    build('type', scene.lights.length - 1);
    app.say(`Added light ${scene.lights.length - 1}`);
    app.sceneChanged('controls');
  });

  return { build };
}
