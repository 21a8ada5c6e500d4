// Vertex normals of a triangle mesh (API.md, `normals.mode`).
//
// The mesh's connectivity is the user's statement: vertices with equal positions but different
// indices are NOT welded. Duplicating a position under two indices is how meshes mark seams and
// hard edges, so smoothing only ever averages over the faces that share an index. A triangle list
// without indices therefore comes out faceted even in smooth mode.
//
// Modes, as API.md describes them, with these decisions where it is silent:
// - given: normalized; zero stays zero. crease_angle, smoothing_groups and weighting are ignored.
// - smooth without crease_angle or smoothing_groups: the input's vertices, as they are.
// - crease_angle / smoothing_groups (per corner, see split_normals) and faceted: the vertices are
//   made from the corners, so input vertices that no triangle uses are not in the output.
//   Faces exactly at the crease angle share ("more than the angle" splits).
// - A vertex whose face normals cancel (the two sides of a sheet sharing it) gets a zero normal,
//   as does one with no face of non-zero area.
//
// Face geometry is computed in double from the float positions. Products of floats are exact in
// double, so an exactly collinear triangle has a cross product of exactly zero (zero area: it adds
// nothing), and no finite input can overflow, whatever the coordinates' magnitude. The per-vertex
// sums of the plain smooth path are float, accumulated in the output array itself: that path is
// the hot one, and its memory is what a large mesh costs.
#include "core/normals.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>
#include <vector>

#include "core/cancellation.h"
#include "core/error.h"
#include "core/mesh_indices.h"
#include "core/prefault.h"

namespace lightcast {
namespace {

// A sum of face normals shorter than this fraction of the sum of their weights is cancellation
// (e.g. the front and back faces of a two-sided sheet sharing a vertex): its direction is
// rounding noise (about 1e-7 per float addition), so the vertex gets no normal (zero) rather than
// a random one. Two unit normals fall under it only when more than 179.998 degrees apart.
constexpr double kCancellation = 1e-5;

// Slack on the crease test's cosine: faces that are coplanar up to float rounding stay smooth at
// crease_angle 0, and faces at exactly the crease angle (90 degrees on a cube) share a normal.
// 1e-6 is about 0.08 degrees at 0 and less than 1e-4 degrees at 90.
constexpr double kCreaseSlack = 1e-6;

// n copies of `value`, in memory faulted in before the first touch (see prefault.h: page faults,
// not arithmetic, dominated the time of a 1M-triangle mesh).
template <class T>
std::vector<T> prefaulted_vector(size_t n, T value = T{}) {
  std::vector<T> v;
  reserve_prefaulted(v, n);
  v.resize(n, value);
  return v;
}

glm::dvec3 load(const float* positions, uint32_t v) {
  const float* p = positions + size_t{3} * v;
  return {p[0], p[1], p[2]};
}

void store(std::vector<float>& out, size_t v, glm::vec3 n) {
  out[3 * v] = n.x, out[3 * v + 1] = n.y, out[3 * v + 2] = n.z;
}

// The unit vector along `sum`, the sum of normals with total weight `total`, or zero where the
// sum has no direction: nothing added, cancellation, or a non-finite input. In double, so that
// the length of a float sum of tiny normals does not underflow.
glm::vec3 unit_or_zero(const glm::dvec3& sum, double total) {
  const double length = std::sqrt(glm::dot(sum, sum));
  if (!(length > kCancellation * total) || !std::isfinite(length)) return glm::vec3(0.0f);
  return glm::vec3(sum / length);
}

// One triangle: its unnormalized normal (|cross| is twice the area) and, for angle weighting,
// the interior angle at each corner.
struct Face {
  glm::dvec3 cross{0.0};
  double length = 0.0;
  glm::dvec3 angle{0.0};  // radians, at corners 0, 1, 2

