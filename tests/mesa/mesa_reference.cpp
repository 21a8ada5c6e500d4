#include "tests/mesa/mesa_reference.h"

// glClampColor is GL 3.0: declared by glext.h (included by gl.h) only with the prototypes macro.
#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>

#include <algorithm>
#include <cmath>
#include <glm/gtc/type_ptr.hpp>
#include <stdexcept>
#include <string>

#include "core/camera.h"
#include "tests/mesa/gl_state.h"

namespace lightcast::mesa {
namespace {

// The colour buffer only matters for mesa_framebuffer_colors (one pixel per vertex); feedback
// never rasterises. Float, so that framebuffer colours are not quantised to 8 bits.
constexpr int kBufferWidth = 128;
constexpr int kBufferHeight = 128;
// Feedback reports window coordinates; a large viewport keeps the vertex and its two helper
// vertices many "pixels" apart, which is how a feedback vertex is matched to its input.
constexpr double kFeedbackViewport = 4096.0;
// GL_3D_COLOR in RGBA mode: x, y, z, r, g, b, a.
constexpr int kFeedbackVertexFloats = 7;

// The colour buffer of the shared context (gl_state.h) at this size, float.
void make_current() {
  make_context_current(kBufferWidth, kBufferHeight, GL_FLOAT);
}

const float* pixel(int x, int y) {
  // Row 0 is the bottom row, as in window coordinates.
  return static_cast<const float*>(context_buffer()) +
         (static_cast<size_t>(y) * kBufferWidth + x) * 4;
}

// `full`: the scene as given. `specular_only`: the same lights and specular material with every
// other term zero and GL_SINGLE_COLOR, so that the primary colour IS the secondary colour of
// the full pass (feedback does not report the secondary colour itself).
enum class Pass { full, specular_only };

void load_material(GLenum face, const Material& m, Pass pass) {
  const glm::vec4 zero(0.0f);
  const bool full = pass == Pass::full;
  glMaterialfv(face, GL_AMBIENT, glm::value_ptr(full ? m.ambient : zero));
  glMaterialfv(face, GL_DIFFUSE, glm::value_ptr(full ? m.diffuse : zero));
  glMaterialfv(face, GL_EMISSION, glm::value_ptr(full ? m.emission : zero));
  glMaterialfv(face, GL_SPECULAR, glm::value_ptr(m.specular));
  glMaterialf(face, GL_SHININESS, m.shininess);
}

// Everything that affects lighting, set explicitly each time: the context is shared by calls.
void load_state(const MesaScene& s, Pass pass) {
  if (s.model.model != LightingModel::opengl)
    throw std::runtime_error("Mesa reference: only the opengl lighting model exists in GL");
  GLint max = 0;
  glGetIntegerv(GL_MAX_LIGHTS, &max);
  if (static_cast<int>(s.lights.size()) > max)
    throw std::runtime_error("Mesa reference: more lights than GL_MAX_LIGHTS");

  glEnable(GL_LIGHTING);
  glEnable(GL_NORMALIZE);
  glDisable(GL_RESCALE_NORMAL);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glShadeModel(GL_SMOOTH);
  glFrontFace(GL_CCW);
  glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);

  const bool full = pass == Pass::full;
  const glm::vec4 no_ambient(0.0f, 0.0f, 0.0f, 1.0f);
  // The specular-only pass: no global ambient, and the specular terms in the primary colour.
  LightModel model = s.model;
  if (!full) {
    model.ambient = no_ambient;
    model.separate_specular = false;
  }
  load_lights(model, s.lights, s.view);

