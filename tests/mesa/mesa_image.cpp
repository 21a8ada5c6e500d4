// glGenFramebuffers & co. (GL 3.0, for mesa_render_srgb's framebuffer): declared by glext.h
// (included by gl.h) only with the prototypes macro; libOSMesa exports them itself.
#define GL_GLEXT_PROTOTYPES
#include "tests/mesa/mesa_image.h"

#include <algorithm>
#include <glm/gtc/type_ptr.hpp>
#include <stdexcept>
#include <string>

#include "core/camera.h"
#include "core/shade_geometry.h"
#include "tests/mesa/gl_state.h"
#include "tests/mesa/mesa_reference.h"

namespace lightcast::mesa {
namespace {

void refuse(const std::string& what) {
  throw std::invalid_argument("mesa_render: " + what + " has no OpenGL 1.x equivalent here");
}

// Refuses a frame GL cannot draw as lightcast would: one sample per pixel, the whole frame.
void check_frame(const Scene& scene) {
  if (scene.image.samples != 1) refuse("samples > 1 (draw once per sample offset instead)");
  if (scene.image.region) refuse("an image region");
  if (scene.image.width <= 0 || scene.image.height <= 0) refuse("an empty image");
}

// Refuses what the fixed-function pipeline cannot light as lightcast would.
void check_scene(const Scene& scene) {
  check_frame(scene);
  if (scene.lighting.model != LightingModel::opengl) refuse("the lecture lighting model");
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

// Draws triangles of unshared vertices, each in its own flat colour (RGBA per triangle), with
// lighting off: the ID buffer and the flat-average reference.
void draw_flat_triangles(const ShadedMesh& mesh, const std::vector<Color>& triangle_colors) {
  std::vector<float> positions, colors;
  positions.reserve(9 * mesh.triangle_count());
  colors.reserve(12 * mesh.triangle_count());
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    const Color& c = triangle_colors[t];
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = mesh.indices[3 * t + k];
      positions.insert(positions.end(), &mesh.positions[3 * v], &mesh.positions[3 * v + 3]);
      colors.insert(colors.end(), {c.r, c.g, c.b, c.a});
    }
  }
  if (positions.empty()) return;
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  glVertexPointer(3, GL_FLOAT, 0, positions.data());
  glColorPointer(4, GL_FLOAT, 0, colors.data());
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(positions.size() / 3));
  glDisableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
  check_gl("draw_flat_triangles");
}

}  // namespace

namespace {

// The lit scene drawn into the current framebuffer (mesa_render's frame).
void draw_lit_scene(const Scene& scene, PixelOffset offset) {
  const glm::mat4 view = begin_frame(scene, scene.image.background, offset);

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
    if (tracked) {
      glColorMaterial(GL_FRONT_AND_BACK, gl_color_material(o.color_material));
      // Without mesh colours the current colour is tracked: GL's default (1,1,1,1), as lightcast.
      glColor4f(1.0f, 1.0f, 1.0f, 1.0f);
      glEnable(GL_COLOR_MATERIAL);
    }
    // GL_FLAT takes the provoking (last) vertex's colour, which is flat_color "provoking".
    glShadeModel(o.shading.value_or(scene.shading) == Shading::flat ? GL_FLAT : GL_SMOOTH);
    load_object_state(o, view);

    draw_mesh(mesh);
  }
  glDisable(GL_COLOR_MATERIAL);
}

}  // namespace

Image mesa_render(const Scene& scene, PixelOffset offset) {
  check_scene(scene);
  make_context_current(scene.image.width, scene.image.height);
  draw_lit_scene(scene, offset);
  return read_back(scene.image.width, scene.image.height);
}

namespace {

// A framebuffer object of a GL_SRGB8_ALPHA8 colour and a 24-bit depth renderbuffer, bound for
// drawing and reading with GL_FRAMEBUFFER_SRGB enabled while it lives.
class SrgbTarget {
 public:
  SrgbTarget(int w, int h) : w_(w), h_(h) {
    make_context_current(w, h);
    glGenFramebuffers(1, &fbo_);
    glGenRenderbuffers(2, rb_);
    glBindRenderbuffer(GL_RENDERBUFFER, rb_[0]);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_SRGB8_ALPHA8, w, h);
    glBindRenderbuffer(GL_RENDERBUFFER, rb_[1]);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_[0]);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb_[1]);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      release();
      throw std::runtime_error("mesa: the GL_SRGB8_ALPHA8 framebuffer is incomplete");
    }
    GLint encoding = 0;
    glGetFramebufferAttachmentParameteriv(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0,
                                          GL_FRAMEBUFFER_ATTACHMENT_COLOR_ENCODING, &encoding);
    if (encoding != GL_SRGB) {
      release();
      throw std::runtime_error("mesa: the colour attachment is not sRGB-encoded");
    }
    glDrawBuffer(GL_COLOR_ATTACHMENT0);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glEnable(GL_FRAMEBUFFER_SRGB);  // the clear and every fragment encoded as they are written
    check_gl("SrgbTarget");
  }
  ~SrgbTarget() { release(); }
  SrgbTarget(const SrgbTarget&) = delete;
  SrgbTarget& operator=(const SrgbTarget&) = delete;

  // The stored bytes, rows from the top, read with GL_FRAMEBUFFER_SRGB off (no decoding).
  std::vector<uint8_t> read() {
    glDisable(GL_FRAMEBUFFER_SRGB);
    std::vector<uint8_t> gl(size_t(w_) * h_ * 4), out(gl.size());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w_, h_, GL_RGBA, GL_UNSIGNED_BYTE, gl.data());
    check_gl("SrgbTarget::read");
    const size_t row = size_t(w_) * 4;
    for (int y = 0; y < h_; ++y)
      std::copy_n(&gl[size_t(h_ - 1 - y) * row], row, &out[size_t(y) * row]);
    return out;
  }

 private:
  void release() {
    if (!fbo_) return;
    glDisable(GL_FRAMEBUFFER_SRGB);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteFramebuffers(1, &fbo_);
    glDeleteRenderbuffers(2, rb_);
    fbo_ = 0;
  }
  int w_, h_;
  GLuint fbo_ = 0, rb_[2] = {0, 0};
};

}  // namespace

