#include "tests/mesa/image_scenes.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "core/camera.h"
#include "core/shade_geometry.h"

namespace lightcast::mesa {

Scene base_scene() {
  Scene s;
  s.image.width = kWidth;
  s.image.height = kHeight;
  s.image.background = Color(0.15f, 0.1f, 0.2f, 1.0f);
  return s;
}

Material material(Color ambient, Color diffuse, Color specular, float shininess, Color emission) {
  Material m;
  m.ambient = ambient, m.diffuse = diffuse, m.specular = specular, m.emission = emission;
  m.shininess = shininess;
  return m;
}

Object primitive_object(const char* name, Primitive p, const glm::mat4& model, const Material& m) {
  Object o;
  o.name = name;
  o.geometry = std::move(p);
  o.model = model;
  o.material = o.back_material = m;
  return o;
}

// A close perspective camera on a squashed sphere, a torus and a coarse plane receding from the
// camera (its large triangles span a wide range of depths: affine interpolation would show), lit
// by a directional light, an attenuated point light, a spot light and an eye-space headlight.
Scene lit_objects_scene() {
  Scene s = base_scene();
  s.camera.position = {0.5f, 1.6f, 3.6f};
  s.camera.target = {0.0f, -0.2f, 0.0f};
  s.camera.fov_y = 60.0f;
  s.lighting.local_viewer = true;
  s.lighting.ambient = {0.1f, 0.1f, 0.12f, 1};

  Light sun;
  sun.position = {0.3f, 1.0f, 0.6f, 0};
  sun.diffuse = {0.6f, 0.55f, 0.5f, 1};
  sun.specular = {0.5f, 0.5f, 0.5f, 1};
  Light lamp;
  lamp.position = {-1.2f, 0.4f, 1.0f, 1};
  lamp.diffuse = {0.3f, 0.5f, 0.9f, 1};
  lamp.specular = {0.6f, 0.6f, 0.8f, 1};
  lamp.ambient = {0.05f, 0.05f, 0.05f, 1};
  lamp.attenuation = {0.6f, 0.3f, 0.1f};
  Light spot;
  spot.position = {1.5f, 1.5f, 0.5f, 1};
  spot.spot_direction = {-1.2f, -1.6f, -0.4f};
  spot.spot_cutoff = 35.0f;
  spot.spot_exponent = 8.0f;
  spot.diffuse = {0.9f, 0.6f, 0.2f, 1};
  spot.specular = {0.8f, 0.8f, 0.8f, 1};
  Light head;
  head.space = LightSpace::eye;
  head.position = {0, 0, 1, 0};
  head.diffuse = {0.15f, 0.15f, 0.15f, 1};
  head.specular = {0.2f, 0.2f, 0.2f, 1};
  s.lights = {sun, lamp, spot, head};

  glm::mat4 m = glm::translate(glm::mat4(1.0f), {-0.55f, 0.1f, 0.2f});
  m = glm::rotate(m, glm::radians(35.0f), glm::vec3(1, 0.5f, 0.2f));
  m = glm::scale(m, {0.9f, 0.5f, 0.7f});
  s.objects.push_back(primitive_object(
      "squashed sphere", Sphere{1.0f, 20, 10}, m,
      material({0.3f, 0.2f, 0.2f, 1}, {0.8f, 0.4f, 0.3f, 1}, {0.7f, 0.7f, 0.6f, 1}, 24.0f)));

  m = glm::translate(glm::mat4(1.0f), {0.8f, 0.0f, -0.3f});
  m = glm::rotate(m, glm::radians(-60.0f), glm::vec3(1, 0.2f, 0));
  m = glm::scale(m, {0.7f, 0.9f, 0.8f});
  s.objects.push_back(primitive_object(
      "torus", Torus{1.0f, 0.4f, 20, 10}, m,
      material({0.1f, 0.3f, 0.2f, 1}, {0.3f, 0.8f, 0.5f, 1}, {0.5f, 0.5f, 0.5f, 1}, 60.0f)));

  m = glm::translate(glm::mat4(1.0f), {0.0f, -0.9f, -1.0f});
  m = glm::rotate(m, glm::radians(-90.0f), glm::vec3(1, 0, 0));
  s.objects.push_back(primitive_object(
      "floor", Plane{{5.0f, 6.0f}, {2, 2}}, m,
      material({0.2f, 0.2f, 0.2f, 1}, {0.7f, 0.7f, 0.75f, 0.8f}, {0.4f, 0.4f, 0.4f, 1}, 10.0f)));
  return s;
}

// An open tube tipped towards the camera, so that its inside (back faces) shows through the open
// end next to its outside, and a height field seen at a grazing angle from below its rim, with a
// back material unlike the front one.
Scene open_surfaces_scene(bool two_side) {
  Scene s = base_scene();
  s.camera.position = {0.0f, 0.6f, 4.2f};
  s.camera.target = {0.0f, 0.0f, 0.0f};
  s.camera.fov_y = 50.0f;
  s.lighting.two_side = two_side;
  s.lighting.separate_specular = true;
  Light key;
  key.position = {0.5f, 1.0f, 1.0f, 0};
  key.diffuse = {0.8f, 0.8f, 0.75f, 1};
  key.specular = {0.7f, 0.7f, 0.7f, 1};
  Light fill;
  fill.position = {-1.0f, -0.5f, 1.5f, 1};
  fill.diffuse = {0.3f, 0.35f, 0.5f, 1};
  fill.specular = {0.4f, 0.4f, 0.5f, 1};
  fill.attenuation = {1.0f, 0.1f, 0.05f};
  Light inside;  // behind and above the surfaces: lights the back faces
  inside.position = {0.2f, 2.0f, -2.0f, 1};
  inside.diffuse = {0.6f, 0.3f, 0.3f, 1};
  inside.specular = {0.5f, 0.5f, 0.5f, 1};
  s.lights = {key, fill, inside};

  const Material outside =
      material({0.3f, 0.2f, 0.1f, 1}, {0.9f, 0.6f, 0.2f, 1}, {0.6f, 0.6f, 0.6f, 1}, 30.0f);
  const Material back = material({0.1f, 0.2f, 0.3f, 1}, {0.2f, 0.5f, 0.9f, 0.7f},
                                 {0.3f, 0.8f, 0.3f, 1}, 5.0f, {0.05f, 0.0f, 0.1f, 1});
  Cylinder tube;
  tube.radius = 0.8f;
  tube.height = 1.6f;
  tube.segments = 20;
  tube.caps = false;
  glm::mat4 m = glm::translate(glm::mat4(1.0f), {-0.75f, 0.1f, 0.0f});
  m = glm::rotate(m, glm::radians(-50.0f), glm::vec3(1, 0, 0));  // open end towards the camera
  m = glm::rotate(m, glm::radians(20.0f), glm::vec3(0, 1, 0));
  m = glm::scale(m, {1.0f, 0.8f, 1.0f});
  Object o = primitive_object("open tube", tube, m, outside);
  o.back_material = back;
  s.objects.push_back(o);

  FunctionSurface hills;
  hills.z = "0.35*sin(1.5*x)*cos(1.5*y)";
  hills.x_range = {-1.0f, 1.0f};
  hills.y_range = {-1.0f, 1.0f};
  hills.resolution = {8, 8};
  m = glm::translate(glm::mat4(1.0f), {0.9f, -0.1f, 0.0f});
  m = glm::rotate(m, glm::radians(-80.0f), glm::vec3(1, 0, 0));  // nearly edge-on, from below
  m = glm::rotate(m, glm::radians(30.0f), glm::vec3(0, 0, 1));
  m = glm::scale(m, {0.7f, 0.9f, 1.0f});
  o = primitive_object("height field", hills, m, outside);
  o.back_material = back;
  s.objects.push_back(o);
  return s;
}

void set_shading(Scene& s, Shading shading) {
  s.shading = shading;
  for (Object& o : s.objects) o.flat_color = FlatColor::provoking;
}

namespace {

Material random_material(Rand& r) {
  Material m;
  m.ambient = r.color(0.0, 1.0, 1.0);
  m.diffuse = r.color(0.0, 1.0, 0.1);  // alpha 0 has its own test: ZeroAlphaKeepsItsColour
  m.specular = r.color(0.0, 1.0, 1.0);
  m.emission = r.color(0.0, 0.3, 1.0);
  m.shininess = r.chance(0.15) ? 0.0f : r.exponentf(1.0, r.chance(0.5) ? 10.0 : 128.0);
  return m;
}

const char* primitive_name(const Primitive& p) {
  static const char* names[] = {"sphere", "torus", "cylinder", "cone", "plane", "box", "function"};
  return names[p.index()];
}

// One of the four primitives, coarse enough that its triangles have interiors at 160x120, with a
// base scale that brings it to a radius of about 1.
std::pair<Primitive, float> random_primitive(Rand& r) {
  switch (r.integer(0, 3)) {
    case 0:
      return {Sphere{1.0f, r.integer(10, 20), r.integer(6, 10)}, 1.0f};
    case 1:
      return {Torus{1.0f, r.uniformf(0.35, 0.5), r.integer(10, 16), r.integer(6, 8)}, 0.75f};
    case 2: {
      Cylinder c;
      c.radius = 1.0f;
      c.height = r.uniformf(1.0, 2.5);
      c.segments = r.integer(10, 20);
      c.caps = r.chance(0.5);  // open tubes show their insides: back faces
      return {c, 0.8f};
    }
    default: {
      static const char* functions[] = {"0.5*sin(x)*cos(y)", "0.3*(x*x - y*y)", "exp(-(x*x + y*y))",
                                        "0.4*sin(x + y) + 0.2*cos(2*x)"};
      FunctionSurface f;
      f.z = functions[r.integer(0, 3)];
      f.x_range = {-2.0f, 2.0f};
      f.y_range = {-2.0f, 2.0f};
      f.resolution = {r.integer(5, 10), r.integer(5, 10)};
      return {f, 0.5f};
    }
  }
}

// T * R * S with a non-uniform, sometimes mirroring, scale.
glm::mat4 random_model(Rand& r, float base_scale, glm::vec3 at) {
  glm::vec3 scale;
  for (int k = 0; k < 3; ++k)
    scale[k] = base_scale * static_cast<float>(std::exp(r.uniform(std::log(0.5), std::log(1.6)))) *
               (r.chance(0.1) ? -1.0f : 1.0f);
  glm::mat4 m = glm::translate(glm::mat4(1.0f), at);
  m = glm::rotate(m, r.uniformf(0.0, 2.0 * M_PI), r.unit());
  return glm::scale(m, scale);
}

Light random_light(Rand& r, glm::vec3 centre, float radius, const glm::mat4& view) {
  Light l;
  const int kind = r.integer(0, 2);  // directional, point, spot
  l.ambient = r.color(0.0, 0.2, 1.0);
  l.diffuse = r.color(0.1, 0.8, 1.0);
  l.specular = r.color(0.0, 0.8, 1.0);
  if (kind == 0) {
    l.position = glm::vec4(r.unit() * r.uniformf(0.5, 2.0), 0.0f);
  } else {
    const float w = r.chance(0.3) ? r.uniformf(0.5, 2.0) : 1.0f;
    l.position = glm::vec4((centre + r.unit() * radius * r.uniformf(1.5, 4.0)) * w, w);
    if (r.chance(0.5)) {
      l.attenuation.constant = r.uniformf(0.3, 1.5);
      l.attenuation.linear = r.chance(0.7) ? r.uniformf(0.0, 0.5) / radius : 0.0f;
      l.attenuation.quadratic = r.chance(0.7) ? r.uniformf(0.0, 0.3) / (radius * radius) : 0.0f;
    }
  }
  if (kind == 2) {
    // Aimed near the object, so that the cone's edge often crosses it.
    const glm::vec3 p = glm::vec3(l.position) / l.position.w;
    l.spot_direction = glm::normalize(centre - p) + r.unit() * 0.3f;
    l.spot_cutoff = r.chance(0.1) ? 90.0f : r.uniformf(15.0, 60.0);
    l.spot_exponent = r.chance(0.2) ? 0.0f : r.exponentf(0.0, 64.0);
  }
  if (r.chance(0.3)) {  // fixed to the eye, where the world light would have been
    l.space = LightSpace::eye;
    l.position = view * l.position;
    l.spot_direction = glm::mat3(view) * l.spot_direction;
  }
  return l;
}

bool attenuated_or_spot(const Light& l) {
  return l.spot_cutoff != 180.0f || l.attenuation.constant != 1.0f ||
         l.attenuation.linear != 0.0f || l.attenuation.quadratic != 0.0f;
}

}  // namespace

Scene random_scene(Rand& r, std::string& description, bool inside_view) {
  Scene s = base_scene();
  s.image.background = r.color(0.0, 0.4, 0.1);
  s.lighting.ambient = r.color(0.0, 0.3, 1.0);
  s.lighting.local_viewer = r.chance(0.5);
  s.lighting.separate_specular = r.chance(0.5);
  s.lighting.two_side = r.chance(0.5);
  s.shading = r.chance(0.5) ? Shading::gouraud : Shading::flat;

  const int objects = r.chance(0.3) ? 2 : 1;
  for (int i = 0; i < objects; ++i) {
    auto [primitive, base] = random_primitive(r);
    const glm::vec3 at = objects == 1 ? glm::vec3(0.0f) : glm::vec3(i == 0 ? -1.1f : 1.1f, 0, 0);
    Object o = primitive_object(primitive_name(primitive), primitive,
                                random_model(r, base, at + r.unit() * 0.2f), random_material(r));
    o.back_material = r.chance(0.5) ? o.material : random_material(r);
    o.flat_color = FlatColor::provoking;
    o.front_face = r.chance(0.15) ? FrontFace::cw : FrontFace::ccw;
    description += std::string(i ? "+" : "") + o.name;
    s.objects.push_back(o);
  }

  // Frame the objects: a bounding sphere of their world-space vertices, a camera from a random
  // direction at a distance where the sphere fills most of the height.
  glm::vec3 lo(1e30f), hi(-1e30f);
  std::vector<glm::vec3> world;
  for (const Object& o : s.objects) {
    const ShadedMesh mesh = shade_geometry(o);
    for (size_t i = 0; i < mesh.vertex_count(); ++i) {
      world.emplace_back(o.model * glm::vec4(mesh.positions[3 * i], mesh.positions[3 * i + 1],
                                             mesh.positions[3 * i + 2], 1.0f));
      lo = glm::min(lo, world.back());
      hi = glm::max(hi, world.back());
    }
  }
  const glm::vec3 centre = 0.5f * (lo + hi);
  float radius = 0.0f;
  for (const glm::vec3& p : world) radius = std::max(radius, glm::length(p - centre));
  s.camera.fov_y = r.uniformf(30.0, 60.0);
  // Inside the view: far enough that the bounding sphere is within the cone of fov_y, even with
  // the target off its centre.
  const float distance = radius / std::sin(glm::radians(0.5f * s.camera.fov_y)) *
                         (inside_view ? r.uniformf(1.2, 1.4) : r.uniformf(0.75, 1.15));
  for (;;) {
    s.camera.position = centre + r.unit() * distance;
    s.camera.target = centre + r.unit() * (0.1f * radius);
    s.camera.up = r.unit();
    if (glm::length(glm::cross(glm::normalize(s.camera.target - s.camera.position), s.camera.up)) >
        0.2f)
      break;
  }
  s.camera.near = 0.5f * (distance - 1.2f * radius);  // everything between near and far: no
  s.camera.far = 2.0f * (distance + 1.2f * radius);   // clipped triangles
  if (r.chance(0.2)) {
    s.camera.projection = ProjectionKind::orthographic;
    s.camera.height = 2.0f * radius * (inside_view ? r.uniformf(1.3, 1.5) : r.uniformf(0.75, 1.15));
    description += " ortho";
  }

  const glm::mat4 view = view_matrix(s.camera);
  const int lights = r.integer(1, 4);
  for (int i = 0; i < lights; ++i) s.lights.push_back(random_light(r, centre, radius, view));

  // The exclusions of random_scene.h: shininess 0 only with plain lights (Mesa uses (n.L)^(n.L)
  // otherwise); two-sided never with exactly one side of shininess 0 (Mesa's pow(0,0) is then 0).
  bool quirky = false;
  for (const Light& l : s.lights) quirky = quirky || attenuated_or_spot(l);
  for (Object& o : s.objects) {
    for (Material* m : {&o.material, &o.back_material})
      if (quirky && m->shininess == 0.0f) m->shininess = r.uniformf(1.0, 128.0);
    if (s.lighting.two_side &&
        (o.material.shininess == 0.0f) != (o.back_material.shininess == 0.0f))
      o.back_material.shininess = o.material.shininess;
  }

  int kinds[3] = {};
  for (const Light& l : s.lights)
    ++kinds[l.position.w == 0.0f ? 0 : (l.spot_cutoff != 180 ? 2 : 1)];
  description += std::string(s.shading == Shading::flat ? ", flat" : ", gouraud") +
                 (s.lighting.two_side ? ", two-sided" : "") +
                 (s.lighting.local_viewer ? ", local viewer" : "") +
                 (s.lighting.separate_specular ? ", separate specular" : "") + ", lights " +
                 std::to_string(kinds[0]) + " dir/" + std::to_string(kinds[1]) + " point/" +
                 std::to_string(kinds[2]) + " spot";
  return s;
}

bool inside_view_volume(const Scene& s) {
  const glm::mat4 clip =
      projection_matrix(s.camera, static_cast<float>(s.image.width) / s.image.height) *
      view_matrix(s.camera);
  for (const Object& o : s.objects) {
    const ShadedMesh mesh = shade_geometry(o);
    const glm::mat4 m = clip * o.model;
    for (size_t i = 0; i < mesh.vertex_count(); ++i) {
      const glm::vec4 c = m * glm::vec4(mesh.positions[3 * i], mesh.positions[3 * i + 1],
                                        mesh.positions[3 * i + 2], 1.0f);
      // A margin of a few per cent of the view: no vertex on the border either.
      const float w = 0.97f * c.w;
      if (!(c.w > 0.0f && std::abs(c.x) < w && std::abs(c.y) < w && std::abs(c.z) < w))
        return false;
    }
  }
  return true;
}

void add_vertex_colors(Rand& r, Scene& s) {
  static const ColorMaterial modes[] = {ColorMaterial::ambient, ColorMaterial::diffuse,
                                        ColorMaterial::ambient_and_diffuse, ColorMaterial::specular,
                                        ColorMaterial::emission};
  for (Object& o : s.objects) {
    const ShadedMesh shaded = shade_geometry(o);
    Mesh mesh;
    mesh.positions = shaded.positions;
    mesh.normals = shaded.normals;
    mesh.indices = shaded.indices;
    for (size_t i = 0; i < shaded.vertex_count(); ++i) {
      const Color c = r.color(0.0, 1.0, 0.3);
      mesh.colors.insert(mesh.colors.end(), {c.r, c.g, c.b, c.a});
    }
    o.geometry = std::move(mesh);
    o.color_material = modes[r.integer(0, 4)];
  }
}

}  // namespace lightcast::mesa
