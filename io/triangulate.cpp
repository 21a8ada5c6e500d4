#include "io/triangulate.h"

#include <cmath>
#include <glm/glm.hpp>

#include "core/cancellation.h"

namespace lightcast::io {
namespace {

constexpr size_t kMaxEarClip = 32;

glm::vec3 at(const float* positions, uint32_t v) {
  return {positions[3 * size_t(v)], positions[3 * size_t(v) + 1], positions[3 * size_t(v) + 2]};
}

// A polygon can have as many corners as the file has bytes for: its loops poll for cancellation.
void fan(size_t n, std::vector<uint32_t>& out) {
  CancelPoll poll;
  for (size_t k = 1; k + 1 < n; ++k) {
    poll.tick();
    out.push_back(0);
    out.push_back(uint32_t(k));
    out.push_back(uint32_t(k + 1));
  }
}

// Twice the signed area of the 2D triangle.
double cross2(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

}  // namespace

void triangulate_polygon(const float* positions, const uint32_t* corners, size_t n,
                         std::vector<uint32_t>& out) {
  if (n < 3) return;
  if (n == 3) {
    out.insert(out.end(), {0u, 1u, 2u});
    return;
  }
  // Newell's normal: robust for non-planar and concave polygons.
  CancelPoll poll;
  glm::dvec3 normal(0.0);
  for (size_t i = 0; i < n; ++i) {
    poll.tick();
    const glm::dvec3 a = at(positions, corners[i]), b = at(positions, corners[(i + 1) % n]);
    normal +=
        glm::dvec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
  }
  const glm::dvec3 m = glm::abs(normal);
  if (m.x + m.y + m.z == 0.0) {
    fan(n, out);  // degenerate: no plane to clip in
    return;
  }
  // Project onto the plane of the two other axes, oriented so the polygon is counter-clockwise.
  const int axis = m.x >= m.y && m.x >= m.z ? 0 : (m.y >= m.z ? 1 : 2);
  const int u = (axis + 1) % 3, w = (axis + 2) % 3;
  const double sign = normal[axis] > 0 ? 1.0 : -1.0;
  std::vector<glm::dvec2> p(n);
  for (size_t i = 0; i < n; ++i) {
    poll.tick();
    const glm::vec3 q = at(positions, corners[i]);
    p[i] = {q[u], sign * q[w]};
  }
  // A convex polygon (the usual n-gon: every turn the same way) is fanned, which is right for it
  // and costs O(n). Ear clipping costs up to O(n^3): only concave polygons of at most
  // kMaxEarClip corners get it, so that no file can make triangulation take unbounded time;
  // larger concave ones are fanned (documented in docs/API.md).
  bool convex = true;
  for (size_t i = 0; i < n && convex; ++i) {
    poll.tick();
    convex = cross2(p[(i + n - 1) % n], p[i], p[(i + 1) % n]) >= 0.0;
  }
  if (convex || n > kMaxEarClip) {
    fan(n, out);
    return;
  }
  std::vector<uint32_t> left(n);
  for (size_t i = 0; i < n; ++i) left[i] = uint32_t(i);
  const size_t first = out.size();
  size_t guard = 0;
  while (left.size() > 3 && guard < 2 * n * n) {
    bool clipped = false;
    const size_t k = left.size();
    for (size_t i = 0; i < k; ++i) {
      const uint32_t a = left[(i + k - 1) % k], b = left[i], c = left[(i + 1) % k];
      if (cross2(p[a], p[b], p[c]) <= 0.0) continue;  // reflex or flat corner: not an ear
      bool inside = false;
      for (uint32_t q : left) {
        if (q == a || q == b || q == c) continue;
        if (cross2(p[a], p[b], p[q]) >= 0.0 && cross2(p[b], p[c], p[q]) >= 0.0 &&
            cross2(p[c], p[a], p[q]) >= 0.0) {
          inside = true;
          break;
        }
      }
      if (inside) continue;
      out.insert(out.end(), {a, b, c});
      left.erase(left.begin() + long(i));
      clipped = true;
      break;
    }
    ++guard;
    if (!clipped) {
      out.resize(first);  // no ear: give up on clipping, fan the whole polygon
      fan(n, out);
      return;
    }
  }
  out.insert(out.end(), {left[0], left[1], left[2]});
}

}  // namespace lightcast::io
