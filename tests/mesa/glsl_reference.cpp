#define GL_GLEXT_PROTOTYPES  // libOSMesa exports the GL 2.0 entry points itself
#include "tests/mesa/glsl_reference.h"

#include <GL/gl.h>
#include <GL/glext.h>

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/shade_geometry.h"

namespace lightcast::mesa {
namespace {

// The equation, shared by the vertex stage (Gouraud, flat) and the fragment stage (Phong).
constexpr const char* kLighting = R"glsl(
uniform int u_lights;
uniform bool u_local_viewer;
uniform bool u_two_side;
uniform bool u_separate_specular;
uniform bool u_lecture;
// 0 none, 1 ambient, 2 diffuse, 3 ambient and diffuse, 4 specular, 5 emission.
uniform int u_color_material;

struct Mat {
  vec4 emission, ambient, diffuse, specular;
  float shininess;
};

// The front or back material, with glColorMaterial's tracked fields replaced by `color`.
Mat material(bool back, vec4 color) {
  Mat m;
  if (back) {
    m.emission = gl_BackMaterial.emission;
    m.ambient = gl_BackMaterial.ambient;
    m.diffuse = gl_BackMaterial.diffuse;
    m.specular = gl_BackMaterial.specular;
    m.shininess = gl_BackMaterial.shininess;
  } else {
    m.emission = gl_FrontMaterial.emission;
    m.ambient = gl_FrontMaterial.ambient;
    m.diffuse = gl_FrontMaterial.diffuse;
    m.specular = gl_FrontMaterial.specular;
    m.shininess = gl_FrontMaterial.shininess;
  }
  if (u_color_material == 1 || u_color_material == 3) m.ambient = color;
  if (u_color_material == 2 || u_color_material == 3) m.diffuse = color;
  if (u_color_material == 4) m.specular = color;
  if (u_color_material == 5) m.emission = color;
  return m;
}

// x^e with x^0 = 1 (GLSL leaves pow(0, 0) undefined).
float power(float x, float e) { return e == 0.0 ? 1.0 : pow(x, e); }

// OpenGL 2.1, section 2.14.1, at eye-space point p with unit normal n (or zero):
//   c = e_m + a_m * a_cs + sum_i att_i spot_i [a_m * a_cli + (n.VP_pli)+ d_m * d_cli
//                                               + f_i (n.h_i)+^s_rm s_m * s_cli]
// The primary colour and the secondary one (the specular terms under separate specular, else
// part of the primary), each clamped to [0, 1] as GL clamps vertex colours. The lecture model
// (API.md): the light's ambient not attenuated (nor spotted), the reflection vector
// r = 2 (n.l) n - l in place of the half vector.
void light(Mat m, vec3 p, vec3 n, out vec4 primary, out vec3 secondary) {
  vec3 to_eye = u_local_viewer ? normalize(-p) : vec3(0.0, 0.0, 1.0);
  vec3 c = m.emission.rgb + m.ambient.rgb * gl_LightModel.ambient.rgb;
  vec3 s = vec3(0.0);
  for (int i = 0; i < u_lights; ++i) {
    vec4 position = gl_LightSource[i].position;  // eye space: glLight applied the ModelView
    vec3 l;
    float att = 1.0;
    if (position.w != 0.0) {
      vec3 d = position.xyz / position.w - p;
      float dist = length(d);
      l = dist > 0.0 ? d / dist : vec3(0.0);
      att = 1.0 / (gl_LightSource[i].constantAttenuation +
                   gl_LightSource[i].linearAttenuation * dist +
                   gl_LightSource[i].quadraticAttenuation * dist * dist);
    } else {
      l = normalize(position.xyz);
    }
    float spot = 1.0;
    if (gl_LightSource[i].spotCutoff != 180.0) {
      float cos_angle = dot(-l, normalize(gl_LightSource[i].spotDirection));
      spot = cos_angle >= gl_LightSource[i].spotCosCutoff
                 ? power(max(cos_angle, 0.0), gl_LightSource[i].spotExponent)
                 : 0.0;
    }
    float n_dot_l = dot(n, l);
    float highlight = 0.0;
    if (n_dot_l > 0.0) {  // f_i
      float base = u_lecture ? max(dot(2.0 * n_dot_l * n - l, to_eye), 0.0)
                             : max(dot(n, normalize(l + to_eye)), 0.0);
      highlight = power(base, m.shininess);
    }
    float k = att * spot;
    c += (u_lecture ? 1.0 : k) * m.ambient.rgb * gl_LightSource[i].ambient.rgb;
    c += k * max(n_dot_l, 0.0) * m.diffuse.rgb * gl_LightSource[i].diffuse.rgb;
    s += k * highlight * m.specular.rgb * gl_LightSource[i].specular.rgb;
  }
  float alpha = clamp(m.diffuse.a, 0.0, 1.0);
  if (u_separate_specular) {
    primary = vec4(clamp(c, 0.0, 1.0), alpha);
    secondary = clamp(s, 0.0, 1.0);
  } else {
    primary = vec4(clamp(c + s, 0.0, 1.0), alpha);
    secondary = vec3(0.0);
  }
}

// 1 where two correct float implementations may disagree by far more than a rounding (the
// margins of random_scene.h): n.L near 0 (the highlight switches on with f_i), on a spot cone's
// boundary, at the eye or at a light, a half vector near zero. For the probe image.
uniform bool u_probe;
float singular_at(vec3 p, vec3 n) {
  if (u_local_viewer && length(p) < 1e-3) return 1.0;
  vec3 to_eye = u_local_viewer ? normalize(-p) : vec3(0.0, 0.0, 1.0);
  for (int i = 0; i < u_lights; ++i) {
    vec4 position = gl_LightSource[i].position;
    vec3 l;
    if (position.w != 0.0) {
      vec3 d = position.xyz / position.w - p;
      if (length(d) < 1e-3) return 1.0;
      l = normalize(d);
    } else {
      l = normalize(position.xyz);
    }
    if (abs(dot(n, l)) < 1e-3) return 1.0;
    if (length(l + to_eye) < 0.01) return 1.0;
    if (gl_LightSource[i].spotCutoff != 180.0 &&
        abs(dot(-l, normalize(gl_LightSource[i].spotDirection)) -
            gl_LightSource[i].spotCosCutoff) < 1e-3)
      return 1.0;
  }
  return 0.0;
}

)glsl";

// The vertex stage's inputs in eye space.
constexpr const char* kEyeSpace = R"glsl(
vec3 eye_position() {
  vec4 v = gl_ModelViewMatrix * gl_Vertex;
  return v.xyz / v.w;
}

// GL_NORMALIZE: the normal by the inverse transpose of the ModelView's 3x3, made unit.
vec3 eye_normal() {
  vec3 n = gl_NormalMatrix * gl_Normal;
  float len = length(n);
  return len > 0.0 ? n / len : vec3(0.0);
}
)glsl";

