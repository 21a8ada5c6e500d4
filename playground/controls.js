// The form controls of the light model, shading, the object's material and normals, and the
// image: filled from the scene, and each edit written back into it.
import { toHex, fromHex } from './lights.js';
import { materialOf } from './materials.js';
import { hasFileMaterials } from './stored-models.js';

const $ = (id) => document.getElementById(id);

// buildLights: the light list (light-controls.js), rebuilt with the rest.
export function setupControls(app, buildLights) {
  const control = {
    globalAmbient: $('global-ambient'), localViewer: $('local-viewer'), twoSide: $('two-side'),
    separateSpecular: $('separate-specular'), lightingModel: $('lighting-model'), shading: $('shading'),
    interpolation: $('interpolation'), object: $('object'), normalsMode: $('normals-mode'),
    crease: $('crease-angle'), width: $('image-width'), height: $('image-height'), samples: $('image-samples'),
  };
  const materialInputs = ['ambient', 'diffuse', 'specular', 'emission', 'shininess'].map((k) => $(`mat-${k}`));
  const materialNote = $('material-note');

  // Every control from the scene (a new scene, or typed JSON).
  function build() {
    const scene = app.scene;
    const lighting = scene.lighting || {};
    control.globalAmbient.value = toHex(lighting.ambient || [0.2, 0.2, 0.2]);
    control.localViewer.checked = !!lighting.local_viewer;
    control.twoSide.checked = !!lighting.two_side;
    control.separateSpecular.checked = !!lighting.separate_specular;
    control.lightingModel.value = lighting.model || 'opengl';
    control.shading.value = scene.shading || 'gouraud';
    control.interpolation.value = scene.interpolation || 'perspective';
    control.width.value = scene.image?.width ?? 640;
    control.height.value = scene.image?.height ?? 480;
    control.samples.value = scene.image?.samples ?? 1;
    buildLights();
    const objects = scene.objects || [];
    const previous = control.object.value;
    control.object.textContent = '';
    const all = new Option('all objects', 'all');
    control.object.append(all, ...objects.map((o, i) => new Option(o.name ?? `object${i}`, String(i))));
    control.object.value = [...control.object.options].some((o) => o.value === previous) ? previous : 'all';
    showObjectFields();
  }

  function targetObjects() {
    const objects = app.scene.objects || [];
    return control.object.value === 'all' ? objects : [objects[Number(control.object.value)]].filter(Boolean);
  }

  function showObjectFields() {
    const o = targetObjects()[0] || {};
    const m = materialOf(app.scene, o);
    // A model file's own materials (MTL, glTF) win over the object's: the fields would change nothing.
    const fromFile = targetObjects().length > 0 && targetObjects().every(hasFileMaterials);
    for (const input of materialInputs) {
      input.value = input.type === 'color' ? toHex(m[input.name]) : String(m[input.name]);
      input.disabled = fromFile;
    }
    materialNote.hidden = !fromFile;
    materialNote.textContent = fromFile ? 'This model file brings its own materials (MTL or glTF): the server ' +
      'lights it with those, not with these fields (a piece the file gives none takes the object\'s ' +
      '"material" in the JSON).' : '';
    control.normalsMode.value = o.normals?.mode || 'auto';
    control.crease.value = o.normals?.crease_angle ?? '';
  }

  function lightingField(key, value, dflt) {
    const scene = app.scene;
    scene.lighting = scene.lighting || {};
    if (value === dflt) delete scene.lighting[key]; else scene.lighting[key] = value;
    if (!Object.keys(scene.lighting).length) delete scene.lighting;
    app.sceneChanged('controls');
  }
  control.globalAmbient.addEventListener('input', () =>
    lightingField('ambient', fromHex(control.globalAmbient.value, app.scene.lighting?.ambient || [0, 0, 0, 1])));
  control.localViewer.addEventListener('change', () => lightingField('local_viewer', control.localViewer.checked, false));
  control.twoSide.addEventListener('change', () => lightingField('two_side', control.twoSide.checked, false));
  control.separateSpecular.addEventListener('change', () =>
    lightingField('separate_specular', control.separateSpecular.checked, false));
  control.lightingModel.addEventListener('change', () => lightingField('model', control.lightingModel.value, 'opengl'));
  control.shading.addEventListener('change', () => { app.scene.shading = control.shading.value; app.sceneChanged('controls'); });
  control.interpolation.addEventListener('change', () => {
    app.scene.interpolation = control.interpolation.value;
    app.sceneChanged('controls');
  });
  control.object.addEventListener('change', showObjectFields);

  for (const input of materialInputs) {
    input.addEventListener('input', () => {
      let value;
      if (input.type === 'color') {
        value = null;
      } else {
        value = input.valueAsNumber;
        if (!Number.isFinite(value)) return;
      }
      const scene = app.scene;
      for (const o of targetObjects()) {
        let m;
        if (typeof o.material === 'string' && scene.materials?.[o.material]) m = scene.materials[o.material];
        else m = o.material = (typeof o.material === 'object' && o.material) || {};
        m[input.name] = value === null ? fromHex(input.value, m[input.name]) : value;
      }
      app.sceneChanged('controls');
    });
  }

  function setNormals(key, value) {
    for (const o of targetObjects()) {
      o.normals = { ...(o.normals || {}) };
      if (value === null) delete o.normals[key]; else o.normals[key] = value;
      if (!Object.keys(o.normals).length) delete o.normals;
    }
    app.sceneChanged('controls');
  }
  control.normalsMode.addEventListener('change', () =>
    setNormals('mode', control.normalsMode.value === 'auto' ? null : control.normalsMode.value));
  control.crease.addEventListener('input', () => {
    if (control.crease.value === '') setNormals('crease_angle', null);
    else if (Number.isFinite(control.crease.valueAsNumber)) setNormals('crease_angle', control.crease.valueAsNumber);
  });

  for (const [input, key] of [[control.width, 'width'], [control.height, 'height'], [control.samples, 'samples']]) {
    input.addEventListener('input', () => {
      const value = input.valueAsNumber;
      if (!Number.isFinite(value)) return;
      app.scene.image = { ...(app.scene.image || {}), [key]: value };
      app.sceneChanged('controls');
    });
  }

  return { build };
}
