// The OpenGL state a lightcast Scene sets up, shared by the two image references: Mesa's
// fixed-function pipeline (mesa_image.h) and the per-fragment GLSL restatement of the lighting
// equation (glsl_reference.h). Both draw in one OSMesa context with a float colour buffer of the
// image's size and a 24-bit depth buffer, set up as an OpenGL program would: glViewport at the
// image size, the projection and view of lightcast::projection_matrix / view_matrix, glLight under
// the view for world lights and under the identity for eye lights, glMaterial for both faces.
//
// Not thread-safe: one context per process, made current on the calling thread.
#pragma once

#include <GL/gl.h>

#include <glm/glm.hpp>
#include <string>

#include "core/image.h"
#include "core/scene.h"

namespace lightcast::mesa {

// Makes the shared context current on a fresh w x h float colour buffer and depth buffer. The
// context is a compatibility profile (built-in light, material and matrix state readable from
// GLSL). Sets GALLIVM_PERF=nopt and LP_NUM_THREADS=1 unless the environment has them.
void make_image_context_current(int w, int h);

// Throws std::runtime_error naming `where` if GL has an error pending.
void check_gl(const char* where);

// Where a pixel's one sample lies in it, as lightcast's sample offsets say it: x from the pixel's
// left edge, y from its TOP edge, both in [0, 1). GL samples the centre (0.5, 0.5); any other
// offset is drawn by moving the geometry by the difference in window space (the projection
// jittered, as the accumulation-buffer anti-aliasing of the OpenGL Programming Guide does).
using PixelOffset = glm::vec2;
inline constexpr PixelOffset kPixelCentre{0.5f, 0.5f};

// Viewport, projection (jittered to `offset`), depth test and the cleared buffers. Leaves
// GL_MODELVIEW current and returns the view matrix.
glm::mat4 begin_frame(const Scene& scene, const Color& clear, PixelOffset offset = kPixelCentre);

// glFrontFace / glCullFace of one object, and its ModelView (view * model).
void load_object_state(const Object& o, const glm::mat4& view);

// The light model and every light (throws std::invalid_argument past GL_MAX_LIGHTS).
void load_lights(const Scene& scene, const glm::mat4& view);

// glMaterial of one face.
void load_material(GLenum face, const Material& m);

// The colour buffer, flipped from GL's bottom-up rows to the image's top-down ones.
Image read_back(int w, int h);

}  // namespace lightcast::mesa