// Per-vertex lighting (Gouraud; flat with `flat`).
constexpr const char* kVertexLitVertex = R"glsl(
INTERP out vec4 v_front_primary;
INTERP out vec3 v_front_secondary;
INTERP out vec4 v_back_primary;
INTERP out vec3 v_back_secondary;
INTERP out float v_singular;  // > 0 inside a triangle with a singular vertex
void main() {
  gl_Position = ftransform();
  vec3 p = eye_position();
  vec3 n = eye_normal();
  v_singular = singular_at(p, n);
  light(material(false, gl_Color), p, n, v_front_primary, v_front_secondary);
  if (u_two_side) {
    light(material(true, gl_Color), p, -n, v_back_primary, v_back_secondary);
  } else {
    v_back_primary = v_front_primary;
    v_back_secondary = v_front_secondary;
  }
}
)glsl";

constexpr const char* kVertexLitFragment = R"glsl(
INTERP in vec4 v_front_primary;
INTERP in vec3 v_front_secondary;
INTERP in vec4 v_back_primary;
INTERP in vec3 v_back_secondary;
INTERP in float v_singular;
void main() {
  if (u_probe) {
    gl_FragColor = vec4(v_singular > 0.0 ? 1.0 : 0.0, 0.0, 0.0, 1.0);
    return;
  }
  bool back = u_two_side && !gl_FrontFacing;
  vec4 primary = back ? v_back_primary : v_front_primary;
  vec3 secondary = back ? v_back_secondary : v_front_secondary;
  gl_FragColor = vec4(clamp(primary.rgb + secondary, 0.0, 1.0), primary.a);
}
)glsl";

