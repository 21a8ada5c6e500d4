#include "tests/mesa/mesa_image.h"

#include <GL/gl.h>
#include <GL/osmesa.h>
#include <stdlib.h>  // setenv

#include <algorithm>
#include <glm/gtc/type_ptr.hpp>
#include <stdexcept>
#include <string>

#include "core/camera.h"
#include "core/shade_geometry.h"

namespace lightcast::mesa {
namespace {

class ImageContext {
 public:
  // Makes the context current on a fresh float colour buffer (and depth buffer) of w x h.
  static ImageContext& current(int w, int h) {
    static ImageContext context;
    context.buffer_.assign(static_cast<size_t>(w) * h * 4, 0.0f);
    if (!OSMesaMakeCurrent(context.ctx_, context.buffer_.data(), GL_FLOAT, w, h))
      throw std::runtime_error("OSMesaMakeCurrent failed for a " + std::to_string(w) + "x" +
                               std::to_string(h) + " image");
    return context;
  }

 private:
  ImageContext() {
    // As in mesa_reference.cpp: every new lighting state is a new llvmpipe shader, and LLVM's
    // optimisation passes dominate the time without changing the results. One rasteriser thread:
    // the images are small and the machine is shared. Both only matter before the first OSMesa
    // context of the process; an environment that sets them wins.
    setenv("GALLIVM_PERF", "nopt", 0);
    setenv("LP_NUM_THREADS", "1", 0);
    ctx_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (!ctx_) throw std::runtime_error("OSMesaCreateContextExt failed");
  }
  ~ImageContext() { OSMesaDestroyContext(ctx_); }
  OSMesaContext ctx_ = nullptr;
  std::vector<float> buffer_;
};

void check_gl(const char* where) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR)
    throw std::runtime_error(std::string("GL error 0x") + std::to_string(e) + " in " + where);
}

void refuse(const std::string& what) {
  throw std::invalid_argument("mesa_render: " + what + " has no OpenGL 1.x equivalent here");
}

// Refuses what the fixed-function pipeline cannot draw as lightcast would.
void check_scene(const Scene& scene) {
  if (scene.lighting.model != LightingModel::opengl) refuse("the lecture lighting model");
  if (scene.image.samples != 1) refuse("samples > 1");
  if (scene.image.region) refuse("an image region");
  if (scene.image.width <= 0 || scene.image.height <= 0) refuse("an empty image");
  for (const Object& o : scene.objects) {
    const Shading shading = o.shading.value_or(scene.shading);
    if (shading == Shading::phong) refuse("phong shading");
    if (shading == Shading::flat && o.flat_color != FlatColor::provoking)
      refuse("flat shading with flat_color average");
    if (shading != Shading::flat &&
        o.interpolation.value_or(scene.interpolation) == Interpolation::screen)
      refuse("screen-space interpolation");
  }
}

GLenum gl_color_material(ColorMaterial mode) {
  switch (mode) {
    case ColorMaterial::ambient:
      return GL_AMBIENT;
    case ColorMaterial::diffuse:
      return GL_DIFFUSE;
    case ColorMaterial::ambient_and_diffuse:
      return GL_AMBIENT_AND_DIFFUSE;
    case ColorMaterial::specular:
      return GL_SPECULAR;
    case ColorMaterial::emission:
      return GL_EMISSION;
    case ColorMaterial::none:
      break;
  }
  return GL_NONE;
}

void load_material(GLenum face, const Material& m) {
  glMaterialfv(face, GL_AMBIENT, glm::value_ptr(m.ambient));
  glMaterialfv(face, GL_DIFFUSE, glm::value_ptr(m.diffuse));
  glMaterialfv(face, GL_SPECULAR, glm::value_ptr(m.specular));
  glMaterialfv(face, GL_EMISSION, glm::value_ptr(m.emission));
  glMaterialf(face, GL_SHININESS, m.shininess);
}

// Viewport, projection, depth test and the cleared buffers: everything both passes share. Leaves
// GL_MODELVIEW current.
glm::mat4 begin_frame(const Scene& scene, const Color& clear) {
  const int w = scene.image.width, h = scene.image.height;
  glViewport(0, 0, w, h);
  glDepthRange(0.0, 1.0);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_DITHER);
  glDisable(GL_ALPHA_TEST);
  glDisable(GL_POLYGON_OFFSET_FILL);
  glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glClearColor(clear.r, clear.g, clear.b, clear.a);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  glMatrixMode(GL_PROJECTION);
  glLoadMatrixf(glm::value_ptr(
      projection_matrix(scene.camera, static_cast<float>(w) / static_cast<float>(h))));
  glMatrixMode(GL_MODELVIEW);
  return view_matrix(scene.camera);
}

