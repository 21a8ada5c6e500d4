// Comparing a lightcast image with a reference image drawn by Mesa (the fixed function of
// mesa_image.h, or the GLSL restatement of glsl_reference.h): both quantised to 8 bits and
// compared pixel by pixel away from silhouettes and triangle edges, where which triangle covers a
// pixel is not in doubt: there the two must agree to 2/255. (Measured: lightcast and the fixed
// function agree to ~6e-6 before quantising, so a 1/255 difference is a value within that of a
// rounding tie, k + 0.5 out of 255.)
//
// The interior mask comes from GL itself: an ID buffer (mesa_triangle_ids) and only pixels whose
// 3x3 neighbourhood is one single triangle. Triangles with a vertex where the lighting equation
// is discontinuous (a spot cone boundary, n.L ~ 0: see random_scene.h) are left out too: there a
// float rounding flips a whole vertex colour. Per-fragment references give their own pixels to
// leave out instead (glsl_singular_pixels).
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/scene.h"

namespace lightcast::mesa {

inline constexpr int kTolerance = 2;  // per channel, in 1/255
// The interior must be a meaningful part of what GL drew, or the test would compare nothing.
inline constexpr double kMinInteriorShare = 0.30;
inline constexpr size_t kMinCompared = 1000;  // pixels, after the triangles left out

// A channel in 8 bits, as an 8-bit framebuffer stores it.
int quantise(float v);

// lightcast on two threads (the machine is shared); the image does not depend on the count.
Image lightcast_image(const Scene& scene);

// "(r g b a) = 8-bit (R G B A)", for failure messages.
std::string rgba_string(const float* p);

// Per triangle id (as mesa_triangle_ids numbers them, 0 unused), whether it has a vertex where
// two correct float implementations may disagree by far more than a rounding; `count` of them.
std::vector<bool> singular_triangles(const Scene& scene, size_t& count);

// Per triangle id, whether a per-vertex colour sum could show (the separate-specular bug, fixed):
// a Gouraud object under separate specular with a vertex whose primary + secondary colour, as
// Mesa's vertex stage computes them, exceeds 1 in a channel, on either side.
std::vector<bool> saturated_sum_triangles(const Scene& scene, size_t& count);

struct ImageAgreement {
  size_t object_pixels = 0;  // pixels where GL drew a triangle
  size_t interior = 0;       // of those, compared: 3x3 of one triangle, not left out
  size_t left_out = 0;       // interior-shaped pixels of singular triangles
  size_t singular_triangles = 0;
  size_t left_out_saturated = 0;  // interior-shaped pixels of saturated-sum triangles (the bug)
  size_t saturated_triangles = 0;
  int max_diff = 0;           // over the interior, in 1/255
  int max_diff_anywhere = 0;  // over every pixel (edges included), for the record
  float max_float_diff = 0;   // over the interior, before quantising (both clamped to [0,1])
  size_t histogram[4] = {};   // interior pixels by max channel difference 0, 1, 2, > 2
  size_t failures = 0;
  std::string worst;

  // The interior mask's part of the object: pixels compared plus those left out by triangle.
  size_t mask() const { return interior + left_out + left_out_saturated; }
  double mask_share() const { return object_pixels ? double(mask()) / object_pixels : 0.0; }
  void add(const ImageAgreement& o) {
    object_pixels += o.object_pixels, interior += o.interior, left_out += o.left_out;
    singular_triangles += o.singular_triangles;
    left_out_saturated += o.left_out_saturated, saturated_triangles += o.saturated_triangles;
    max_diff = std::max(max_diff, o.max_diff);
    max_diff_anywhere = std::max(max_diff_anywhere, o.max_diff_anywhere);
    max_float_diff = std::max(max_float_diff, o.max_float_diff);
    for (int i = 0; i < 4; ++i) histogram[i] += o.histogram[i];
    failures += o.failures;
  }
  void print(const char* name) const {
    std::printf(
        "%-34s mask %6zu of %6zu object px (%4.1f%%), compared %6zu: max diff %d/255 "
        "(0:%zu 1:%zu 2:%zu >2:%zu), in float %.2g; anywhere %d/255; left out: %zu px of %zu "
        "singular triangles, %zu px of %zu saturated-sum triangles\n",
        name, mask(), object_pixels, 100.0 * mask_share(), interior, max_diff, histogram[0],
        histogram[1], histogram[2], histogram[3], max_float_diff, max_diff_anywhere, left_out,
        singular_triangles, left_out_saturated, saturated_triangles);
  }
};

struct CompareOptions {
  // False only counts (for the checks that lightcast's other modes are visibly NOT the reference).
  bool report = true;
  // With report: check that the interior mask holds enough of the object, and enough pixels.
  bool check_coverage = true;
  // Leave out triangles the fixed separate-specular bug affected.
  bool leave_out_saturated = false;
  // Per pixel (rows from the top), what to leave out, in place of singular_triangles: for
  // per-fragment references, whose discontinuities run through triangles.
  const std::vector<bool>* singular_pixels = nullptr;
};

// Compares `ours` with the reference image `gl` of `scene` over the interior mask of `ids`
// (mesa_triangle_ids of the same scene), failing the test (ADD_FAILURE, with the first five
// pixels) where a channel differs by more than kTolerance, and checking that enough was compared.
ImageAgreement compare_images(const Scene& scene, const Image& gl, const std::vector<uint32_t>& ids,
                              const Image& ours, const std::string& name,
                              const CompareOptions& options = {});

}  // namespace lightcast::mesa
