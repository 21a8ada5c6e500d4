// The image passes besides colour (output.passes): per pixel what the camera sample saw, as
// float planes, computed from the renderer's hits (core/visibility.h) after the colour, so that
// a colour-only frame does nothing more than before.
//
//   depth      window-space z in [0, 1] as OpenGL's depth buffer holds it with glDepthRange(0, 1):
//              z_ndc = clip.z / clip.w of the visible point under the camera's projection,
//              (z_ndc + 1) / 2, clamped to [0, 1] as GL clamps it; background 1 (the cleared
//              depth). Computed in double from the float eye-space point.
//   distance   eye-space distance to the point along the camera ray: perspective |p_eye| (from
//              the eye); orthographic -p_eye.z (from the eye plane z = 0, along the parallel ray);
//              a projection matrix counts as orthographic when its last row is (0, 0, 0, 1),
//              else as perspective. Background +infinity.
//   normal     the eye-space unit normal the lighting used at the point: flat shading the face
//              normal (from the eye-space triangle, oriented by glFrontFace, so that it is the
//              normal of the side the winding calls front); Gouraud and Phong the vertex
//              normals interpolated with the hit's perspective-correct weights, normalised (a
//              zero normal stays zero). Under two-sided lighting a back-facing triangle shows
//              the flipped normal, as GL lights it with -n; one-sided lighting shows n as given.
//              Background (0, 0, 0).
//   object_id  the index in Scene::objects + 1 (after files are expanded into their pieces:
//              the order /v1/validate lists), 0 for background.
// With several samples per pixel the colour is averaged; the other passes are never blended:
// all of them come from one sample, the one nearest the pixel centre (the first of the nearest
// in the pattern's order, core/sample_pattern.h), so that they agree with each other.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "core/memory.h"
#include "core/render_objects.h"
#include "core/scene.h"
#include "core/visibility.h"

namespace lightcast {

// Which of the non-colour passes a request wants.
struct PassSet {
  bool depth = false, distance = false, normal = false, object_id = false;
  bool any() const { return depth || distance || normal || object_id; }
};
PassSet pass_set(const std::vector<Pass>& passes);

// The planes asked for in `wanted` (the others stay empty), of the rendered image's size, rows
// from the top.
struct PassImages {
  PassSet wanted;
  int width = 0, height = 0;
  Buffer<float> depth;         // 1 per pixel
  Buffer<float> distance;      // 1 per pixel
  Buffer<float> normal;        // xyz per pixel
  Buffer<uint32_t> object_id;  // 1 per pixel
};

// The sample of a pixel that the non-colour passes take: the one nearest the pixel centre.
int pass_sample(const std::vector<glm::vec2>& offsets);

// Fills `out`'s wanted planes from the hits of `visibility` (the frame just rendered) and the
// objects it was traced on (their eye-space positions and normals, and facing under two-sided
// lighting).
void fill_passes(const Scene& scene, const std::vector<RenderObject>& objects,
                 const Visibility& visibility, PassImages& out);

}  // namespace lightcast
