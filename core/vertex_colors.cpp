#include "core/vertex_colors.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

#include "core/camera.h"
#include "core/error.h"
#include "core/lighting.h"
#include "core/lighting_batch.h"
#include "core/normal_matrix.h"
#include "core/shade_geometry.h"

namespace lightcast {

EyeSpaceVertices to_eye_space(const ShadedMesh& mesh, const glm::mat4& model_view) {
  const size_t n = mesh.vertex_count();
  EyeSpaceVertices eye;
  // Zero-padded to whole lane groups: the lighting kernel reads them (lighting_batch.h).
  const size_t padded = padded_to_lanes(n);
  eye.px.resize(padded), eye.py.resize(padded), eye.pz.resize(padded);
  eye.nx.resize(padded), eye.ny.resize(padded), eye.nz.resize(padded);
  const glm::mat3 nm = normal_matrix(model_view);
  const bool affine = model_view[0][3] == 0.0f && model_view[1][3] == 0.0f &&
                      model_view[2][3] == 0.0f && model_view[3][3] == 1.0f;
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
          const float* p = &mesh.positions[3 * i];
          glm::vec4 e = model_view * glm::vec4(p[0], p[1], p[2], 1.0f);
          // A projective ModelView: eye coordinates are the homogeneous point's affine position.
          if (!affine && e.w != 0.0f) e /= e.w;
          eye.px[i] = e.x, eye.py[i] = e.y, eye.pz[i] = e.z;
          const float* q = &mesh.normals[3 * i];
          glm::vec3 m = nm * glm::vec3(q[0], q[1], q[2]);
          const float len2 = glm::dot(m, m);
          m = len2 > 0.0f ? m / std::sqrt(len2) : glm::vec3(0.0f);  // GL_NORMALIZE; zero stays zero
          eye.nx[i] = m.x, eye.ny[i] = m.y, eye.nz[i] = m.z;
        }
      });
  return eye;
}

namespace {

// The current colour of a vertex: the mesh's, or glColor's default white when it has none (with
// color_material on and no colours, GL tracks the default current colour (1,1,1,1)).
Color vertex_color_of(const ShadedMesh& mesh, size_t i) {
  if (mesh.colors.empty()) return Color(1.0f);
  const float* c = &mesh.colors[4 * i];
  return Color(c[0], c[1], c[2], c[3]);
}

// Lights one side (front: sign +1, back: sign -1 with the back material) of every vertex.
void light_side(const LightingContext& ctx, const Material& material, ColorMaterial color_material,
                const ShadedMesh& mesh, const EyeSpaceVertices& eye, float sign,
                std::vector<float>& out) {
  const size_t n = mesh.vertex_count();
  out.resize(4 * n);
  const bool per_vertex_material = color_material != ColorMaterial::none;
  const size_t blocks = (n + kLightBlock - 1) / kLightBlock;
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, blocks, 16), [&](const tbb::blocked_range<size_t>& r) {
        LightSumsBlock sums;
        for (size_t blk = r.begin(); blk != r.end(); ++blk) {
          const size_t first = blk * kLightBlock;
          const size_t count = std::min(kLightBlock, n - first);
          const VertexBlock vb{eye.px.data() + first,
                               eye.py.data() + first,
                               eye.pz.data() + first,
                               eye.nx.data() + first,
                               eye.ny.data() + first,
                               eye.nz.data() + first,
                               count};
          light_sums_block(ctx, material.shininess, vb, sign, sums);
          for (size_t j = 0; j < count; ++j) {
            const LightSums s{{sums.ar[j], sums.ag[j], sums.ab[j]},
                              {sums.dr[j], sums.dg[j], sums.db[j]},
                              {sums.sr[j], sums.sg[j], sums.sb[j]}};
            const Color c = per_vertex_material
                                ? combine(ctx.model,
                                          apply_color_material(material, color_material,
                                                               vertex_color_of(mesh, first + j)),
                                          s)
                                : combine(ctx.model, material, s);
            float* o = &out[4 * (first + j)];
            o[0] = c.r, o[1] = c.g, o[2] = c.b, o[3] = c.a;
          }
        }
      });
}

}  // namespace

std::vector<ObjectVertexColors> shade_vertices(const Scene& scene) {
  const glm::mat4 view = view_matrix(scene.camera);
  const LightingContext ctx = prepare_lighting(scene.lighting, scene.lights, view);
  std::vector<ObjectVertexColors> result;
  result.reserve(scene.objects.size());
  for (size_t index = 0; index < scene.objects.size(); ++index) {
    const Object& object = scene.objects[index];
    ObjectVertexColors out;
    out.name = object.name;
    try {
      out.mesh = shade_geometry(object);
    } catch (const SceneError& e) {
      // Make the field a JSON Pointer from the scene's root.
      throw SceneError(e.what(), "/objects/" + std::to_string(index) +
                                     (e.field().empty() ? "" : "/" + e.field()));
    }
    const EyeSpaceVertices eye = to_eye_space(out.mesh, view * object.model);
    light_side(ctx, object.material, object.color_material, out.mesh, eye, 1.0f, out.colors);
    if (scene.lighting.two_side) {
      light_side(ctx, object.back_material, object.color_material, out.mesh, eye, -1.0f,
                 out.back_colors);
    }
    const size_t n = out.mesh.vertex_count();
    out.eye_normals.resize(3 * n);
    out.eye_positions.resize(3 * n + 1);
    for (size_t i = 0; i < n; ++i) {
      out.eye_positions[3 * i] = eye.px[i];
      out.eye_positions[3 * i + 1] = eye.py[i];
      out.eye_positions[3 * i + 2] = eye.pz[i];
      out.eye_normals[3 * i] = eye.nx[i];
      out.eye_normals[3 * i + 1] = eye.ny[i];
      out.eye_normals[3 * i + 2] = eye.nz[i];
    }
    result.push_back(std::move(out));
  }
  return result;
}

}  // namespace lightcast
