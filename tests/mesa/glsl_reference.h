// The lighting equation restated once in GLSL and run by Mesa, as the reference for what the
// fixed-function pipeline cannot draw: Phong shading, screen-space ("noperspective")
// interpolation, the lecture model, and color_material under Phong.
//
// One function, light(), restates section 2.14.1 of the OpenGL 2.1 spec over the built-in state
// that gl_state.h sets as a GL program would (gl_LightSource[], gl_FrontMaterial,
// gl_BackMaterial, gl_LightModel), with local viewer, two-sided lighting, separate specular, the
// lecture model and the color_material mode as uniforms. It is evaluated
// - per vertex for Gouraud (front and back colours, primary and secondary apart, each clamped, as
//   GL's vertex stage gives them; the fragment takes the back pair on back faces under two-sided
//   lighting and adds the two, as GL's colour sum does), and for flat "provoking" (`flat`: the last
//   vertex's colours);
// - per fragment for Phong: the eye-space position and the per-vertex unit normal interpolated,
//   the normal renormalized (zero stays zero), and on back faces under two-sided lighting negated
//   and lit with the back material; the tracked material fields from the interpolated vertex
//   colour.
// Interpolation "perspective" is GLSL's `smooth`, "screen" its `noperspective`. Positions go
// through ftransform(), so the pixels covered are exactly those of the fixed function (and of
// mesa_triangle_ids). Where Mesa clips a triangle its `noperspective` values are wrong, so screen
// scenes must keep every vertex inside the view volume (checked: std::invalid_argument).
//
// GLSL pow() is undefined at pow(0, 0): an exponent of 0 gives 1 wherever the term is on, which
// is the spec's limit and lightcast's rule (not Mesa's fixed function's, GL-LIGHTING.md).
//
// Refused (std::invalid_argument): flat_color "average" (mesa_flat_average), samples > 1 (draw
// once per offset), image regions, more lights than GL_MAX_LIGHTS.
#pragma once

#include <vector>

#include "core/image.h"
#include "core/scene.h"
#include "tests/mesa/gl_state.h"

namespace lightcast::mesa {

Image glsl_render(const Scene& scene, PixelOffset offset = kPixelCentre);

// Per pixel (rows from the top), whether what glsl_render drew there is near a discontinuity of
// the equation, where a rounding can flip the colour by far more than the tolerance: for Phong,
// the fragment's own position and normal within random_scene.h's margins of n.L = 0, of a spot
// cone's boundary, of the eye or a light; for Gouraud and flat, a triangle with such a vertex
// (for flat: the provoking one). Drawn by the same programs, so over the same pixels.
std::vector<bool> glsl_singular_pixels(const Scene& scene, PixelOffset offset = kPixelCentre);

// GL_SHADING_LANGUAGE_VERSION of the image context, for logs.
const char* glsl_version();

}  // namespace lightcast::mesa
