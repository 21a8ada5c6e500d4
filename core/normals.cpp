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
#include <bit>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "core/cancellation.h"
#include "core/error.h"
#include "core/memory.h"
#include "core/mesh_indices.h"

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

// n copies of `value`, in memory faulted in before the first touch (see memory.h: page faults,
// not arithmetic, dominated the time of a 1M-triangle mesh).
template <class T>
std::vector<T> prefaulted_vector(size_t n, T value = T{}) {
  std::vector<T> v;
  reserve_prefaulted(v, n);
  v.resize(n, value);
  return v;
}

// fn(first, last) over [0, n) in blocks, checking for cancellation before each: the simple loops
// over every corner or vertex stay as tight as they were, and a cancelled request stops within
// one block (a fraction of a millisecond of work; more with angle weighting's atan2).
template <class Fn>
void in_blocks(size_t n, Fn&& fn) {
  constexpr size_t kBlock = size_t{1} << 16;
  for (size_t first = 0; first < n; first += kBlock) {
    throw_if_cancelled();
    fn(first, std::min(n, first + kBlock));
  }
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
  in_blocks(3 * mesh.vertex_count(), [&](size_t first, size_t last) {
    for (size_t i = first; i < last; ++i) largest = std::max(largest, std::abs(mesh.positions[i]));
  });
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
  in_blocks(indices.size() / 3, [&](size_t first, size_t last) {
    for (size_t t = first; t < last; ++t) {
      const uint32_t* corner = &indices[3 * t];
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
  });
  in_blocks(n, [&](size_t first, size_t last) {
    for (size_t v = first; v < last; ++v) {
      const float* sum = &normals[3 * v];
      store(normals, v, unit_or_zero(glm::dvec3(sum[0], sum[1], sum[2]), total[v]));
    }
  });
  return normals;
}

// Which faces around a vertex may share a normal, from crease_angle and smoothing_groups.
struct SharingRules {
  bool crease = false;
  double min_cos = -1.0;  // faces share when the cosine between their normals is at least this
  const std::vector<uint32_t>* groups = nullptr;
};

// One corner of the vertex being split: its face's unit normal (zero without area), mask and
// weight, gathered so that the loops over a vertex's corners read contiguous memory.
struct Corner {
  glm::vec3 unit;
  bool has_area;
  uint32_t face;
  uint32_t group;
  float weight;
};

// Whether `other` counts in the normal of `self`'s corner.
bool includes(const Corner& self, const Corner& other, const SharingRules& rules) {
  if (!other.has_area) return false;  // adds nothing
  if (other.face == self.face) return true;
  if (rules.groups && (self.group & other.group) == 0) return false;
  // A zero-area face has no direction to compare: it never creases against its neighbours.
  // It is invisible anyway, and so it does not split the vertex.
  if (rules.crease && self.has_area) return glm::dot(self.unit, other.unit) >= rules.min_cos;
  return true;
}

// Vertices with at most this many corners are split pair by pair, as they always were: the
// results stay bitwise those of earlier versions, and O(valence^2) is there at most 64 steps per
// corner. Busier vertices (the pole of a sphere of many segments, the centre of a fan, a
// hostile mesh) go through CornerSplitter, which applies the same rule in O(valence log
// valence).
constexpr size_t kPairwiseValence = 64;

// The per-corner rule for a vertex of any valence, without comparing every pair of corners:
// - corners whose faces have bitwise equal unit normals and masks form one class (a flat fan is
//   one class, whatever its size);
// - without a crease, what a corner includes depends only on its mask: one sum per distinct
//   mask, over the masks it shares a bit with;
// - with a crease, the classes of each distinct mask go into a k-d tree over their unit normals,
//   each node with its bounding box and the sums of its classes. A query (the normals within
//   the angle of a corner's own) takes whole the nodes that lie inside that cap by more than the
//   rounding of a float dot product, skips those outside it by as much, and tests the classes of
//   the nodes the cap's edge crosses as the pairwise rule does (the same float dot product
//   against the same bound): every corner includes exactly the faces it always did;
// - the sums are exact in fixed point (Sum below), so they depend only on which faces are
//   included, not on the order the tree visits them: corners that include the same faces get
//   bitwise equal normals and share a vertex, as with the pairwise rule. They equal the pairwise
//   (double, corner order) sums to ~1e-16 relative, far below the output's floats; where every
//   corner includes every face (the common case: a smooth pole, a flat fan), the caller sums in
//   corner order as the pairwise rule does, and the result is bitwise the same.
// The edge of a cap crosses few classes when the normals around the vertex lie along curves (a
// pole, a cone, a fan: ~40 steps per corner at a pole of 10^6 faces), but many when they are
// spread densely over an area of the sphere (no surface has that at one vertex; its cost grows
// as valence^1.5), and so do distinct masks by the thousand. The work is counted: a vertex that
// would take more than kStepsPerCorner * log2(valence) steps per corner (plus kStepsPerVertex) is
// refused (SceneError) rather than keep a worker busy for minutes; a sample of its queries, run
// first, finds that out in milliseconds in the usual case.
class CornerSplitter {
 public:
  // The normal of each corner of `local` (one vertex's corners, in corner order) into
  // `normals`. Returns whether every corner includes every face with area, the caller's cue to
  // sum them in corner order. `vertex` only names the vertex in an error.
  bool split(const std::vector<Corner>& local, const SharingRules& rules, uint32_t vertex,
             std::vector<glm::vec3>& normals, CancelPoll& poll) {
    const size_t k = local.size();
    budget_ = kStepsPerCorner * uint64_t(k) * (std::bit_width(k) + 1) + kStepsPerVertex;
    work_ = 0;
    valence_ = k, vertex_ = vertex, crease_ = rules.crease, groups_ = rules.groups != nullptr;
    min_cos_ = rules.min_cos;
    // The fixed point's scale: 2^e above the largest weight (a term is a weight times a unit
    // vector's component, so at most that) maps to 2^94; 2^32 terms then fit 127 bits.
    float largest = 0.0f;
    for (const Corner& c : local)
      if (c.has_area) largest = std::max(largest, c.weight);
    int e = 0;
    std::frexp(largest, &e);  // largest < 2^e (e = 0 for 0, whose terms are all 0)
    to_fixed_ = std::ldexp(1.0, 94 - e);
    from_fixed_ = std::ldexp(1.0, e - 94);
    group_classes(local);
    make_segments(poll);
    // Every query looks at every mask at least: many distinct masks are refused before that.
    const uint64_t queries = rules.crease ? class_sum_.size() : segments_.size();
    if (work_ + queries * segments_.size() > budget_) refuse();

    results_.assign(class_sum_.size(), Result{});
    open_.clear();
    if (rules.crease) {
      // A sample of the queries first (every stride-th class in tree order, so spread over the
      // normals), to refuse an unaffordable vertex before spending its budget.
      const size_t stride = std::max<size_t>(1, items_.size() / kSample);
      const uint64_t before = work_;
      uint64_t sampled = 0;
      for (size_t i = 0; i < items_.size(); i += stride, ++sampled) crease_query(i, rules, poll);
      if (sampled > 0 && before + (work_ - before) / sampled * items_.size() > 2 * budget_)
        refuse();
      for (size_t i = 0; i < items_.size(); ++i) {
        if (i % stride == 0) continue;
        crease_query(i, rules, poll);
        if (work_ > budget_) refuse();
      }
    } else {
      for (const Item& item : items_) finish(item, by_mask(item.group));
    }
    // The classes and their trees are done with: a busy vertex's are large.
    release(items_), release(nodes_), release(node_sum_), release(class_sum_);

    normals.resize(k);
    bool all_share = true;
    for (size_t i = 0; i < k; ++i) {
      const Corner& corner = local[i];
      if (corner.has_area && results_[class_of_[i]].open == kNone) {
        const Result& r = results_[class_of_[i]];
        all_share = all_share && r.count == area_corners_;
        normals[i] = r.normal;
        continue;
      }
      Sum s;
      if (corner.has_area) {
        // A corner always includes its own face, which its class's query did not have.
        s = open_[results_[class_of_[i]].open];
        s.add(term(corner));
      } else {
        // Corners of faces without area take every face their mask shares with (no crease).
        s = by_mask(corner.group);
      }
      all_share = all_share && s.count == area_corners_;
      normals[i] = normal_of(s);
    }
    poll.tick(k);
    return all_share;
  }

 private:
  // Per corner, on top of log2(valence): 40 at a pole of 10^6 faces is met with room to spare.
  static constexpr uint64_t kStepsPerCorner = 32;
  static constexpr uint64_t kStepsPerVertex = uint64_t{1} << 22;  // ~0.1 s: small vertices pass
  static constexpr size_t kSample = 1024;
  static constexpr uint32_t kNone = UINT32_MAX;

  // Weighted normals and weights summed in 128-bit fixed point (see to_fixed_): integer sums are
  // associative, so a sum is the same whatever order its terms come in.
  __extension__ typedef __int128 Fixed;
  struct Sum {
    Fixed sum[3] = {0, 0, 0};
    Fixed total = 0;
    uint32_t count = 0;  // corners (faces) included
    void add(const Sum& o) {
      for (int a = 0; a < 3; ++a) sum[a] += o.sum[a];
      total += o.total;
      count += o.count;
    }
  };
  // Scaling by a power of two is exact.
  Fixed to_fixed(double x) const { return Fixed(x * to_fixed_); }
  double to_double(Fixed x) const { return double(x) * from_fixed_; }
  glm::vec3 normal_of(const Sum& s) const {
    return unit_or_zero(glm::dvec3(to_double(s.sum[0]), to_double(s.sum[1]), to_double(s.sum[2])),
                        to_double(s.total));
  }
  // One corner's face in a sum: as the pairwise rule adds it, weight times unit normal (a
  // product of floats, exact in double), then truncated to the fixed point.
  Sum term(const Corner& c) const {
    Sum s;
    for (int a = 0; a < 3; ++a) s.sum[a] = to_fixed(double{c.weight} * double{c.unit[a]});
    s.total = to_fixed(c.weight);
    s.count = 1;
    return s;
  }

  // What the corners of a class include: their normal, or (open) the sum their own face is
  // still to be added to, when the class's faces do not share with each other.
  struct Result {
    glm::vec3 normal{0.0f};
    uint32_t count = 0;
    uint32_t open = kNone;  // index into open_
  };
  struct Item {  // a class, in tree order: its unit normal and mask at hand for the queries
    glm::vec3 unit;
    uint32_t index, group;
  };
  static constexpr uint32_t kLeaf = UINT32_MAX;
  static constexpr uint32_t kLeafSize = 8;
  struct Node {           // what a query reads of every node it visits; its sum is in node_sum_
    glm::vec3 lo, hi;     // the box of its classes' unit normals
    uint32_t begin, end;  // its classes: items_[begin, end)
    uint32_t left = kLeaf, right = kLeaf;
  };
  struct Segment {  // the classes of one mask: items_[begin, end)
    uint32_t group;
    uint32_t begin, end;
    uint32_t root;  // with a crease
    Sum sum;
  };

  // How far a float dot product of two unit vectors can be from the exact one: three products
  // and two sums, each rounded to 2^-24 relative, of terms whose magnitudes add up to at most
  // |a||b| ~ 1: 3 * 2^-24 = 1.8e-7. The box bounds below are exact up to 1e-15.
  static constexpr double kDotMargin = 5e-7;

  // A buffer of a very busy vertex is let go rather than kept for the next one.
  template <class T>
  static void release(std::vector<T>& v) {
    if (v.capacity() * sizeof(T) > (size_t{1} << 24)) std::vector<T>().swap(v);
  }

  void group_classes(const std::vector<Corner>& local) {
    keys_.clear();
    area_corners_ = 0;
    for (size_t i = 0; i < local.size(); ++i) {
      const Corner& c = local[i];
      if (!c.has_area) continue;
      ++area_corners_;
      keys_.push_back(
          {uint64_t{groups_ ? c.group : 0u} << 32 | std::bit_cast<uint32_t>(c.unit.x),
           uint64_t{std::bit_cast<uint32_t>(c.unit.y)} << 32 | std::bit_cast<uint32_t>(c.unit.z),
           uint32_t(i)});
    }
    std::sort(keys_.begin(), keys_.end());
    class_sum_.clear();
    items_.clear();
    class_of_.assign(local.size(), 0);
    for (size_t j = 0; j < keys_.size(); ++j) {
      const Key& key = keys_[j];
      if (j == 0 || !key.same_class(keys_[j - 1])) {
        items_.push_back(
            {local[key.corner].unit, uint32_t(class_sum_.size()), uint32_t(key.high >> 32)});
        class_sum_.emplace_back();
      }
      class_sum_.back().add(term(local[key.corner]));
      class_of_[key.corner] = uint32_t(class_sum_.size() - 1);
    }
    work_ += keys_.size();
    release(keys_);
  }

  // items_ is in class order, sorted by mask first: each run of one mask is a segment; with a
  // crease, each gets a tree (which reorders its items).
  void make_segments(CancelPoll& poll) {
    nodes_.clear();
    node_sum_.clear();
    segments_.clear();
    mask_sums_.clear();
    for (uint32_t b = 0; b < items_.size();) {
      uint32_t e = b + 1;
      while (e < items_.size() && items_[e].group == items_[b].group) ++e;
      Segment s{items_[b].group, b, e, kLeaf, Sum{}};
      if (crease_) {
        s.root = build(b, e, poll);
        s.sum = node_sum_[s.root];
      } else {
        for (uint32_t i = b; i < e; ++i) s.sum.add(class_sum_[items_[i].index]);
      }
      segments_.push_back(s);
      b = e;
    }
  }

  uint32_t build(uint32_t begin, uint32_t end, CancelPoll& poll) {
    const auto id = uint32_t(nodes_.size());
    nodes_.emplace_back();
    node_sum_.emplace_back();
    Node n;
    n.begin = begin, n.end = end;
    n.lo = n.hi = items_[begin].unit;
    for (uint32_t i = begin; i < end; ++i) {
      n.lo = glm::min(n.lo, items_[i].unit);
      n.hi = glm::max(n.hi, items_[i].unit);
    }
    poll.tick(end - begin);
    work_ += end - begin;
    Sum sum;
    if (end - begin <= kLeafSize) {
      for (uint32_t i = begin; i < end; ++i) sum.add(class_sum_[items_[i].index]);
    } else {
      const glm::vec3 extent = n.hi - n.lo;
      const int axis =
          extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
      const uint32_t mid = begin + (end - begin) / 2;
      std::nth_element(
          items_.begin() + begin, items_.begin() + mid, items_.begin() + end,
          [axis](const Item& a, const Item& b) { return a.unit[axis] < b.unit[axis]; });
      n.left = build(begin, mid, poll);
      n.right = build(mid, end, poll);
      sum = node_sum_[n.left];
      sum.add(node_sum_[n.right]);
    }
    nodes_[id] = n;
    node_sum_[id] = sum;
    return id;
  }

  // What a corner of mask `group` includes without a crease test (no crease, or a corner
  // without area): the faces of every mask it shares a bit with. Once per distinct mask.
  Sum by_mask(uint32_t group) {
    auto it = std::lower_bound(mask_sums_.begin(), mask_sums_.end(), group,
                               [](const auto& m, uint32_t g) { return m.first < g; });
    if (it != mask_sums_.end() && it->first == group) return it->second;
    Sum s;
    for (const Segment& segment : segments_) {
      if (!groups_ || (group & segment.group) != 0) s.add(segment.sum);
    }
    work_ += segments_.size();
    if (work_ > budget_) refuse();
    return mask_sums_.insert(it, {group, s})->second;
  }

  // The result of a class from `s`, what its corners include but (perhaps) their own faces:
  // those are in `s` when the rule lets the class's faces share with each other (their masks
  // overlap, the crease allows), else each corner adds its own (open).
  void finish(const Item& item, const Sum& s) {
    const bool self_in =
        (!groups_ || item.group != 0) && (!crease_ || glm::dot(item.unit, item.unit) >= min_cos_);
    Result& r = results_[item.index];
    if (self_in) {
      r.normal = normal_of(s);
      r.count = s.count;
    } else {
      r.open = uint32_t(open_.size());
      open_.push_back(s);
    }
  }

  // The classes that a corner of class items_[i] includes by the rule, with a crease.
  void crease_query(size_t i, const SharingRules& rules, CancelPoll& poll) {
    const uint64_t before = work_;
    const glm::vec3 unit = items_[i].unit;
    const uint32_t group = items_[i].group;
    Sum out;
    for (const Segment& segment : segments_) {
      ++work_;
      if (rules.groups && (group & segment.group) == 0) continue;
      stack_.clear();
      stack_.push_back(segment.root);
      while (!stack_.empty()) {
        const uint32_t id = stack_.back();
        const Node& n = nodes_[id];
        stack_.pop_back();
        ++work_;
        double lo = 0.0, hi = 0.0;  // the dot product's range over the node's box
        for (int a = 0; a < 3; ++a) {
          const double p = double{unit[a]} * n.lo[a], q = double{unit[a]} * n.hi[a];
          lo += std::min(p, q);
          hi += std::max(p, q);
        }
        if (lo - kDotMargin >= rules.min_cos) {
          out.add(node_sum_[id]);
        } else if (hi + kDotMargin < rules.min_cos) {
          // outside the cap
        } else if (n.left == kLeaf) {
          for (uint32_t j = n.begin; j < n.end; ++j) {
            if (glm::dot(unit, items_[j].unit) >= rules.min_cos)
              out.add(class_sum_[items_[j].index]);
          }
          work_ += n.end - n.begin;
        } else {
          stack_.push_back(n.left);
          stack_.push_back(n.right);
        }
      }
    }
    finish(items_[i], out);
    poll.tick(work_ - before);
  }

  [[noreturn]] void refuse() const {
    throw SceneError("vertex " + std::to_string(vertex_) + " is shared by " +
                         std::to_string(valence_) +
                         " triangles whose normals and smoothing groups are too varied to be "
                         "split per corner in bounded time (each corner compares its face with "
                         "the faces around the vertex); split the mesh there, or use mode "
                         "\"faceted\"",
                     crease_ ? "normals/crease_angle" : "normals/smoothing_groups");
  }

  struct Key {           // a corner's class: mask and unit normal's bits, packed for a quick sort
    uint64_t high, low;  // mask and x; y and z
    uint32_t corner;
    bool operator<(const Key& o) const {
      return std::tie(high, low, corner) < std::tie(o.high, o.low, o.corner);
    }
    bool same_class(const Key& o) const { return high == o.high && low == o.low; }
  };

  uint64_t budget_ = 0, work_ = 0, area_corners_ = 0;
  double to_fixed_ = 1.0, from_fixed_ = 1.0;  // a sum's fixed point is its value times to_fixed_
  double min_cos_ = -1.0;
  bool crease_ = false, groups_ = false;
  size_t valence_ = 0;  // for refuse()
  uint32_t vertex_ = 0;
  // Per busy vertex, ~150 bytes per corner at most while it is split (a class per corner),
  // ~60 after: what cost estimates must allow for beyond the output (kBusyVertexBytesPerCorner).
  std::vector<Key> keys_;
  std::vector<Sum> class_sum_;      // per class
  std::vector<uint32_t> class_of_;  // per corner of the vertex (area corners only)
  std::vector<Item> items_;
  std::vector<Node> nodes_;
  std::vector<Sum> node_sum_;
  std::vector<Segment> segments_;
  std::vector<uint32_t> stack_;
  std::vector<Result> results_;                      // per class
  std::vector<Sum> open_;                            // see Result
  std::vector<std::pair<uint32_t, Sum>> mask_sums_;  // per distinct mask, sorted (by_mask)
};

// The output vertex of each corner with crease / smoothing groups: for each input vertex, each of
// its corners gets the normalized weighted mean of the faces around the vertex that may share
// with the corner's own face; corners with bitwise equal results share one output vertex. Output
// vertices are made input vertex by input vertex, so unused input vertices are left out.
template <NormalWeighting W>
ShadedMesh split_normals(const Mesh& mesh, const std::vector<uint32_t>& indices,
                         const SharingRules& rules, size_t pairwise_valence) {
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
  in_blocks(corners / 3, [&](size_t first, size_t last) {
    for (size_t c = 3 * first; c < 3 * last; c += 3) {
      const Face f = face_of<W>(positions, &indices[c]);
      face_unit[c / 3] = glm::vec3(f.unit());
      if constexpr (W == NormalWeighting::area)
        weight[c / 3] = static_cast<float>(f.length * scale);
      if constexpr (W == NormalWeighting::angle) {
        for (int k = 0; k < 3; ++k) weight[c + k] = static_cast<float>(f.angle[k]);
      }
    }
  });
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
  in_blocks(corners, [&](size_t first, size_t last) {
    for (size_t c = first; c < last; ++c) ++start[indices[c] + 1];
  });
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<uint32_t> around = prefaulted_vector<uint32_t>(corners);
  {
    std::vector<uint32_t> fill;
    reserve_prefaulted(fill, n);
    fill.assign(start.begin(), start.end() - 1);
    in_blocks(corners, [&](size_t first, size_t last) {
      for (size_t c = first; c < last; ++c) around[fill[indices[c]]++] = static_cast<uint32_t>(c);
    });
  }

  // The faces around one vertex. Reused from vertex to vertex: it grows to the largest valence
  // once.
  std::vector<Corner> local;
  CornerSplitter splitter;
  std::vector<glm::vec3> corner_normal;
  struct Made {  // a corner's normal, for finding equal ones among a busy vertex's corners
    uint64_t xy, z_corner;
    uint32_t corner() const { return uint32_t(z_corner); }
    bool same(const Made& o) const { return xy == o.xy && z_corner >> 32 == o.z_corner >> 32; }
    bool operator<(const Made& o) const {
      return std::tie(xy, z_corner) < std::tie(o.xy, o.z_corner);
    }
  };
  std::vector<Made> made_order;
  std::vector<uint32_t> first_equal;
  CancelPoll poll;

  ShadedMesh out;
  out.indices = prefaulted_vector<uint32_t>(corners);
  reserve_prefaulted(out.positions, 3 * n);
  reserve_prefaulted(out.normals, 3 * n);
  reserve_prefaulted(out.source_vertex, n);
  const bool colors = !mesh.colors.empty();
  if (colors) reserve_prefaulted(out.colors, 4 * n);
  // A new output vertex of v with `normal`.
  auto make = [&](uint32_t v, const glm::vec3& normal) {
    const float* p = &mesh.positions[3 * size_t{v}];
    out.positions.insert(out.positions.end(), p, p + 3);
    out.normals.insert(out.normals.end(), {normal.x, normal.y, normal.z});
    if (colors) {
      const float* rgba = &mesh.colors[4 * size_t{v}];
      out.colors.insert(out.colors.end(), rgba, rgba + 4);
    }
    out.source_vertex.push_back(v);
    return static_cast<uint32_t>(out.source_vertex.size() - 1);
  };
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
    const uint32_t* corner_of = &around[start[v]];

    if (local.size() > pairwise_valence) {
      if (splitter.split(local, rules, v, corner_normal, poll)) {
        // Every corner counts every face: one vertex, its sum in corner order as below.
        glm::dvec3 sum(0.0);
        double total = 0.0;
        for (const Corner& other : local) {
          if (!other.has_area) continue;
          sum += double{other.weight} * glm::dvec3(other.unit);
          total += other.weight;
        }
        const uint32_t k = make(v, unit_or_zero(sum, total));
        for (size_t i = 0; i < local.size(); ++i) out.indices[corner_of[i]] = k;
        continue;
      }
      // Corners with equal normals (-0 as +0, as == compares them) share the vertex made for
      // the first of them; vertices are made in corner order, as below.
      made_order.resize(local.size());
      for (size_t i = 0; i < local.size(); ++i) {
        const glm::vec3 m = corner_normal[i] + glm::vec3(0.0f);  // -0 + 0 is +0
        made_order[i] = {
            uint64_t{std::bit_cast<uint32_t>(m.x)} << 32 | std::bit_cast<uint32_t>(m.y),
            uint64_t{std::bit_cast<uint32_t>(m.z)} << 32 | i};
      }
      std::sort(made_order.begin(), made_order.end());
      first_equal.resize(local.size());
      for (size_t j = 0; j < made_order.size(); ++j) {
        const Made& m = made_order[j];
        const bool same = j > 0 && m.same(made_order[j - 1]);
        first_equal[m.corner()] = same ? first_equal[made_order[j - 1].corner()] : m.corner();
      }
      for (size_t i = 0; i < local.size(); ++i) {
        out.indices[corner_of[i]] = first_equal[i] == i ? make(v, corner_normal[i])
                                                        : out.indices[corner_of[first_equal[i]]];
      }
      poll.tick(local.size());
      continue;
    }

    poll.tick(local.size() * local.size() + 1);
    // The common case, a vertex in a smooth region: every corner counts every face with area,
    // so they all get the same normal. Checking that is cheaper than summing per corner.
    bool all_share = true;
    for (size_t i = 0; i < local.size() && all_share; ++i) {
      for (const Corner& other : local) {
        if (other.has_area && !includes(local[i], other, rules)) {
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
        out.indices[corner_of[i]] = out.indices[corner_of[0]];
        continue;
      }
      for (const Corner& other : local) {
        if (!includes(local[i], other, rules)) continue;
        sum += double{other.weight} * glm::dvec3(other.unit);
        total += other.weight;
      }
      const glm::vec3 normal = unit_or_zero(sum, total);
      // Dedup against the output vertices already made for v (at most 64: a linear scan).
      const uint32_t made = static_cast<uint32_t>(out.source_vertex.size());
      uint32_t k = first_out;
      while (k < made && glm::vec3(out.normals[3 * k], out.normals[3 * k + 1],
                                   out.normals[3 * k + 2]) != normal) {
        ++k;
      }
      if (k == made) k = make(v, normal);
      out.indices[corner_of[i]] = k;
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
  in_blocks(corners / 3, [&](size_t first, size_t last) {
    for (size_t c = 3 * first; c < 3 * last; c += 3) {
      const glm::vec3 normal(
          face_of<NormalWeighting::uniform>(mesh.positions.data(), &indices[c]).unit());
      for (size_t k = c; k < c + 3; ++k) {
        const size_t v = indices[k];
        std::copy_n(&mesh.positions[3 * v], 3, &out.positions[3 * k]);
        store(out.normals, k, normal);
        if (colors) std::copy_n(&mesh.colors[4 * v], 4, &out.colors[4 * k]);
      }
    }
  });
  out.vertex_set_changed = true;
  return out;
}

ShadedMesh smooth_normals(const Mesh& mesh, std::vector<uint32_t> indices,
                          const NormalsOptions& options, size_t pairwise_valence) {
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
      return split_normals<W>(mesh, indices, rules, pairwise_valence);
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
  return detail::build_normals(mesh, options, kPairwiseValence);
}

namespace detail {

ShadedMesh build_normals(const Mesh& mesh, const NormalsOptions& options, size_t pairwise_valence) {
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
      return smooth_normals(mesh, std::move(indices), options, pairwise_valence);
    case NormalsMode::given:
      return given_normals(mesh, std::move(indices));
    case NormalsMode::smooth:
      return smooth_normals(mesh, std::move(indices), options, pairwise_valence);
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

}  // namespace detail
}  // namespace lightcast
