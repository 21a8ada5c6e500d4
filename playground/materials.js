// The material an object is lit with: its own, or the scene's named one, over the defaults.

export const DEFAULT_MATERIAL = { ambient: [0.2, 0.2, 0.2, 1], diffuse: [0.8, 0.8, 0.8, 1], specular: [0, 0, 0, 1],
                                  emission: [0, 0, 0, 1], shininess: 0 };

export function materialOf(scene, o) {
  if (typeof o.material === 'string') return { ...DEFAULT_MATERIAL, ...(scene.materials?.[o.material] || {}) };
  return { ...DEFAULT_MATERIAL, ...(o.material || {}) };
}
