// The GLSL restatement of the lighting equation (glsl_reference.h), proved against Mesa's fixed
// function before it is trusted as the reference for what the fixed function cannot draw. Both run
// in the same Mesa context over the same triangles and pixels, so their images must be the same
// everywhere but on triangles with a singular vertex (random_scene.h): to kFloatTolerance before
// quantising (measured: at most 8e-5, from llvmpipe's pow compiled in two programs). So the 8-bit
// images are equal but where a value lies within 255 * kFloatTolerance of a rounding tie (k + 0.5
// out of 255), and there they are one step apart (measured: 31 pixels of 1.55 million in the GCC
// build, 200 of 0.77 million in the clang one, whose random scenes differ: see rand.h).
#include "tests/mesa/glsl_reference.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "tests/mesa/image_agreement.h"
#include "tests/mesa/image_scenes.h"
#include "tests/mesa/mesa_image.h"

namespace lightcast::mesa {
namespace {

constexpr float kFloatTolerance = 1e-4f;

struct Sameness {
  size_t drawn = 0, compared = 0, left_out = 0, differing = 0;
  int max_diff = 0;          // in 8-bit steps
  float max_float_diff = 0;  // before quantising
  std::string worst;
};

// The GLSL image against the fixed function's, pixel by pixel over every pixel GL drew.
Sameness sameness(const Scene& s, const std::string& name) {
  const Image ff = mesa_render(s);
  const Image glsl = glsl_render(s);
  const std::vector<uint32_t> ids = mesa_triangle_ids(s);
  const std::vector<bool> singular = glsl_singular_pixels(s);
  Sameness r;
  for (int y = 0; y < s.image.height; ++y)
    for (int x = 0; x < s.image.width; ++x) {
      const size_t i = static_cast<size_t>(y) * s.image.width + x;
      const float *a = ff.pixel(x, y), *b = glsl.pixel(x, y);
      int diff = 0;
      for (int c = 0; c < 4; ++c) diff = std::max(diff, std::abs(quantise(a[c]) - quantise(b[c])));
      if (ids[i] == 0) {
        EXPECT_EQ(diff, 0) << name << ": background pixel (" << x << ", " << y << ")";
        continue;
      }
      ++r.drawn;
      if (singular[i]) {
        ++r.left_out;
        continue;
      }
      ++r.compared;
      r.differing += diff > 0;
      for (int c = 0; c < 4; ++c)
        r.max_float_diff = std::max(r.max_float_diff, std::abs(a[c] - b[c]));
      if (diff > r.max_diff) {
        r.max_diff = diff;
        r.worst = name + " pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                  "): fixed function " + rgba_string(a) + ", GLSL " + rgba_string(b);
      }
    }
  return r;
}

void check_random_scenes(unsigned seed, bool vertex_colors) {
  constexpr int kScenes = 40;
  Rand r(seed);
  Sameness total;
  for (int i = 0; i < kScenes; ++i) {
    std::string description;
    Scene s = random_scene(r, description);
    if (vertex_colors) add_vertex_colors(r, s);
    const std::string name = "random " + std::to_string(i);
    const Sameness a = sameness(s, name);
    std::printf("%s (%s): %zu px drawn, %zu compared, %zu differ, max %d/255, in float %.2g\n",
                name.c_str(), description.c_str(), a.drawn, a.compared, a.differing, a.max_diff,
                a.max_float_diff);
    if (a.max_diff > 0) std::printf("  worst: %s\n", a.worst.c_str());
    EXPECT_LE(a.max_diff, 1) << a.worst;
    EXPECT_LE(a.max_float_diff, kFloatTolerance) << name;
    EXPECT_GT(a.compared, a.drawn / 2) << name << ": too much left out";
    total.drawn += a.drawn, total.compared += a.compared, total.differing += a.differing;
    total.max_diff = std::max(total.max_diff, a.max_diff);
    total.max_float_diff = std::max(total.max_float_diff, a.max_float_diff);
  }
  std::printf("all: %zu px drawn, %zu compared, %zu differ, max %d/255, in float %.2g\n",
              total.drawn, total.compared, total.differing, total.max_diff, total.max_float_diff);
  EXPECT_GT(total.compared, 100000u);
}

TEST(GlslReference, CompilesUnderMesa) {
  const std::string version = glsl_version();
  std::printf("GLSL %s\n", version.c_str());
  EXPECT_GE(std::stod(version), 1.30);
}

// Gouraud and flat (provoking) per vertex, front and back, both light models' switches, every
// kind of light: the restatement is the fixed function's equation.
TEST(GlslReference, GouraudAndFlatEqualTheFixedFunction) {
  check_random_scenes(20261220, false);
}

// With a colour per vertex and every glColorMaterial mode: the tracked fields are taken as GL does.
TEST(GlslReference, ColorMaterialEqualsTheFixedFunction) {
  check_random_scenes(20261221, true);
}

}  // namespace
}  // namespace lightcast::mesa