  bool has_area() const { return length > 0.0 && std::isfinite(length); }
  glm::dvec3 unit() const { return has_area() ? cross / length : glm::dvec3(0.0); }
};

template <NormalWeighting W>
Face face_of(const float* positions, const uint32_t* corner) {
  const glm::dvec3 a = load(positions, corner[0]);
  const glm::dvec3 b = load(positions, corner[1]);
  const glm::dvec3 c = load(positions, corner[2]);
  const glm::dvec3 ab = b - a, ac = c - a;
  Face f;
  f.cross = glm::cross(ab, ac);
  f.length = std::sqrt(glm::dot(f.cross, f.cross));
  if constexpr (W == NormalWeighting::angle) {
    // atan2(|u x v|, u . v) is accurate at every angle (acos of a normalized dot is not near 0
    // and 180 degrees) and is 0, not NaN, for a zero-length edge. |u x v| is the same at all
    // three corners; the third angle follows from the sum of the angles.
    const double at_a = std::atan2(f.length, glm::dot(ab, ac));
    const double at_b = std::atan2(f.length, -glm::dot(ab, c - b));
    f.angle = {at_a, at_b, std::max(0.0, std::numbers::pi - at_a - at_b)};
  }
  return f;
}

// How much the face counts at each of its corners.
template <NormalWeighting W>
glm::dvec3 corner_weights(const Face& f) {
  if constexpr (W == NormalWeighting::uniform) {
    return glm::dvec3(1.0);
  } else if constexpr (W == NormalWeighting::area) {
    return glm::dvec3(f.length);
  } else {
    return f.angle;
  }
}

// A power of two that brings every coordinate within [-1, 1]: area weights (|cross|) scaled by its
// square are at most 12, so that they fit a float whatever the mesh's size, and the normals are
// unchanged (a uniform factor on every weight).
double area_scale(const Mesh& mesh) {
  float largest = 0.0f;
  for (size_t i = 0; i < 3 * mesh.vertex_count(); ++i) {
    largest = std::max(largest, std::abs(mesh.positions[i]));
  }
  if (!(largest > 0.0f) || !std::isfinite(largest)) return 1.0;
  return std::ldexp(1.0, -(std::ilogb(largest) + 1));
}

// Calls fn.template operator()<W>() for the run-time weighting, so that the loops below are
// compiled once per weighting with no switch inside them.
template <typename Fn>
decltype(auto) with_weighting(NormalWeighting weighting, Fn&& fn) {
  switch (weighting) {
    case NormalWeighting::area:
      return fn.template operator()<NormalWeighting::area>();
    case NormalWeighting::angle:
      return fn.template operator()<NormalWeighting::angle>();
    case NormalWeighting::uniform:
      break;
  }
  return fn.template operator()<NormalWeighting::uniform>();
}

// The input vertices as they are (positions, colors, identity source), for the modes that keep
// the vertex set: given, and smooth without crease or smoothing groups.
ShadedMesh same_vertices(const Mesh& mesh, std::vector<uint32_t> indices) {
  const size_t n = mesh.vertex_count();
  ShadedMesh out;
  reserve_prefaulted(out.positions, 3 * n);
  out.positions.assign(mesh.positions.begin(), mesh.positions.begin() + 3 * n);
  if (!mesh.colors.empty()) {
    reserve_prefaulted(out.colors, 4 * n);
    out.colors.assign(mesh.colors.begin(), mesh.colors.end());
  }
  out.indices = std::move(indices);
  out.source_vertex = prefaulted_vector<uint32_t>(n);
  std::iota(out.source_vertex.begin(), out.source_vertex.end(), uint32_t{0});
  out.vertex_set_changed = false;
  return out;
}

ShadedMesh given_normals(const Mesh& mesh, std::vector<uint32_t> indices) {
  const size_t n = mesh.vertex_count();
  if (mesh.normals.size() != 3 * n) {
    throw SceneError("normals mode \"given\" needs 3 normal components per vertex (" +
                         std::to_string(3 * n) + "), the mesh has " +
                         std::to_string(mesh.normals.size()),
                     "mesh/normals");
  }
  ShadedMesh out = same_vertices(mesh, std::move(indices));
  out.normals = prefaulted_vector<float>(3 * n);
  // Each vertex on its own: in parallel, the same result for any split.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 16384),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t v = r.begin(); v != r.end(); ++v) {
                        const float* q = &mesh.normals[3 * v];
                        store(out.normals, v, unit_or_zero(glm::dvec3(q[0], q[1], q[2]), 0.0));
                      }
                    });
  throw_if_cancelled();
  return out;
}