  // Materials before glColorMaterial: enabling GL_COLOR_MATERIAL overwrites the tracked property.
  glDisable(GL_COLOR_MATERIAL);
  load_material(GL_FRONT, s.front, pass);
  load_material(GL_BACK, s.back, pass);
  // In the specular-only pass a tracked ambient/diffuse/emission must stay zero: no tracking.
  const bool track = s.color_material != ColorMaterial::none &&
                     (full || s.color_material == ColorMaterial::specular);
  if (track) {
    glColorMaterial(GL_FRONT_AND_BACK, gl_color_material(s.color_material));
    glEnable(GL_COLOR_MATERIAL);
  }

  glLoadMatrixf(glm::value_ptr(s.view));
  glMultMatrixf(glm::value_ptr(s.model_matrix));
  check_gl("load_state");
}

void check_input(const MesaScene& s) {
  if (s.normals.size() != s.positions.size())
    throw std::runtime_error("Mesa reference: one normal per position");
  if (s.color_material != ColorMaterial::none && s.colors.size() != s.positions.size())
    throw std::runtime_error("Mesa reference: one colour per position with color_material");
}

// Each vertex V is drawn as a triangle (V, H1, H2) whose helpers sit at V + (d,0,0) and
// V + (0,d,0) in eye space, so under an orthographic projection it is counter-clockwise (front
// facing) in window space, and (V, H2, H1) is back facing. Only V's colour is read; the helpers'
// lighting is irrelevant. (A GL_POINTS point always takes the front colour.)
struct Layout {
  glm::dmat4 eye_to_object;
  std::vector<glm::dvec3> eye;                      // V in eye space
  double d = 0.0;                                   // helper offset
  double l = 0, r = 0, b = 0, t = 0, n = 0, f = 0;  // glOrtho box holding every vertex

  glm::dvec2 window(const glm::dvec3& e) const {
    return {(e.x - l) / (r - l) * kFeedbackViewport, (e.y - b) / (t - b) * kFeedbackViewport};
  }
};

Layout make_layout(const MesaScene& s) {
  Layout lay;
  const glm::dmat4 mv = glm::dmat4(s.view) * glm::dmat4(s.model_matrix);
  lay.eye_to_object = glm::inverse(mv);
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const glm::vec3& p : s.positions) {
    const glm::dvec3 e = glm::dvec3(mv * glm::dvec4(glm::dvec3(p), 1.0));
    lay.eye.push_back(e);
    lo = glm::min(lo, e);
    hi = glm::max(hi, e);
  }
  const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, 1e-2});
  lay.d = 0.02 * extent;
  // Margin on every side: helpers stick out by d in x and y; nothing may touch a clip plane,
  // or clipping would make new vertices.
  const double m = 0.1 * extent + lay.d;
  lay.l = lo.x - m, lay.r = hi.x + m, lay.b = lo.y - m, lay.t = hi.y + m;
  lay.n = -hi.z - m, lay.f = -lo.z + m;  // eye z in [-f, -n]
  return lay;
}

void emit(const MesaScene& s, size_t i, const glm::vec3& object_position) {
  if (s.color_material != ColorMaterial::none) glColor4fv(glm::value_ptr(s.colors[i]));
  glNormal3fv(glm::value_ptr(s.normals[i]));
  glVertex3fv(glm::value_ptr(object_position));
}

struct FeedbackColors {
  std::vector<Color> front, back;
};