// glFrontFace / glCullFace of one object, and its ModelView.
void load_object_state(const Object& o, const glm::mat4& view) {
  glFrontFace(o.front_face == FrontFace::ccw ? GL_CCW : GL_CW);
  if (o.cull == Cull::none) {
    glDisable(GL_CULL_FACE);
  } else {
    glCullFace(o.cull == Cull::back ? GL_BACK : GL_FRONT);
    glEnable(GL_CULL_FACE);
  }
  glLoadMatrixf(glm::value_ptr(view));
  glMultMatrixf(glm::value_ptr(o.model));
}

void load_lights(const Scene& scene, const glm::mat4& view) {
  GLint max = 0;
  glGetIntegerv(GL_MAX_LIGHTS, &max);
  if (static_cast<GLint>(scene.lights.size()) > max)
    throw std::invalid_argument("mesa_render: more lights than GL_MAX_LIGHTS");
  const LightModel& lm = scene.lighting;
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, glm::value_ptr(lm.ambient));
  glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, lm.local_viewer ? GL_TRUE : GL_FALSE);
  glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, lm.two_side ? GL_TRUE : GL_FALSE);
  glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL,
                lm.separate_specular ? GL_SEPARATE_SPECULAR_COLOR : GL_SINGLE_COLOR);
  for (GLint i = 0; i < max; ++i) glDisable(GL_LIGHT0 + i);
  // glLight carries POSITION and SPOT_DIRECTION by the ModelView current at the call: the view for
  // a light placed in the world, the identity for one fixed to the eye.
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    const Light& l = scene.lights[i];
    const GLenum id = GL_LIGHT0 + static_cast<GLenum>(i);
    if (l.space == LightSpace::world)
      glLoadMatrixf(glm::value_ptr(view));
    else
      glLoadIdentity();
    glLightfv(id, GL_AMBIENT, glm::value_ptr(l.ambient));
    glLightfv(id, GL_DIFFUSE, glm::value_ptr(l.diffuse));
    glLightfv(id, GL_SPECULAR, glm::value_ptr(l.specular));
    glLightfv(id, GL_POSITION, glm::value_ptr(l.position));
    glLightfv(id, GL_SPOT_DIRECTION, glm::value_ptr(l.spot_direction));
    glLightf(id, GL_SPOT_EXPONENT, l.spot_exponent);
    glLightf(id, GL_SPOT_CUTOFF, l.spot_cutoff);
    glLightf(id, GL_CONSTANT_ATTENUATION, l.attenuation.constant);
    glLightf(id, GL_LINEAR_ATTENUATION, l.attenuation.linear);
    glLightf(id, GL_QUADRATIC_ATTENUATION, l.attenuation.quadratic);
    glEnable(id);
  }
}

// The colour buffer, flipped from GL's bottom-up rows to the image's top-down ones.
Image read_back(int w, int h) {
  std::vector<float> gl(static_cast<size_t>(w) * h * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, gl.data());
  check_gl("glReadPixels");
  Image image;
  image.width = w;
  image.height = h;
  image.rgba.resize(gl.size());
  const size_t row = static_cast<size_t>(w) * 4;
  for (int y = 0; y < h; ++y)
    std::copy_n(&gl[static_cast<size_t>(h - 1 - y) * row], row, &image.rgba[y * row]);
  return image;
}

}  // namespace

