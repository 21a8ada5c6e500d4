#include "core/render_passes.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>

#include "core/camera.h"
#include "core/sample_pattern.h"
#include "core/vertex_colors.h"

namespace lightcast {
namespace {

glm::vec3 vec3_at(const Buffer<float>& a, uint32_t i) {
  return glm::vec3(a[3 * size_t(i)], a[3 * size_t(i) + 1], a[3 * size_t(i) + 2]);
}

// Whether distance is measured from the eye plane along parallel rays (an affine projection:
// last row (0, 0, 0, 1)) rather than from the eye.
bool parallel_rays(const Camera& camera, const glm::mat4& projection) {
  if (camera.projection == ProjectionKind::orthographic) return true;
  if (camera.projection == ProjectionKind::perspective) return false;
  return projection[0][3] == 0.0f && projection[1][3] == 0.0f && projection[2][3] == 0.0f &&
         projection[3][3] == 1.0f;
}

}  // namespace

PassSet pass_set(const std::vector<Pass>& passes) {
  PassSet s;
  for (Pass p : passes) {
    s.depth |= p == Pass::depth;
    s.distance |= p == Pass::distance;
    s.normal |= p == Pass::normal;
    s.object_id |= p == Pass::object_id;
  }
  return s;
}

int pass_sample(const std::vector<glm::vec2>& offsets) {
  int best = 0;
  float best_d = std::numeric_limits<float>::infinity();
  for (size_t s = 0; s < offsets.size(); ++s) {
    const glm::vec2 d = offsets[s] - glm::vec2(0.5f);
    const float d2 = glm::dot(d, d);
    if (d2 < best_d) best_d = d2, best = int(s);  // strict: the first of equals
  }
  return best;
}

void fill_passes(const Scene& scene, const std::vector<RenderObject>& objects,
                 const Visibility& vis, PassImages& out) {
  const int width = vis.region.x1 - vis.region.x0, height = vis.region.y1 - vis.region.y0;
  const size_t pixels = size_t(width) * size_t(height);
  out.width = width, out.height = height;
  const PassSet want = out.wanted;
  if (want.depth) out.depth.resize(pixels);
  if (want.distance) out.distance.resize(pixels);
  if (want.normal) out.normal.resize(3 * pixels);
  if (want.object_id) out.object_id.resize(pixels);

  const glm::mat4 projection =
      projection_matrix(scene.camera, float(scene.image.width) / float(scene.image.height));
  const glm::dmat4 dprojection(projection);
  const bool parallel = parallel_rays(scene.camera, projection);
  const glm::mat4 view = view_matrix(scene.camera);
  // Per object: +1 or -1, whether the eye-space winding is the object-space one (a mirroring
  // ModelView reverses it), and whether glFrontFace is clockwise.
  std::vector<float> face_sign(objects.size(), 1.0f);
  for (size_t i = 0; i < objects.size(); ++i) {
    const Object& o = *objects[i].object;
    const float det = glm::determinant(glm::mat3(view * o.model));
    face_sign[i] = (det < 0.0f ? -1.0f : 1.0f) * (o.front_face == FrontFace::cw ? -1.0f : 1.0f);
  }
  const int sample = pass_sample(sample_offsets(scene.image.samples));
  const size_t slots = vis.slots_per_tile();
  const float inf = std::numeric_limits<float>::infinity();

  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y)
      for (int x = 0; x < width; ++x) {
        const size_t tile = size_t(y / kRenderTile) * size_t(vis.tiles_x) + size_t(x / kRenderTile);
        const size_t slot =
            (size_t(y % kRenderTile) * kRenderTile + size_t(x % kRenderTile)) * vis.samples +
            size_t(sample);
        const SampleHit& hit = vis.hits[tile * slots + slot];
        const size_t px = size_t(y) * size_t(width) + size_t(x);
        if (hit.object == kMissedObject) {
          if (want.depth) out.depth[px] = 1.0f;
          if (want.distance) out.distance[px] = inf;
          if (want.normal) out.normal[3 * px] = out.normal[3 * px + 1] = out.normal[3 * px + 2] = 0;
          if (want.object_id) out.object_id[px] = 0;
          continue;
        }
        const RenderObject& ro = objects[hit.object];
        const ObjectVertexColors& lit = *ro.lit;
        const glm::vec3 w = hit.weights;
        const glm::vec3 p0 = vec3_at(lit.eye_positions, hit.v[0]),
                        p1 = vec3_at(lit.eye_positions, hit.v[1]),
                        p2 = vec3_at(lit.eye_positions, hit.v[2]);
        const glm::vec3 p = p0 * w.x + p1 * w.y + p2 * w.z;
        if (want.depth) {
          const glm::dvec4 clip = dprojection * glm::dvec4(glm::dvec3(p), 1.0);
          const double z = 0.5 * (clip.z / clip.w) + 0.5;
          out.depth[px] = float(std::clamp(z, 0.0, 1.0));
        }
        if (want.distance) out.distance[px] = parallel ? -p.z : float(glm::length(glm::dvec3(p)));
        if (want.normal) {
          glm::vec3 n;
          if (ro.shading == Shading::flat) {
            n = glm::cross(p1 - p0, p2 - p0) * face_sign[hit.object];
          } else {
            n = vec3_at(lit.eye_normals, hit.v[0]) * w.x +
                vec3_at(lit.eye_normals, hit.v[1]) * w.y + vec3_at(lit.eye_normals, hit.v[2]) * w.z;
          }
          const float len = glm::length(n);
          n = len > 0.0f ? n / len : glm::vec3(0.0f);
          // GL lights a back face with -n, only under two-sided lighting.
          if (scene.lighting.two_side && !ro.is_front(hit.triangle)) n = -n;
          out.normal[3 * px] = n.x, out.normal[3 * px + 1] = n.y, out.normal[3 * px + 2] = n.z;
        }
        if (want.object_id) out.object_id[px] = hit.object + 1;
      }
  });
}

}  // namespace lightcast
