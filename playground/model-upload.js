// Model files, from the file input or dropped on the page: uploaded once (stored-models.js),
// then the scene uses the stored model by reference.
import { clone } from './json-text.js';
import { materialOf, DEFAULT_MATERIAL } from './materials.js';
import { storeModel } from './stored-models.js';

const MODEL_FORMATS = ['obj', 'ply', 'stl', 'gltf', 'glb'];
const extension = (name) => name.toLowerCase().split('.').pop();

// showUploaded: the example picker names the uploaded file (examples.js).
export function setupModelUpload(app, showUploaded) {
  const { ui } = app;

  async function uploadFiles(fileList) {
    const files = [...fileList];
    const main = files.find((f) => MODEL_FORMATS.includes(extension(f.name)));
    if (!main) {
      ui.uploadStatus.textContent = 'No model file among those: give an .obj, .ply, .stl, .gltf or .glb.';
      app.say(ui.uploadStatus.textContent);
      return;
    }
    const file = { format: extension(main.name), part: main.name };
    const mtl = files.find((f) => extension(f.name) === 'mtl');
    if (mtl && file.format === 'obj') file.mtl_part = mtl.name;
    const form = new FormData();
    form.append('scene', JSON.stringify({ file }));
    for (const f of files) form.append(f.name, f, f.name);
    ui.uploadStatus.textContent = `Uploading ${main.name} (${Math.round(main.size / 1024)} KiB)…`;
    app.say(ui.uploadStatus.textContent);
    let stored;
    try {
      stored = await storeModel(form);
    } catch (e) {
      ui.uploadStatus.textContent = `Upload failed: ${e.message}`;
      app.showError(app.version, e, false);
      return;
    }
    const scene = app.scene;
    const previousObjects = scene.objects || [];
    ui.uploadStatus.textContent = `Stored as ${stored.id}: ${stored.vertices} vertices, ` +
      `${stored.triangles} triangles, ${stored.bytes} bytes`;
    app.say(`Uploaded ${main.name}: ${stored.vertices} vertices, ${stored.triangles} triangles`);
    const name = main.name.replace(/\.[^.]*$/, '') || 'model';
    scene.objects = [{ name, ref: stored.id }];
    // A file with its own materials (MTL, glTF) keeps them; others get the current material.
    if (!file.mtl_part && !['gltf', 'glb'].includes(file.format)) {
      const current = previousObjects[0];
      scene.objects[0].material = clone(current ? materialOf(scene, current) : { ...DEFAULT_MATERIAL, diffuse: [0.85, 0.82, 0.76, 1] });
    }
    showUploaded(main.name);
    // Model files are y-up by convention (glTF requires it, most OBJ and PLY files follow it).
    scene.camera = { fit: { azimuth: 20, elevation: 15 }, fov_y: scene.camera?.fov_y ?? 40 };
    app.sceneChanged('load');
  }

  ui.modelFile.addEventListener('change', () => {
    if (!ui.modelFile.files.length) return;
    uploadFiles(ui.modelFile.files);   // takes the files at once
    ui.modelFile.value = '';           // so that picking the same file again loads it again
  });
  document.addEventListener('dragover', (e) => {
    e.preventDefault();
    document.body.classList.add('drop-target');
  });
  document.addEventListener('dragleave', (e) => {
    if (!e.relatedTarget) document.body.classList.remove('drop-target');
  });
  document.addEventListener('drop', (e) => {
    e.preventDefault();
    document.body.classList.remove('drop-target');
    if (e.dataTransfer?.files.length) uploadFiles(e.dataTransfer.files);
  });
}
