// Models this page uploaded to the geometry store, and the client loop of docs/API.md ("Stored
// geometry"): a scene request answered 422 unknown_ref (the server evicted the model, restarted,
// or is another replica) uploads the model again and retries once.
import { post } from './api.js';

const uploads = new Map();   // id -> the FormData that stored it (sendable again)
const withMaterials = new Set();   // ids of model files that bring their own materials

// True when an object's geometry brings materials (OBJ with MTL, glTF, GLB), which the server
// uses in place of the object's `material` (docs/API.md, model files).
export function hasFileMaterials(o) {
  const f = o?.file;
  if (f) return !!(f.mtl || f.mtl_part) || ['gltf', 'glb'].includes(f.format);
  return typeof o?.ref === 'string' && withMaterials.has(o.ref);
}

// Uploads `form` (a multipart body with a `scene` part) to v1/meshes; answers the stored metadata.
export async function storeModel(form) {
  const { response } = await post('v1/meshes', form);
  const stored = await response.json();
  uploads.set(stored.id, form);
  try {
    if (hasFileMaterials(JSON.parse(form.get('scene')))) withMaterials.add(stored.id);
  } catch { /* not a scene part we made */ }
  return stored;
}

// post() of a scene, with the models it refers to uploaded again when the server lost them.
export async function postScene(path, body, accept) {
  try {
    return await post(path, body, accept);
  } catch (e) {
    if (e.code !== 'unknown_ref') throw e;
    const lost = new Set((body.objects || []).map((o) => o.ref).filter((id) => uploads.has(id)));
    if (!lost.size) throw e;
    for (const id of lost) await post('v1/meshes', uploads.get(id));
    return post(path, body, accept);
  }
}
