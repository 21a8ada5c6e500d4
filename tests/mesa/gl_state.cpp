#include "tests/mesa/gl_state.h"

#include <GL/osmesa.h>
#include <stdlib.h>  // setenv

#include <algorithm>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <stdexcept>
#include <vector>

#include "core/camera.h"

namespace lightcast::mesa {
namespace {

class Context {
 public:
  static Context& instance() {
    static Context context;
    return context;
  }
  void make_current(int w, int h, GLenum type) {
    const size_t channel = type == GL_FLOAT ? sizeof(float) : 1;
    buffer_.assign(static_cast<size_t>(w) * h * 4 * channel, 0);
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), type, w, h))
      throw std::runtime_error("OSMesaMakeCurrent failed for a " + std::to_string(w) + "x" +
                               std::to_string(h) + " buffer");
  }
  void* buffer() { return buffer_.data(); }

 private:
  Context() {
    setenv("GALLIVM_PERF", "nopt", 0);
    setenv("LP_NUM_THREADS", "1", 0);
    // A compatibility profile, so that shaders read the fixed-function state (gl_LightSource[],
    // gl_FrontMaterial, gl_NormalMatrix) that the fixed-function reference sets.
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_PROFILE,
                           OSMESA_COMPAT_PROFILE,
                           0};
    ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx_) throw std::runtime_error("OSMesaCreateContextAttribs failed");
  }
  ~Context() { OSMesaDestroyContext(ctx_); }
  OSMesaContext ctx_ = nullptr;
  // Floats are 4-byte aligned in it (std::allocator's alignment is at least max_align_t's).
  std::vector<unsigned char> buffer_;
};

}  // namespace

void make_context_current(int w, int h, GLenum type) {
  Context::instance().make_current(w, h, type);
}

void* context_buffer() {
  return Context::instance().buffer();
}

void check_gl(const char* where) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR)
    throw std::runtime_error(std::string("GL error 0x") + std::to_string(e) + " in " + where);
}

glm::mat4 begin_frame(const Scene& scene, const Color& clear, PixelOffset offset) {
  const int w = scene.image.width, h = scene.image.height;
  glViewport(0, 0, w, h);
  glDepthRange(0.0, 1.0);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_DITHER);
  glDisable(GL_ALPHA_TEST);
  glDisable(GL_POLYGON_OFFSET_FILL);
  glDisable(GL_MULTISAMPLE);
  glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glClearColor(clear.r, clear.g, clear.b, clear.a);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  // GL samples a pixel at its centre. To sample it at `offset` instead, the geometry moves by
  // (centre - offset) in window space: x right, and y up in GL's window where the offset's y is
  // down from the pixel's top, so by offset.y - 0.5 there. In NDC a pixel is 2 / size.
  const glm::vec2 shift(2.0f * (kPixelCentre.x - offset.x) / static_cast<float>(w),
                        2.0f * (offset.y - kPixelCentre.y) / static_cast<float>(h));
  const glm::mat4 jitter = glm::translate(glm::mat4(1.0f), glm::vec3(shift, 0.0f));
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixf(glm::value_ptr(
      jitter * projection_matrix(scene.camera, static_cast<float>(w) / static_cast<float>(h))));
  glMatrixMode(GL_MODELVIEW);
  return view_matrix(scene.camera);
}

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

void load_lights(const LightModel& lm, const std::vector<Light>& lights, const glm::mat4& view) {
  GLint max = 0;
  glGetIntegerv(GL_MAX_LIGHTS, &max);
  if (static_cast<GLint>(lights.size()) > max)
    throw std::invalid_argument("more lights than GL_MAX_LIGHTS");
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, glm::value_ptr(lm.ambient));
  glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, lm.local_viewer ? GL_TRUE : GL_FALSE);
  glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, lm.two_side ? GL_TRUE : GL_FALSE);
  glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL,
                lm.separate_specular ? GL_SEPARATE_SPECULAR_COLOR : GL_SINGLE_COLOR);
  for (GLint i = 0; i < max; ++i) glDisable(GL_LIGHT0 + i);
  // glLight carries POSITION and SPOT_DIRECTION by the ModelView current at the call: the view for
  // a light placed in the world, the identity for one fixed to the eye.
  glMatrixMode(GL_MODELVIEW);
  for (size_t i = 0; i < lights.size(); ++i) {
    const Light& l = lights[i];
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

void draw_mesh(const ShadedMesh& mesh) {
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  glVertexPointer(3, GL_FLOAT, 0, mesh.positions.data());
  glNormalPointer(GL_FLOAT, 0, mesh.normals.data());
  if (mesh.colors.size() == 4 * mesh.vertex_count()) {
    glEnableClientState(GL_COLOR_ARRAY);
    glColorPointer(4, GL_FLOAT, 0, mesh.colors.data());
  }
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(mesh.indices.size()), GL_UNSIGNED_INT,
                 mesh.indices.data());
  glDisableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_NORMAL_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
  check_gl("draw_mesh");
}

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

}  // namespace lightcast::mesa
