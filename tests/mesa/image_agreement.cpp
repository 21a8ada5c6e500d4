#include "tests/mesa/image_agreement.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/gtc/matrix_inverse.hpp>

#include "core/camera.h"
#include "core/render.h"
#include "core/shade_geometry.h"
#include "tests/mesa/mesa_reference.h"
#include "tests/mesa/random_scene.h"

namespace lightcast::mesa {

int quantise(float v) {
  return static_cast<int>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

// lightcast on two threads (the machine is shared); the image does not depend on the count.
Image lightcast_image(const Scene& scene) {
  tbb::task_arena arena(2);
  Image image;
  arena.execute([&] { image = render(scene); });
  return image;
}

namespace {

// ---- Triangles left out: a vertex where the equation jumps (random_scene.h's margins) ----------

// A vertex whose colour two correct float implementations may disagree on by far more than a
// rounding: on a spot cone's boundary (Mesa counts it as outside), n.L ~ 0 (the highlight
// switches on with f_i), at the eye or at a light, or with a half vector near zero.
bool singular_vertex(const std::vector<EyeLightD>& lights, bool local_viewer, glm::dvec3 v,
                     glm::dvec3 n) {
  if (local_viewer && glm::length(v) < 1e-3) return true;
  const glm::dvec3 to_eye = local_viewer ? glm::normalize(-v) : glm::dvec3(0, 0, 1);
  for (const EyeLightD& l : lights) {
    glm::dvec3 to_light = l.position_or_direction;
    if (!l.directional) {
      to_light = l.position_or_direction - v;
      if (glm::length(to_light) < 1e-3) return true;
      to_light = glm::normalize(to_light);
    }
    if (std::abs(glm::dot(n, to_light)) < kFacingMargin) return true;
    if (glm::length(to_light + to_eye) < 0.01) return true;
    if (l.spot && std::abs(glm::dot(-to_light, l.spot_direction) - l.cos_cutoff) < kConeMargin)
      return true;
  }
  return false;
}

// Appends to `out`, per triangle of `mesh`, whether one of its vertices is flagged; counts them.
void append_triangles_with_a_flagged_vertex(const ShadedMesh& mesh, const std::vector<bool>& vertex,
                                            std::vector<bool>& out, size_t& count) {
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    const uint32_t* v = &mesh.indices[3 * t];
    const bool flagged = vertex[v[0]] || vertex[v[1]] || vertex[v[2]];
    out.push_back(flagged);
    count += flagged;
  }
}

}  // namespace

// Per triangle id (as mesa_triangle_ids numbers them, 0 unused), whether it is left out.
std::vector<bool> singular_triangles(const Scene& scene, size_t& count) {
  const glm::dmat4 view(view_matrix(scene.camera));
  std::vector<EyeLightD> lights;
  for (const Light& l : scene.lights) lights.push_back(eye_light(l, glm::mat4(view)));
  std::vector<bool> out(1, false);
  count = 0;
  for (const Object& o : scene.objects) {
    const ShadedMesh mesh = shade_geometry(o);
    const glm::dmat4 mv = view * glm::dmat4(o.model);
    const glm::dmat3 nm = glm::inverseTranspose(glm::dmat3(mv));
    std::vector<bool> vertex(mesh.vertex_count());
    for (size_t i = 0; i < vertex.size(); ++i) {
      const glm::dvec3 p(mesh.positions[3 * i], mesh.positions[3 * i + 1],
                         mesh.positions[3 * i + 2]);
      const glm::dvec3 n(mesh.normals[3 * i], mesh.normals[3 * i + 1], mesh.normals[3 * i + 2]);
      const glm::dvec3 ne = nm * n;
      vertex[i] = glm::length(ne) == 0.0 ||
                  singular_vertex(lights, scene.lighting.local_viewer,
                                  glm::dvec3(mv * glm::dvec4(p, 1.0)), glm::normalize(ne));
    }
    append_triangles_with_a_flagged_vertex(mesh, vertex, out, count);
  }
  return out;
}

// Per triangle id, whether a per-vertex colour sum could show (the separate-specular bug, fixed):
// a Gouraud object under separate specular with a vertex whose primary + secondary colour, as
// Mesa's vertex stage computes them, exceeds 1 in a channel, on either side.
std::vector<bool> saturated_sum_triangles(const Scene& scene, size_t& count) {
  std::vector<bool> out(1, false);
  count = 0;
  for (const Object& o : scene.objects) {
    const ShadedMesh mesh = shade_geometry(o);
    std::vector<bool> vertex(mesh.vertex_count(), false);
    if (scene.lighting.separate_specular && o.shading.value_or(scene.shading) == Shading::gouraud) {
      const MesaScene m = vertex_scene(scene, o, mesh);
      const MesaColors c = mesa_vertex_colors(m);
      const auto over = [](const Color& p, const Color& q) {
        return p.r + q.r > 1.0f || p.g + q.g > 1.0f || p.b + q.b > 1.0f;
      };
      for (size_t i = 0; i < vertex.size(); ++i)
        vertex[i] = over(c.front_primary[i], c.front_secondary[i]) ||
                    (scene.lighting.two_side && over(c.back_primary[i], c.back_secondary[i]));
    }
    append_triangles_with_a_flagged_vertex(mesh, vertex, out, count);
  }
  return out;
}

// ---- The comparison -------------------------------------------------------------------------

std::string rgba_string(const float* p) {
  char s[160];
  std::snprintf(s, sizeof s, "(%.5f %.5f %.5f %.5f) = 8-bit (%d %d %d %d)", p[0], p[1], p[2], p[3],
                quantise(p[0]), quantise(p[1]), quantise(p[2]), quantise(p[3]));
  return s;
}

ImageAgreement compare_images(const Scene& scene, const Image& gl, const std::vector<uint32_t>& ids,
                              const Image& ours, const std::string& name,
                              const CompareOptions& options) {
  const bool report = options.report;
  ImageAgreement a;
  std::vector<bool> singular;
  if (options.singular_pixels) {
    singular.assign(ids.size() + 1, false);  // unused: pixels are left out one by one
  } else {
    singular = singular_triangles(scene, a.singular_triangles);
  }
  const std::vector<bool> saturated = options.leave_out_saturated
                                          ? saturated_sum_triangles(scene, a.saturated_triangles)
                                          : std::vector<bool>(singular.size(), false);
  const int w = scene.image.width, h = scene.image.height;
  EXPECT_EQ(ours.width, w);
  EXPECT_EQ(ours.height, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint32_t id = ids[static_cast<size_t>(y) * w + x];
      const float* g = gl.pixel(x, y);
      const float* o = ours.pixel(x, y);
      int diff = 0;
      for (int c = 0; c < 4; ++c) diff = std::max(diff, std::abs(quantise(g[c]) - quantise(o[c])));
      a.max_diff_anywhere = std::max(a.max_diff_anywhere, diff);
      if (id == 0) continue;
      ++a.object_pixels;
      bool interior = x > 0 && y > 0 && x + 1 < w && y + 1 < h;
      for (int dy = -1; dy <= 1 && interior; ++dy)
        for (int dx = -1; dx <= 1 && interior; ++dx)
          interior = ids[static_cast<size_t>(y + dy) * w + x + dx] == id;
      if (!interior) continue;
      if (options.singular_pixels ? (*options.singular_pixels)[static_cast<size_t>(y) * w + x]
                                  : singular.at(id)) {
        ++a.left_out;
        continue;
      }
      if (saturated.at(id)) {
        ++a.left_out_saturated;
        continue;
      }
      ++a.interior;
      ++a.histogram[std::min(diff, 3)];
      for (int c = 0; c < 4; ++c)
        a.max_float_diff = std::max(a.max_float_diff, std::abs(std::clamp(g[c], 0.0f, 1.0f) -
                                                               std::clamp(o[c], 0.0f, 1.0f)));
      if (diff > a.max_diff) {
        a.max_diff = diff;
        a.worst = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") triangle " +
                  std::to_string(id - 1) + ": Mesa " + rgba_string(g) + ", lightcast " +
                  rgba_string(o);
      }
      if (diff > kTolerance && ++a.failures <= 5 && report)
        ADD_FAILURE() << name << ": pixel (" << x << ", " << y << ") [row 0 = top], triangle "
                      << id - 1 << " differs by " << diff << "/255: Mesa " << rgba_string(g)
                      << ", lightcast " << rgba_string(o);
    }
  if (report) {
    a.print(name.c_str());
    if (a.max_diff > 0) std::printf("  worst: %s\n", a.worst.c_str());
    if (options.check_coverage) {
      EXPECT_GE(a.mask_share(), kMinInteriorShare)
          << name << ": the interior mask holds too little of the object";
      EXPECT_GE(a.interior, kMinCompared) << name << ": too few pixels compared";
    }
  }
  return a;
}

}  // namespace lightcast::mesa
