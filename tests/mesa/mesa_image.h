// Mesa as a reference renderer: a lightcast Scene drawn by OSMesa (Mesa 22.3's llvmpipe) the way an
// OpenGL 1.x program draws it, to compare with lightcast::render pixel by pixel.
//
// Set up as a GL program would (gl_state.h): the matrices lightcast uses, glLight, glMaterial for
// both faces; per object glShadeModel, glFrontFace / glCullFace and the object's shaded mesh
// (lightcast::shade_geometry: the very triangles lightcast lights) as client arrays drawn with
// glDrawElements(GL_TRIANGLES); GL_DEPTH_TEST with GL_LESS, GL_NORMALIZE, clear to the background.
//
// What the fixed function cannot express is refused (std::invalid_argument): phong shading, flat
// shading with flat_color average (GL's flat colour is the provoking vertex's; mesa_flat_average
// is its reference), interpolation "screen" and the lecture model (glsl_reference.h has them),
// samples > 1 (draw once per sample offset: `offset`), image regions, more lights than
// GL_MAX_LIGHTS.
//
// The image context of gl_state.h, separate from mesa_reference's; not thread-safe.
#pragma once

#include <cstdint>
#include <vector>

#include "core/image.h"
#include "core/scene.h"
#include "tests/mesa/gl_state.h"

namespace lightcast::mesa {

// The colour buffer after drawing the scene, rows from the TOP (flipped from GL's bottom-up
// window rows), as Mesa wrote it to an RGBA32F buffer. Measured on Mesa 22.3: for triangles the
// colour sum of separate specular comes out clamped to 1 here, although mesa_reference.h found
// it unclamped for GL_POINTS in the same kind of buffer; clamp before comparing all the same, as
// an 8-bit framebuffer would.
Image mesa_render(const Scene& scene, PixelOffset offset = kPixelCentre);

// mesa_render into a framebuffer object whose colour attachment is GL_SRGB8_ALPHA8, drawn with
// GL_FRAMEBUFFER_SRGB enabled: every fragment's R, G and B (and the clear colour's) encoded by the
// sRGB transfer function as they are written (GL 3.0 section 4.1.8). The stored bytes, RGBA, rows
// from the TOP, read back with GL_FRAMEBUFFER_SRGB disabled (no decoding on the way out).
std::vector<uint8_t> mesa_render_srgb(const Scene& scene, PixelOffset offset = kPixelCentre);

// Each colour as one fragment (a point, lighting off) written to an sRGB framebuffer as above:
// the bytes Mesa stores for it, RGBA, one pixel per colour in order. How llvmpipe encodes.
std::vector<uint8_t> mesa_srgb_fragments(const std::vector<Color>& colors);

// Which triangle GL drew at each pixel (rows from the top): 0 for the background, else 1 + the
// triangle's index counted over all objects in order (object 0's triangles first), each object's
// triangles being those of shade_geometry(object). Drawn with the same matrices, depth test and
// culling as mesa_render, lighting off, each triangle in its own flat colour. Any shading and
// lighting model: only the geometry counts.
std::vector<uint32_t> mesa_triangle_ids(const Scene& scene, PixelOffset offset = kPixelCentre);

// The reference for flat shading with flat_color "average": each triangle drawn in the mean of
// its three vertices' colours as GL lights them (mesa_vertex_colors: Mesa's fixed function, front
// colours, or the back colours where the triangle faces away under two-sided lighting). Every
// object is taken as flat average, whatever its shading; the opengl lighting model only.
Image mesa_flat_average(const Scene& scene, PixelOffset offset = kPixelCentre);

}  // namespace lightcast::mesa