FeedbackColors feedback_pass(const MesaScene& s, const Layout& lay, Pass pass) {
  load_state(s, pass);
  glViewport(0, 0, static_cast<GLsizei>(kFeedbackViewport),
             static_cast<GLsizei>(kFeedbackViewport));
  glDepthRange(0.0, 1.0);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(lay.l, lay.r, lay.b, lay.t, lay.n, lay.f);
  glMatrixMode(GL_MODELVIEW);

  const size_t count = s.positions.size();
  const int faces = s.model.two_side ? 2 : 1;
  const size_t triangles = count * faces;
  std::vector<GLfloat> buffer(triangles * (2 + 3 * kFeedbackVertexFloats) + 16);
  glFeedbackBuffer(static_cast<GLsizei>(buffer.size()), GL_3D_COLOR, buffer.data());
  glRenderMode(GL_FEEDBACK);
  glBegin(GL_TRIANGLES);
  for (size_t i = 0; i < count; ++i) {
    const glm::dvec3 e = lay.eye[i];
    const glm::vec3 h1(lay.eye_to_object * glm::dvec4(e + glm::dvec3(lay.d, 0, 0), 1.0));
    const glm::vec3 h2(lay.eye_to_object * glm::dvec4(e + glm::dvec3(0, lay.d, 0), 1.0));
    emit(s, i, s.positions[i]);
    emit(s, i, h1);
    emit(s, i, h2);
    if (faces == 2) {
      emit(s, i, s.positions[i]);
      emit(s, i, h2);
      emit(s, i, h1);
    }
  }
  glEnd();
  const GLint used = glRenderMode(GL_RENDER);
  check_gl("feedback");
  if (used < 0) throw std::runtime_error("Mesa reference: feedback buffer overflow");

  // Parse: one GL_POLYGON_TOKEN, count 3, three vertices per triangle, in drawing order.
  FeedbackColors out;
  out.front.resize(count);
  if (faces == 2) out.back.resize(count);
  size_t at = 0;
  for (size_t tri = 0; tri < triangles; ++tri) {
    const size_t i = tri / faces;
    if (at + 2 > static_cast<size_t>(used) || static_cast<GLenum>(buffer[at]) != GL_POLYGON_TOKEN ||
        buffer[at + 1] != 3.0f)
      throw std::runtime_error("Mesa reference: unexpected feedback for triangle " +
                               std::to_string(tri));
    at += 2;
    // Find V among the three by its window position, not by trusting the order.
    const glm::dvec2 want = lay.window(lay.eye[i]);
    double best = 1e300;
    Color color(0.0f);
    for (int k = 0; k < 3; ++k, at += kFeedbackVertexFloats) {
      const double dist = glm::length(glm::dvec2(buffer[at], buffer[at + 1]) - want);
      if (dist < best) {
        best = dist;
        color = Color(buffer[at + 3], buffer[at + 4], buffer[at + 5], buffer[at + 6]);
      }
    }
    if (best > 0.5)
      throw std::runtime_error("Mesa reference: feedback vertex not where it was drawn");
    (tri % faces == 0 ? out.front : out.back)[i] = color;
  }
  if (at != static_cast<size_t>(used))
    throw std::runtime_error("Mesa reference: more feedback than triangles drawn");
  return out;
}

Color color_sum(const Color& primary, const Color& secondary) {
  return Color(glm::clamp(glm::vec3(primary) + glm::vec3(secondary), 0.0f, 1.0f), primary.w);
}

}  // namespace

MesaScene vertex_scene(const Scene& scene, const Object& object, const ShadedMesh& mesh) {
  MesaScene m;
  m.model = scene.lighting;
  m.lights = scene.lights;
  m.view = view_matrix(scene.camera);
  m.model_matrix = object.model;
  m.front = object.material;
  m.back = object.back_material;
  m.color_material = object.color_material;
  const bool colors = mesh.colors.size() == 4 * mesh.vertex_count();
  for (size_t i = 0; i < mesh.vertex_count(); ++i) {
    m.positions.emplace_back(mesh.positions[3 * i], mesh.positions[3 * i + 1],
                             mesh.positions[3 * i + 2]);
    m.normals.emplace_back(mesh.normals[3 * i], mesh.normals[3 * i + 1], mesh.normals[3 * i + 2]);
    m.colors.push_back(colors ? Color(mesh.colors[4 * i], mesh.colors[4 * i + 1],
                                      mesh.colors[4 * i + 2], mesh.colors[4 * i + 3])
                              : Color(1.0f));
  }
  return m;
}

int max_lights() {
  make_current();
  GLint max = 0;
  glGetIntegerv(GL_MAX_LIGHTS, &max);
  return max;
}

