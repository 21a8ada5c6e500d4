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

class ImageContext {
 public:
  static ImageContext& instance() {
    static ImageContext context;
    return context;
  }
  void make_current(int w, int h) {
    buffer_.assign(static_cast<size_t>(w) * h * 4, 0.0f);
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_FLOAT, w, h))
      throw std::runtime_error("OSMesaMakeCurrent failed for a " + std::to_string(w) + "x" +
                               std::to_string(h) + " image");
  }

 private:
  ImageContext() {
    // As in mesa_reference.cpp: every new lighting state is a new llvmpipe shader, and LLVM's
    // optimisation passes dominate the time without changing the results. One rasteriser thread:
    // the images are small and the machine is shared. Both only matter before the first OSMesa
    // context of the process; an environment that sets them wins.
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
  ~ImageContext() { OSMesaDestroyContext(ctx_); }
  OSMesaContext ctx_ = nullptr;
  std::vector<float> buffer_;
};

}  // namespace

void make_image_context_current(int w, int h) {
  ImageContext::instance().make_current(w, h);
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

void load_material(GLenum face, const Material& m) {
  glMaterialfv(face, GL_AMBIENT, glm::value_ptr(m.ambient));
  glMaterialfv(face, GL_DIFFUSE, glm::value_ptr(m.diffuse));
  glMaterialfv(face, GL_SPECULAR, glm::value_ptr(m.specular));
  glMaterialfv(face, GL_EMISSION, glm::value_ptr(m.emission));
  glMaterialf(face, GL_SHININESS, m.shininess);
}

void load_lights(const Scene& scene, const glm::mat4& view) {
  GLint max = 0;
  glGetIntegerv(GL_MAX_LIGHTS, &max);
  if (static_cast<GLint>(scene.lights.size()) > max)
    throw std::invalid_argument("more lights than GL_MAX_LIGHTS");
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