// Per-fragment lighting (Phong).
constexpr const char* kPhongVertex = R"glsl(
INTERP out vec3 v_position;
INTERP out vec3 v_normal;
INTERP out vec4 v_color;
void main() {
  gl_Position = ftransform();
  v_position = eye_position();
  v_normal = eye_normal();
  v_color = gl_Color;
}
)glsl";

constexpr const char* kPhongFragment = R"glsl(
INTERP in vec3 v_position;
INTERP in vec3 v_normal;
INTERP in vec4 v_color;
void main() {
  float len = length(v_normal);
  vec3 n = len > 0.0 ? v_normal / len : vec3(0.0);
  bool back = u_two_side && !gl_FrontFacing;
  if (back) n = -n;
  if (u_probe) {
    gl_FragColor = vec4(singular_at(v_position, n), 0.0, 0.0, 1.0);
    return;
  }
  vec4 primary;
  vec3 secondary;
  light(material(back, v_color), v_position, n, primary, secondary);
  gl_FragColor = vec4(clamp(primary.rgb + secondary, 0.0, 1.0), primary.a);
}
)glsl";

GLuint compile(GLenum stage, const std::string& source) {
  const GLuint shader = glCreateShader(stage);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("GLSL compile failed: ") + log);
  }
  return shader;
}

enum class Variant { gouraud, flat, phong };

// The program of one shading variant and qualifier, compiled once per process.
GLuint program(Variant variant, const char* qualifier) {
  static std::map<std::pair<Variant, std::string>, GLuint> programs;
  const auto key = std::make_pair(variant, std::string(qualifier));
  if (auto it = programs.find(key); it != programs.end()) return it->second;
  const std::string header =
      std::string("#version 130\n#define INTERP ") + qualifier + "\n" + kLighting;
  const bool phong = variant == Variant::phong;
  const GLuint vs =
      compile(GL_VERTEX_SHADER, header + kEyeSpace + (phong ? kPhongVertex : kVertexLitVertex));
  const GLuint fs =
      compile(GL_FRAGMENT_SHADER, header + (phong ? kPhongFragment : kVertexLitFragment));
  const GLuint p = glCreateProgram();
  glAttachShader(p, vs);
  glAttachShader(p, fs);
  glLinkProgram(p);
  GLint ok = GL_FALSE;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("GLSL link failed: ") + log);
  }
  programs.emplace(key, p);
  return p;
}

int color_material_code(ColorMaterial mode) {
  switch (mode) {
    case ColorMaterial::none:
      return 0;
    case ColorMaterial::ambient:
      return 1;
    case ColorMaterial::diffuse:
      return 2;
    case ColorMaterial::ambient_and_diffuse:
      return 3;
    case ColorMaterial::specular:
      return 4;
    case ColorMaterial::emission:
      return 5;
  }
  return 0;
}

void refuse(const std::string& what) {
  throw std::invalid_argument("glsl_render: " + what + " is not drawn by this reference");
}

// Where Mesa clips a triangle, its noperspective values are wrong: every vertex of a screen
// object must be strictly inside the view volume.
void check_inside_view_volume(const Object& o, const ShadedMesh& mesh, const glm::mat4& clip) {
  const glm::mat4 m = clip * o.model;
  for (size_t i = 0; i < mesh.vertex_count(); ++i) {
    const glm::vec4 c = m * glm::vec4(mesh.positions[3 * i], mesh.positions[3 * i + 1],
                                      mesh.positions[3 * i + 2], 1.0f);
    if (!(c.w > 0.0f && std::abs(c.x) < c.w && std::abs(c.y) < c.w && std::abs(c.z) < c.w))
      throw std::invalid_argument("glsl_render: object \"" + o.name + "\" vertex " +
                                  std::to_string(i) +
                                  " is outside the view volume (screen interpolation)");
  }
}

