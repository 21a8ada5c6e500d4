// Mesa as a reference renderer: a lightcast Scene drawn by OSMesa (Mesa 22.3's llvmpipe) the way an
// OpenGL 1.x program draws it, to compare with lightcast::render pixel by pixel.
//
// Set up as a GL program would: glViewport at the image size; glLoadMatrixf of
// lightcast::projection_matrix and view_matrix (the same matrices lightcast uses); glLight under
// the view for world lights, under the identity for eye lights; per object glMultMatrixf(model),
// glMaterial for both faces, glShadeModel, glFrontFace / glCullFace, and the object's shaded mesh
// (lightcast::shade_geometry: the very triangles lightcast lights) as client arrays drawn with
// glDrawElements(GL_TRIANGLES); GL_DEPTH_TEST with GL_LESS, GL_NORMALIZE, clear to the background.
//
// What GL cannot express is refused (std::invalid_argument): phong shading, flat shading with
// flat_color average (GL's flat colour is the provoking vertex's), interpolation "screen",
// samples > 1, image regions, the lecture lighting model, more lights than GL_MAX_LIGHTS.
//
// Own OSMesa context (a float colour buffer of the image's size, 24-bit depth), separate from
// mesa_reference's; not thread-safe. GALLIVM_PERF=nopt and LP_NUM_THREADS=1 are set unless the
// environment has them (they only take effect if no OSMesa context existed before).
#pragma once

#include <cstdint>
#include <vector>

#include "core/image.h"
#include "core/scene.h"

namespace lightcast::mesa {

// The colour buffer after drawing the scene, rows from the TOP (flipped from GL's bottom-up
// window rows), as Mesa wrote it to an RGBA32F buffer. Measured on Mesa 22.3: for triangles the
// colour sum of separate specular comes out clamped to 1 here, although mesa_reference.h found
// it unclamped for GL_POINTS in the same kind of buffer; clamp before comparing all the same, as
// an 8-bit framebuffer would.
Image mesa_render(const Scene& scene);

// Which triangle GL drew at each pixel (rows from the top): 0 for the background, else 1 + the
// triangle's index counted over all objects in order (object 0's triangles first), each object's
// triangles being those of shade_geometry(object). Drawn with the same matrices, depth test and
// culling as mesa_render, lighting off, each triangle in its own flat colour.
std::vector<uint32_t> mesa_triangle_ids(const Scene& scene);

}  // namespace lightcast::mesa
