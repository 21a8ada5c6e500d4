// Mesa's fixed-function lighting as a reference: the colours OpenGL (Mesa 22.3's llvmpipe through
// OSMesa) computes for given vertices, lights, materials and matrices, set up the way an OpenGL
// 1.x program would (glLight under the view matrix for world lights, under the identity for eye
// lights; glMaterial for both faces; glColorMaterial; GL_NORMALIZE).
//
// Colours come back through GL_FEEDBACK (GL_3D_COLOR), which reports the vertex stage's colour
// after the vertex colour clamp. Measured on Mesa 22.3: with GL_SEPARATE_SPECULAR_COLOR the
// feedback colour is the PRIMARY colour only (the specular terms are missing from it), so the
// secondary colour is fetched by a second feedback pass in which everything but the specular
// terms is zero (see mesa_reference.cpp). mesa_framebuffer_colors() gives the colour that really
// reaches a float framebuffer, to check that the two halves add up as the spec says.
//
// Not thread-safe: one OSMesa context per process, made current on the calling thread. It sets
// GALLIVM_PERF=nopt unless the environment has GALLIVM_PERF already (see mesa_reference.cpp).
#pragma once

#include <vector>

#include "core/scene.h"
#include "core/shaded_mesh.h"

namespace lightcast::mesa {

struct MesaScene {
  LightModel model;           // model must be LightingModel::opengl
  std::vector<Light> lights;  // at most max_lights()
  glm::mat4 view{1.0f};       // the camera's ModelView; "world" lights are given under it
  glm::mat4 model_matrix{1.0f};
  Material front, back;
  ColorMaterial color_material = ColorMaterial::none;
  std::vector<glm::vec3> positions;  // object space
  std::vector<glm::vec3> normals;    // object space, any non-zero length (GL_NORMALIZE is on)
  std::vector<Color> colors;         // one per vertex; read only with color_material != none
};

struct MesaColors {
  // What GL shows: clamp(clamp(primary) + clamp(secondary)), alpha the primary's.
  std::vector<Color> front;
  std::vector<Color> back;  // only with model.two_side
  // The two vertex-stage colours as Mesa reports them (secondary zero without separate_specular).
  std::vector<Color> front_primary, front_secondary;
  std::vector<Color> back_primary, back_secondary;
};

// The vertices of one object of a scene (its shaded mesh) with the scene's lights, light model
// and camera: what mesa_vertex_colors lights. Vertices without a colour track white, as
// lightcast's do.
MesaScene vertex_scene(const Scene& scene, const Object& object, const ShadedMesh& mesh);

// GL_MAX_LIGHTS of the reference context (8 on Mesa 22.3).
int max_lights();

// GL_VERSION and GL_RENDERER of the reference context, for logs.
const char* gl_version();
const char* gl_renderer();

// Lights every vertex in Mesa. Throws std::runtime_error on a GL error or an unexpected feedback.
MesaColors mesa_vertex_colors(const MesaScene& scene);

// Front colours as written to a float (RGBA32F) framebuffer: each vertex drawn as one GL_POINTS
// point on its own pixel (the projection moves the point, not the lighting). This is after
// Mesa's colour sum, so it checks how the secondary colour is added. Measured on Mesa 22.3: the
// sum is NOT clamped here, although glClampColor(GL_CLAMP_FRAGMENT_COLOR, GL_TRUE) is set
// (llvmpipe ignores it for this buffer); an 8-bit framebuffer would saturate it at 1.
std::vector<Color> mesa_framebuffer_colors(const MesaScene& scene);

}  // namespace lightcast::mesa