// Smooth normals on the input's own vertices: one pass over the triangles adding each face's
// weighted unit normal into its three vertices' sums (kept in the output array), then one pass
// normalizing them in place.
template <NormalWeighting W>
std::vector<float> smooth_vertex_normals(const Mesh& mesh, const std::vector<uint32_t>& indices) {
  const size_t n = mesh.vertex_count();
  const float* positions = mesh.positions.data();
  const double scale = W == NormalWeighting::area ? std::pow(area_scale(mesh), 2) : 1.0;
  std::vector<float> normals = prefaulted_vector<float>(3 * n);
  std::vector<float> total = prefaulted_vector<float>(n);
  for (size_t c = 0; c + 2 < indices.size(); c += 3) {
    const uint32_t* corner = &indices[c];
    const Face f = face_of<W>(positions, corner);
    if (!f.has_area()) continue;  // zero-area triangles add nothing
    const glm::dvec3 unit = f.cross / f.length;
    const glm::dvec3 w = corner_weights<W>(f) * scale;
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 add(w[k] * unit);
      float* sum = &normals[3 * size_t{corner[k]}];
      sum[0] += add.x, sum[1] += add.y, sum[2] += add.z;
      total[corner[k]] += static_cast<float>(w[k]);
    }
  }
  for (size_t v = 0; v < n; ++v) {
    const float* sum = &normals[3 * v];
    store(normals, v, unit_or_zero(glm::dvec3(sum[0], sum[1], sum[2]), total[v]));
  }
  return normals;
}

// Which faces around a vertex may share a normal, from crease_angle and smoothing_groups.
struct SharingRules {
  bool crease = false;
  double min_cos = -1.0;  // faces share when the cosine between their normals is at least this
  const std::vector<uint32_t>* groups = nullptr;
};