std::vector<uint8_t> mesa_render_srgb(const Scene& scene, PixelOffset offset) {
  check_scene(scene);
  SrgbTarget target(scene.image.width, scene.image.height);
  draw_lit_scene(scene, offset);
  return target.read();
}

std::vector<uint8_t> mesa_srgb_fragments(const std::vector<Color>& colors) {
  const int n = int(colors.size());
  SrgbTarget target(n, 1);
  glViewport(0, 0, n, 1);
  glDisable(GL_LIGHTING);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_DITHER);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(0, n, 0, 1, -1, 1);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glPointSize(1.0f);
  glBegin(GL_POINTS);
  for (int i = 0; i < n; ++i) {
    glColor4f(colors[i].r, colors[i].g, colors[i].b, colors[i].a);
    glVertex2f(i + 0.5f, 0.5f);
  }
  glEnd();
  check_gl("mesa_srgb_fragments");
  return target.read();
}

std::vector<uint32_t> mesa_triangle_ids(const Scene& scene, PixelOffset offset) {
  check_frame(scene);
  make_context_current(scene.image.width, scene.image.height);
  const glm::mat4 view = begin_frame(scene, Color(0.0f, 0.0f, 0.0f, 0.0f), offset);
  glDisable(GL_LIGHTING);
  glDisable(GL_COLOR_MATERIAL);
  glShadeModel(GL_FLAT);

  uint32_t next_id = 1;
  for (const Object& o : scene.objects) {
    const ShadedMesh mesh = shade_geometry(o);
    const size_t triangles = mesh.triangle_count();
    if (next_id + triangles >= (1u << 24)) throw std::runtime_error("too many triangles for ids");
    // The id in 8-bit steps of R, G, B, which a float buffer stores exactly enough to decode by
    // rounding.
    std::vector<Color> id_colors;
    id_colors.reserve(triangles);
    for (size_t t = 0; t < triangles; ++t, ++next_id)
      id_colors.emplace_back((next_id & 0xFFu) / 255.0f, ((next_id >> 8) & 0xFFu) / 255.0f,
                             ((next_id >> 16) & 0xFFu) / 255.0f, 1.0f);
    load_object_state(o, view);
    draw_flat_triangles(mesh, id_colors);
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

Image mesa_flat_average(const Scene& scene, PixelOffset offset) {
  check_frame(scene);
  if (scene.lighting.model != LightingModel::opengl) refuse("the lecture lighting model");
  // GL's vertex colours first: mesa_vertex_colors draws in its own context.
  struct Faces {
    ShadedMesh mesh;
    std::vector<Color> front, back;  // per triangle: the mean of its vertices' colours
    std::vector<bool> facing_front;  // per triangle, in window space (only with two-sided lighting)
  };
  std::vector<Faces> faces;
  for (const Object& o : scene.objects) {
    Faces f;
    f.mesh = shade_geometry(o);
    const MesaColors c = mesa_vertex_colors(vertex_scene(scene, o, f.mesh));
    const auto mean = [&](const std::vector<Color>& colors, size_t t) {
      const uint32_t* v = &f.mesh.indices[3 * t];
      return (colors[v[0]] + colors[v[1]] + colors[v[2]]) / 3.0f;
    };
    for (size_t t = 0; t < f.mesh.triangle_count(); ++t) {
      f.front.push_back(mean(c.front, t));
      if (scene.lighting.two_side) f.back.push_back(mean(c.back, t));
    }
    faces.push_back(std::move(f));
  }

  make_context_current(scene.image.width, scene.image.height);
  const glm::mat4 view = begin_frame(scene, scene.image.background, offset);
  glDisable(GL_LIGHTING);
  glDisable(GL_COLOR_MATERIAL);
  glShadeModel(GL_FLAT);
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const Object& o = scene.objects[i];
    load_object_state(o, view);
    if (!scene.lighting.two_side) {
      draw_flat_triangles(faces[i].mesh, faces[i].front);
      continue;
    }
    // Two-sided: GL picks the back colour where the triangle faces away in window space. Drawn
    // twice, front faces with the front colours and back faces with the back colours, each pass
    // culling the other side (and nothing the object culls itself).
    for (const bool front : {true, false}) {
      if ((o.cull == Cull::back && !front) || (o.cull == Cull::front && front)) continue;
      glCullFace(front ? GL_BACK : GL_FRONT);
      glEnable(GL_CULL_FACE);
      draw_flat_triangles(faces[i].mesh, front ? faces[i].front : faces[i].back);
    }
  }
  return read_back(scene.image.width, scene.image.height);
}

}  // namespace lightcast::mesa