Image mesa_render(const Scene& scene) {
  check_scene(scene);
  ImageContext::current(scene.image.width, scene.image.height);
  const glm::mat4 view = begin_frame(scene, scene.image.background);

  glEnable(GL_LIGHTING);
  glEnable(GL_NORMALIZE);
  glDisable(GL_RESCALE_NORMAL);
  load_lights(scene, view);

  for (const Object& o : scene.objects) {
    const ShadedMesh mesh = shade_geometry(o);
    if (mesh.indices.empty()) continue;
    // Materials before glColorMaterial: enabling GL_COLOR_MATERIAL overwrites the tracked property.
    glDisable(GL_COLOR_MATERIAL);
    load_material(GL_FRONT, o.material);
    load_material(GL_BACK, o.back_material);
    const bool tracked = o.color_material != ColorMaterial::none;
    const bool colors = tracked && mesh.colors.size() == 4 * mesh.vertex_count();
    if (tracked) {
      glColorMaterial(GL_FRONT_AND_BACK, gl_color_material(o.color_material));
      // Without mesh colours the current colour is tracked: GL's default (1,1,1,1), as lightcast.
      glColor4f(1.0f, 1.0f, 1.0f, 1.0f);
      glEnable(GL_COLOR_MATERIAL);
    }
    // GL_FLAT takes the provoking (last) vertex's colour, which is flat_color "provoking".
    glShadeModel(o.shading.value_or(scene.shading) == Shading::flat ? GL_FLAT : GL_SMOOTH);
    load_object_state(o, view);

    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    glVertexPointer(3, GL_FLOAT, 0, mesh.positions.data());
    glNormalPointer(GL_FLOAT, 0, mesh.normals.data());
    if (colors) {
      glEnableClientState(GL_COLOR_ARRAY);
      glColorPointer(4, GL_FLOAT, 0, mesh.colors.data());
    }
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(mesh.indices.size()), GL_UNSIGNED_INT,
                   mesh.indices.data());
    glDisableClientState(GL_COLOR_ARRAY);
    glDisableClientState(GL_NORMAL_ARRAY);
    glDisableClientState(GL_VERTEX_ARRAY);
    check_gl("mesa_render draw");
  }
  glDisable(GL_COLOR_MATERIAL);
  return read_back(scene.image.width, scene.image.height);
}

std::vector<uint32_t> mesa_triangle_ids(const Scene& scene) {
  check_scene(scene);
  ImageContext::current(scene.image.width, scene.image.height);
  const glm::mat4 view = begin_frame(scene, Color(0.0f, 0.0f, 0.0f, 0.0f));
  glDisable(GL_LIGHTING);
  glDisable(GL_COLOR_MATERIAL);
  glShadeModel(GL_FLAT);

  uint32_t next_id = 1;
  for (const Object& o : scene.objects) {
    const ShadedMesh mesh = shade_geometry(o);
    const size_t triangles = mesh.triangle_count();
    if (next_id + triangles >= (1u << 24)) throw std::runtime_error("too many triangles for ids");
    // Vertices unshared, so that each triangle can carry its own colour: id in 8-bit steps of
    // R, G, B, which a float buffer stores exactly enough to decode by rounding.
    std::vector<float> positions, colors;
    positions.reserve(9 * triangles);
    colors.reserve(12 * triangles);
    for (size_t t = 0; t < triangles; ++t, ++next_id) {
      const Color c((next_id & 0xFFu) / 255.0f, ((next_id >> 8) & 0xFFu) / 255.0f,
                    ((next_id >> 16) & 0xFFu) / 255.0f, 1.0f);
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = mesh.indices[3 * t + k];
        positions.insert(positions.end(), &mesh.positions[3 * v], &mesh.positions[3 * v + 3]);
        colors.insert(colors.end(), {c.r, c.g, c.b, c.a});
      }
    }
    if (triangles == 0) continue;
    load_object_state(o, view);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_COLOR_ARRAY);
    glVertexPointer(3, GL_FLOAT, 0, positions.data());
    glColorPointer(4, GL_FLOAT, 0, colors.data());
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(3 * triangles));
    glDisableClientState(GL_COLOR_ARRAY);
    glDisableClientState(GL_VERTEX_ARRAY);
    check_gl("mesa_triangle_ids draw");
  }

  const Image image = read_back(scene.image.width, scene.image.height);
  std::vector<uint32_t> ids(static_cast<size_t>(image.width) * image.height);
  for (size_t i = 0; i < ids.size(); ++i) {
    const float* p = &image.rgba[4 * i];
    if (p[3] == 0.0f) continue;  // background (cleared to alpha 0; every triangle has alpha 1)
    const auto byte = [](float v) { return static_cast<uint32_t>(v * 255.0f + 0.5f); };
    ids[i] = byte(p[0]) | byte(p[1]) << 8 | byte(p[2]) << 16;
  }
  return ids;
}

}  // namespace lightcast::mesa