// The output vertex of each corner with crease / smoothing groups: for each input vertex, each of
// its corners gets the normalized weighted mean of the faces around the vertex that may share
// with the corner's own face; corners with bitwise equal results share one output vertex. Output
// vertices are made input vertex by input vertex, so unused input vertices are left out.
template <NormalWeighting W>
ShadedMesh split_normals(const Mesh& mesh, const std::vector<uint32_t>& indices,
                         const SharingRules& rules) {
  const size_t n = mesh.vertex_count();
  const size_t corners = indices.size();
  const float* positions = mesh.positions.data();

  // Per face: the unit normal (zero without area). The weights, in float as in the smooth path,
  // are stored only where they vary: per face for area, per corner for angle.
  std::vector<glm::vec3> face_unit = prefaulted_vector<glm::vec3>(corners / 3);
  std::vector<float> weight;
  if constexpr (W == NormalWeighting::area) weight = prefaulted_vector<float>(corners / 3);
  if constexpr (W == NormalWeighting::angle) weight = prefaulted_vector<float>(corners);
  const double scale = W == NormalWeighting::area ? std::pow(area_scale(mesh), 2) : 1.0;
  for (size_t c = 0; c < corners; c += 3) {
    const Face f = face_of<W>(positions, &indices[c]);
    face_unit[c / 3] = glm::vec3(f.unit());
    if constexpr (W == NormalWeighting::area) weight[c / 3] = static_cast<float>(f.length * scale);
    if constexpr (W == NormalWeighting::angle) {
      for (int k = 0; k < 3; ++k) weight[c + k] = static_cast<float>(f.angle[k]);
    }
  }
  auto corner_weight = [&](uint32_t c) -> float {
    if constexpr (W == NormalWeighting::uniform) {
      return 1.0f;
    } else if constexpr (W == NormalWeighting::area) {
      return weight[c / 3];
    } else {
      return weight[c];
    }
  };

  // Vertex -> corners adjacency, CSR: the corners of vertex v are
  // around[start[v] .. start[v + 1]), in corner (so triangle) order.
  std::vector<uint32_t> start = prefaulted_vector<uint32_t>(n + 1);
  for (uint32_t v : indices) ++start[v + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<uint32_t> around = prefaulted_vector<uint32_t>(corners);
  {
    std::vector<uint32_t> fill;
    reserve_prefaulted(fill, n);
    fill.assign(start.begin(), start.end() - 1);
    for (size_t c = 0; c < corners; ++c) around[fill[indices[c]]++] = static_cast<uint32_t>(c);
  }

  // The faces around one vertex, gathered so that the all-pairs loop reads contiguous memory.
  // Reused from vertex to vertex: it grows to the largest valence once.
  struct Corner {
    glm::vec3 unit;
    bool has_area;
    uint32_t face;
    uint32_t group;
    float weight;
  };
  std::vector<Corner> local;

  ShadedMesh out;
  out.indices = prefaulted_vector<uint32_t>(corners);
  reserve_prefaulted(out.positions, 3 * n);
  reserve_prefaulted(out.normals, 3 * n);
  reserve_prefaulted(out.source_vertex, n);
  const bool colors = !mesh.colors.empty();
  if (colors) reserve_prefaulted(out.colors, 4 * n);
  for (uint32_t v = 0; v < n; ++v) {
    local.resize(start[v + 1] - start[v]);
    for (size_t i = 0; i < local.size(); ++i) {
      // Field by field: building the struct whole and copying it stalled on store forwarding.
      const uint32_t c = around[start[v] + i], face = c / 3;
      Corner& corner = local[i];
      corner.unit = face_unit[face];
      corner.has_area = corner.unit != glm::vec3(0.0f);
      corner.face = face;
      corner.group = rules.groups ? (*rules.groups)[face] : 0u;
      corner.weight = corner_weight(c);
    }
    // Whether `other` counts in the normal of `self`'s corner.
    auto includes = [&](const Corner& self, const Corner& other) {
      if (!other.has_area) return false;  // adds nothing
      if (other.face == self.face) return true;
      if (rules.groups && (self.group & other.group) == 0) return false;
      // A zero-area face has no direction to compare: it never creases against its neighbours.
      // It is invisible anyway, and so it does not split the vertex.
      if (rules.crease && self.has_area) return glm::dot(self.unit, other.unit) >= rules.min_cos;
      return true;
    };
    // The common case, a vertex in a smooth region: every corner counts every face with area,
    // so they all get the same normal. Checking that is cheaper than summing per corner.
    bool all_share = true;
    for (size_t i = 0; i < local.size() && all_share; ++i) {
      for (const Corner& other : local) {
        if (other.has_area && !includes(local[i], other)) {
          all_share = false;
          break;
        }
      }
    }
    const uint32_t first_out = static_cast<uint32_t>(out.source_vertex.size());
    for (size_t i = 0; i < local.size(); ++i) {
      glm::dvec3 sum(0.0);
      double total = 0.0;
      if (all_share && i > 0) {
        out.indices[around[start[v] + i]] = out.indices[around[start[v]]];
        continue;
      }
      for (const Corner& other : local) {
        if (!includes(local[i], other)) continue;
        sum += double{other.weight} * glm::dvec3(other.unit);
        total += other.weight;
      }
      const glm::vec3 normal = unit_or_zero(sum, total);
      // Dedup against the output vertices already made for v (a handful: a small linear scan).
      const uint32_t made = static_cast<uint32_t>(out.source_vertex.size());
      uint32_t k = first_out;
      while (k < made && glm::vec3(out.normals[3 * k], out.normals[3 * k + 1],
                                   out.normals[3 * k + 2]) != normal) {
        ++k;
      }
      if (k == made) {
        const float* p = &mesh.positions[3 * size_t{v}];
        out.positions.insert(out.positions.end(), p, p + 3);
        out.normals.insert(out.normals.end(), {normal.x, normal.y, normal.z});
        if (colors) {
          const float* rgba = &mesh.colors[4 * size_t{v}];
          out.colors.insert(out.colors.end(), rgba, rgba + 4);
        }
        out.source_vertex.push_back(v);
      }
      out.indices[around[start[v] + i]] = k;
    }
  }
  out.vertex_set_changed = true;
  return out;
}

// Three vertices of its own per triangle, with the face normal (zero without area).
ShadedMesh faceted_normals(const Mesh& mesh, const std::vector<uint32_t>& indices) {
  const size_t corners = indices.size();
  ShadedMesh out;
  out.positions = prefaulted_vector<float>(3 * corners);
  out.normals = prefaulted_vector<float>(3 * corners);
  const bool colors = !mesh.colors.empty();
  if (colors) out.colors = prefaulted_vector<float>(4 * corners);
  out.indices = prefaulted_vector<uint32_t>(corners);
  std::iota(out.indices.begin(), out.indices.end(), uint32_t{0});
  reserve_prefaulted(out.source_vertex, corners);
  out.source_vertex.assign(indices.begin(), indices.end());
  for (size_t c = 0; c < corners; c += 3) {
    const glm::vec3 normal(
        face_of<NormalWeighting::uniform>(mesh.positions.data(), &indices[c]).unit());
    for (size_t k = c; k < c + 3; ++k) {
      const size_t v = indices[k];
      std::copy_n(&mesh.positions[3 * v], 3, &out.positions[3 * k]);
      store(out.normals, k, normal);
      if (colors) std::copy_n(&mesh.colors[4 * v], 4, &out.colors[4 * k]);
    }
  }
  out.vertex_set_changed = true;
  return out;
}

ShadedMesh smooth_normals(const Mesh& mesh, std::vector<uint32_t> indices,
                          const NormalsOptions& options) {
  SharingRules rules;
  if (options.crease_angle) {
    // Out-of-range angles (the parser refuses them) are clamped; NaN acts as 0.
    double degrees = *options.crease_angle;
    if (!(degrees > 0.0)) degrees = 0.0;
    degrees = std::min(degrees, 180.0);
    rules.crease = true;
    rules.min_cos = std::cos(degrees * std::numbers::pi / 180.0) - kCreaseSlack;
  }
  if (options.smoothing_groups) {
    if (options.smoothing_groups->size() != indices.size() / 3) {
      throw SceneError("smoothing_groups needs one mask per triangle (" +
                           std::to_string(indices.size() / 3) + "), it has " +
                           std::to_string(options.smoothing_groups->size()),
                       "normals/smoothing_groups");
    }
    rules.groups = &*options.smoothing_groups;
  }
  if (rules.crease || rules.groups) {
    return with_weighting(options.weighting, [&]<NormalWeighting W>() {
      return split_normals<W>(mesh, indices, rules);
    });
  }
  std::vector<float> normals = with_weighting(options.weighting, [&]<NormalWeighting W>() {
    return smooth_vertex_normals<W>(mesh, indices);
  });
  ShadedMesh out = same_vertices(mesh, std::move(indices));
  out.normals = std::move(normals);
  return out;
}

}  // namespace

ShadedMesh build_normals(const Mesh& mesh, const NormalsOptions& options) {
  const size_t n = mesh.vertex_count();
  if (!mesh.colors.empty() && mesh.colors.size() != 4 * n) {
    throw SceneError("colors need 4 components (RGBA) per vertex (" + std::to_string(4 * n) +
                         "), the mesh has " + std::to_string(mesh.colors.size()),
                     "mesh/colors");
  }
  std::vector<uint32_t> indices = triangle_indices(mesh);
  switch (options.mode) {
    case NormalsMode::automatic:
      if (!mesh.normals.empty()) return given_normals(mesh, std::move(indices));
      return smooth_normals(mesh, std::move(indices), options);
    case NormalsMode::given:
      return given_normals(mesh, std::move(indices));
    case NormalsMode::smooth:
      return smooth_normals(mesh, std::move(indices), options);
    case NormalsMode::faceted:
      return faceted_normals(mesh, indices);
    case NormalsMode::analytic:
      break;
  }
  throw SceneError(
      "normals mode \"analytic\" is for primitives only: a mesh has no generating "
      "function",
      "normals/mode");
}

}  // namespace lightcast