Image draw(const Scene& scene, PixelOffset offset, bool probe) {
  if (scene.image.samples != 1) refuse("samples > 1");
  if (scene.image.region) refuse("an image region");
  if (scene.image.width <= 0 || scene.image.height <= 0) refuse("an empty image");
  for (const Object& o : scene.objects)
    if (o.shading.value_or(scene.shading) == Shading::flat && o.flat_color != FlatColor::provoking)
      refuse("flat_color average");

  make_context_current(scene.image.width, scene.image.height);
  const glm::mat4 view = begin_frame(scene, probe ? Color(0.0f) : scene.image.background, offset);
  const glm::mat4 clip =
      projection_matrix(scene.camera, static_cast<float>(scene.image.width) / scene.image.height) *
      view;
  glDisable(GL_LIGHTING);  // the shaders light; the state they read is set all the same
  glDisable(GL_COLOR_MATERIAL);
  glShadeModel(GL_SMOOTH);  // GL_FLAT would make gl_Color flat: the qualifiers say it here
  load_lights(scene, view);

  for (const Object& o : scene.objects) {
    const ShadedMesh mesh = shade_geometry(o);
    if (mesh.indices.empty()) continue;
    const Shading shading = o.shading.value_or(scene.shading);
    const bool screen = o.interpolation.value_or(scene.interpolation) == Interpolation::screen;
    if (screen && shading != Shading::flat) check_inside_view_volume(o, mesh, clip);
    const Variant variant = shading == Shading::phong  ? Variant::phong
                            : shading == Shading::flat ? Variant::flat
                                                       : Variant::gouraud;
    const GLuint p = program(variant, variant == Variant::flat ? "flat"
                                      : screen                 ? "noperspective"
                                                               : "smooth");
    glUseProgram(p);
    glUniform1i(glGetUniformLocation(p, "u_probe"), probe);
    glUniform1i(glGetUniformLocation(p, "u_lights"), static_cast<GLint>(scene.lights.size()));
    glUniform1i(glGetUniformLocation(p, "u_local_viewer"), scene.lighting.local_viewer);
    glUniform1i(glGetUniformLocation(p, "u_two_side"), scene.lighting.two_side);
    glUniform1i(glGetUniformLocation(p, "u_separate_specular"), scene.lighting.separate_specular);
    glUniform1i(glGetUniformLocation(p, "u_lecture"),
                scene.lighting.model == LightingModel::lecture);
    glUniform1i(glGetUniformLocation(p, "u_color_material"), color_material_code(o.color_material));
    load_material(GL_FRONT, o.material);
    load_material(GL_BACK, o.back_material);
    // Without mesh colours the current colour is tracked: GL's default (1,1,1,1), as lightcast.
    glColor4f(1.0f, 1.0f, 1.0f, 1.0f);
    load_object_state(o, view);

    draw_mesh(mesh);
  }
  glUseProgram(0);
  return read_back(scene.image.width, scene.image.height);
}

}  // namespace

const char* glsl_version() {
  make_context_current(1, 1);
  return reinterpret_cast<const char*>(glGetString(GL_SHADING_LANGUAGE_VERSION));
}

Image glsl_render(const Scene& scene, PixelOffset offset) {
  return draw(scene, offset, false);
}

std::vector<bool> glsl_singular_pixels(const Scene& scene, PixelOffset offset) {
  const Image probe = draw(scene, offset, true);
  std::vector<bool> out(static_cast<size_t>(probe.width) * probe.height);
  for (size_t i = 0; i < out.size(); ++i) out[i] = probe.rgba[4 * i] > 0.5f;
  return out;
}

}  // namespace lightcast::mesa
