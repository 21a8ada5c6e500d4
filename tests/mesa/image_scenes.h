// Scenes for the image conformance tests: hand-made ones that show particular cases, and random
// ones (primitives under random transforms, materials, lights and cameras) with the
// configurations where Mesa 22.3 departs from the spec left out, as random_scene.h does for
// vertices.
#pragma once

#include <cmath>
#include <glm/glm.hpp>
#include <random>
#include <string>

#include "core/scene.h"
#include "tests/mesa/rand.h"

namespace lightcast::mesa {

inline constexpr int kWidth = 320, kHeight = 240;  // small enough for llvmpipe to stay fast

// A kWidth x kHeight image of a dark background, default camera and lighting, no objects.
Scene base_scene();

Material material(Color ambient, Color diffuse, Color specular, float shininess,
                  Color emission = Color(0, 0, 0, 1));

Object primitive_object(const char* name, Primitive p, const glm::mat4& model, const Material& m);

// A close perspective camera on a squashed sphere, a torus and a coarse plane receding from the
// camera (its large triangles span a wide range of depths: affine interpolation would show), lit
// by a directional light, an attenuated point light, a spot light and an eye-space headlight.
Scene lit_objects_scene();

// An open tube tipped towards the camera, so that its inside (back faces) shows through the open
// end next to its outside, and a height field seen at a grazing angle from below its rim, with a
// back material unlike the front one; separate specular.
Scene open_surfaces_scene(bool two_side);

// Every object's shading (flat ones take the provoking vertex's colour, as GL_FLAT).
void set_shading(Scene& s, Shading shading);

// One or two random primitives framed by a random camera, 1 to 4 random lights, random light
// model switches, gouraud or flat (provoking). `description` gets a line saying what it is. With
// `inside_view` the camera stands back far enough that every vertex is inside the view volume,
// usually (inside_view_volume says).
Scene random_scene(Rand& r, std::string& description, bool inside_view = false);

// Whether every vertex of every object is strictly inside the view volume, by a margin.
bool inside_view_volume(const Scene& s);

// Every object made a mesh (its shaded mesh, the same triangles) with a random colour per vertex
// and a random color_material mode tracking it.
void add_vertex_colors(Rand& r, Scene& s);

}  // namespace lightcast::mesa