const char* gl_version() {
  make_current();
  return reinterpret_cast<const char*>(glGetString(GL_VERSION));
}

const char* gl_renderer() {
  make_current();
  return reinterpret_cast<const char*>(glGetString(GL_RENDERER));
}

MesaColors mesa_vertex_colors(const MesaScene& s) {
  check_input(s);
  make_current();
  MesaColors out;
  if (s.positions.empty()) return out;
  const Layout lay = make_layout(s);
  FeedbackColors primary = feedback_pass(s, lay, Pass::full);
  FeedbackColors secondary;
  if (s.model.separate_specular) {
    secondary = feedback_pass(s, lay, Pass::specular_only);
  } else {
    secondary.front.assign(primary.front.size(), Color(0.0f));
    secondary.back.assign(primary.back.size(), Color(0.0f));
  }
  for (size_t i = 0; i < primary.front.size(); ++i)
    out.front.push_back(color_sum(primary.front[i], secondary.front[i]));
  for (size_t i = 0; i < primary.back.size(); ++i)
    out.back.push_back(color_sum(primary.back[i], secondary.back[i]));
  out.front_primary = std::move(primary.front);
  out.back_primary = std::move(primary.back);
  out.front_secondary = std::move(secondary.front);
  out.back_secondary = std::move(secondary.back);
  return out;
}

std::vector<Color> mesa_framebuffer_colors(const MesaScene& s) {
  check_input(s);
  make_current();
  const size_t count = s.positions.size();
  if (count > static_cast<size_t>(kBufferWidth) * kBufferHeight)
    throw std::runtime_error("Mesa reference: more vertices than framebuffer pixels");
  load_state(s, Pass::full);
  // Asks for clamped fragment colours in the float framebuffer (the GL_FIXED_ONLY default leaves
  // them unclamped). Measured: Mesa 22.3's llvmpipe through OSMesa ignores it and writes
  // primary + secondary unclamped anyway; see mesa_reference.h.
  glClampColor(GL_CLAMP_FRAGMENT_COLOR, GL_TRUE);
  glViewport(0, 0, kBufferWidth, kBufferHeight);
  glPointSize(1.0f);
  glDisable(GL_POINT_SMOOTH);
  // A colour no vertex produces, to catch a point that was not drawn.
  const Color sentinel(0.3141f, 0.2718f, 0.1414f, 0.1732f);
  glClearColor(sentinel.x, sentinel.y, sentinel.z, sentinel.w);
  glClear(GL_COLOR_BUFFER_BIT);
  for (size_t i = 0; i < count; ++i) {
    const int px = static_cast<int>(i % kBufferWidth), py = static_cast<int>(i / kBufferWidth);
    // clip = (x, y, 0, 1) whatever the eye position: the point lands on pixel (px, py).
    glm::mat4 projection(0.0f);
    projection[3] = glm::vec4((px + 0.5f) / kBufferWidth * 2.0f - 1.0f,
                              (py + 0.5f) / kBufferHeight * 2.0f - 1.0f, 0.0f, 1.0f);
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixf(glm::value_ptr(projection));
    glMatrixMode(GL_MODELVIEW);
    glBegin(GL_POINTS);
    emit(s, i, s.positions[i]);
    glEnd();
  }
  glFinish();
  glClampColor(GL_CLAMP_FRAGMENT_COLOR, GL_FIXED_ONLY);
  check_gl("framebuffer");
  std::vector<Color> out;
  for (size_t i = 0; i < count; ++i) {
    const float* p = pixel(static_cast<int>(i % kBufferWidth), static_cast<int>(i / kBufferWidth));
    const Color c(p[0], p[1], p[2], p[3]);
    if (c == sentinel) throw std::runtime_error("Mesa reference: point not drawn");
    out.push_back(c);
  }
  return out;
}

}  // namespace lightcast::mesa
