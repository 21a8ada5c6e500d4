// The scene model: plain data with OpenGL 1.x defaults in the initialisers.
// api/ fills it from a request; everything in core/ reads it. No JSON, no HTTP here.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/shared_bytes.h"

namespace lightcast {

using Color = glm::vec4;  // RGBA, floats in [0,1] (not clamped on input: GL does not either)

// glMaterial state of one face side.
struct Material {
  Color ambient{0.2f, 0.2f, 0.2f, 1.0f};
  Color diffuse{0.8f, 0.8f, 0.8f, 1.0f};
  Color specular{0.0f, 0.0f, 0.0f, 1.0f};
  Color emission{0.0f, 0.0f, 0.0f, 1.0f};
  float shininess = 0.0f;  // 0..128
};

struct Attenuation {
  float constant = 1.0f;
  float linear = 0.0f;
  float quadratic = 0.0f;
};

// Which ModelView was current when glLight was called: the camera's view (world) or identity (eye).
enum class LightSpace { world, eye };

// glLight state. Defaults are GL_LIGHT0's.
struct Light {
  glm::vec4 position{0.0f, 0.0f, 1.0f, 0.0f};  // w == 0: directional, pointing to the light
  Color ambient{0.0f, 0.0f, 0.0f, 1.0f};
  Color diffuse{1.0f, 1.0f, 1.0f, 1.0f};
  Color specular{1.0f, 1.0f, 1.0f, 1.0f};
  glm::vec3 spot_direction{0.0f, 0.0f, -1.0f};
  float spot_exponent = 0.0f;  // 0..128
  float spot_cutoff = 180.0f;  // 0..90, or 180 = no spot
  Attenuation attenuation;
  LightSpace space = LightSpace::world;
};

enum class LightingModel { opengl, lecture };

// glLightModel state plus the choice of equation.
struct LightModel {
  LightingModel model = LightingModel::opengl;
  Color ambient{0.2f, 0.2f, 0.2f, 1.0f};
  bool local_viewer = false;
  bool two_side = false;
  bool separate_specular = false;
};

enum class ProjectionKind { perspective, orthographic, matrix };

// camera.fit (core/camera_fit.h): where the camera looks from, the rest is computed from the
// scene's bounding sphere. Angles in degrees, in the orbit frame of Camera::up (docs/API.md).
struct CameraFit {
  float azimuth = 0.0f;       // about up; 0 looks from +z (up +y), positive counter-clockwise
  float elevation = 0.0f;     // above the plane normal to up, -90..90
  float margin = 0.05f;       // the sphere is fitted as one of radius r * (1 + margin); 0 <= m < 1
  bool target_given = false;  // Camera::target is the orbit centre; else the sphere's centre
};

struct Camera {
  // gluLookAt form, used unless view_matrix is set.
  glm::vec3 position{0.0f, 0.0f, 5.0f};
  glm::vec3 target{0.0f, 0.0f, 0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  std::optional<glm::mat4> view_matrix;

  ProjectionKind projection = ProjectionKind::perspective;
  float fov_y = 45.0f;  // degrees, perspective
  float height = 2.0f;  // world units of the image height, orthographic
  float near = 0.1f;
  float far = 1000.0f;
  glm::mat4 projection_matrix{1.0f};  // ProjectionKind::matrix
  // Set: the camera is still to be fitted (api/ does it once the geometry is loaded, and clears
  // it); position, near, far and height are then computed.
  std::optional<CameraFit> fit;
};

struct Region {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // pixels, origin top-left, end exclusive
};

struct ImageSettings {
  int width = 640;
  int height = 480;
  Color background{0.0f, 0.0f, 0.0f, 1.0f};
  int samples = 1;
  std::optional<Region> region;
};

enum class ImageFormat { png, jpeg, tiff, exr, webp };

// How colours are written: as the framebuffer holds them (linear, the default), or encoded
// with the sRGB transfer function as GL_FRAMEBUFFER_SRGB writes them (api/srgb.h).
enum class ColorSpace { linear, srgb };

// output.passes: what the image file carries (core/render_passes.h says what each one holds).
enum class Pass : uint8_t { color, depth, distance, normal, object_id };

struct OutputSettings {
  ImageFormat format = ImageFormat::png;
  bool format_given = false;  // false: the CLI's file extension or the server's Accept chooses
  int bit_depth = 8;
  bool bit_depth_given = false;  // false: the chosen format's default (8, or 32 for exr)
  ColorSpace color_space = ColorSpace::linear;
  // Lossy quality 1..100 for jpeg (default 95) and webp (default: none, i.e. lossless).
  std::optional<int> quality;
  std::vector<Pass> passes{Pass::color};  // in the order given; no pass twice
  // Several views (Scene::views): one animated PNG of them (api/apng_writer.h) instead of a
  // multipart/mixed answer of one image each.
  bool animated = false;
  int frame_delay_ms = 100;  // each frame's delay in the animation
  int loops = 0;             // times the animation plays; 0: forever
};

enum class Shading { flat, gouraud, phong };
enum class Interpolation { perspective, screen };
// How the per-vertex answer writes its arrays: JSON numbers; base64 of little-endian float32
// (uint32 for indices); or that with the colours as RGBA8 unsigned normalized bytes.
enum class VertexEncoding { json, base64_f32, base64_unorm8 };
// What the per-vertex answer is: the JSON document, or a glTF 2.0 binary (api/glb_answer.h).
enum class VertexFormat { json, glb };

// The arrays of the per-vertex answer (api/vertex_colors_answer.h), in the answer's order.
enum class VertexField : uint8_t {
  colors,
  back_colors,
  positions,
  normals,
  indices,
  source_vertex
};
inline constexpr unsigned kVertexFieldCount = 6;

// A set of VertexField, one bit each: the arrays a client asks for (vertex_output.fields).
struct VertexFields {
  uint8_t bits = 0;

  static constexpr VertexFields all() { return {uint8_t((1u << kVertexFieldCount) - 1)}; }
  constexpr bool has(VertexField f) const { return (bits >> unsigned(f)) & 1u; }
  constexpr void add(VertexField f) { bits = uint8_t(bits | (1u << unsigned(f))); }
  bool operator==(const VertexFields&) const = default;
};

// Triangles, counter-clockwise front faces. Flat arrays, as they arrive on the wire.
struct Mesh {
  std::vector<float> positions;   // xyz per vertex
  std::vector<uint32_t> indices;  // 3 per triangle; empty: positions are a triangle list
  std::vector<float> normals;     // xyz per vertex, or empty
  std::vector<float> colors;      // RGBA per vertex (RGB input gets alpha 1), or empty

  size_t vertex_count() const { return positions.size() / 3; }
  size_t triangle_count() const {
    return indices.empty() ? vertex_count() / 3 : indices.size() / 3;
  }
};

// Primitives are tessellated in object space with z as the axis, as GLU's quadrics are.
struct Sphere {
  float radius = 1.0f;
  int segments = 64;  // around z
  int rings = 32;     // pole to pole
};
struct Torus {
  float major_radius = 1.0f;
  float minor_radius = 0.25f;
  int segments = 64;  // around z
  int rings = 32;     // around the tube
};
struct Cylinder {
  float radius = 1.0f;
  float height = 2.0f;  // from z = -height/2 to +height/2
  int segments = 64;
  bool caps = true;
};
struct Cone {
  float radius = 1.0f;  // base radius at z = -height/2, apex at +height/2
  float height = 2.0f;
  int segments = 64;
  bool caps = true;
};
struct Plane {
  glm::vec2 size{2.0f, 2.0f};  // in the xy plane, facing +z
  glm::ivec2 resolution{1, 1};
};
struct Box {
  glm::vec3 size{1.0f, 1.0f, 1.0f};  // centred on the origin
};
// Height field z = f(x, y); normals from the gradient of f.
struct FunctionSurface {
  std::string z = "sin(x)*cos(y)";
  glm::vec2 x_range{-3.0f, 3.0f};
  glm::vec2 y_range{-3.0f, 3.0f};
  glm::ivec2 resolution{128, 128};  // quads along x and y
};
using Primitive = std::variant<Sphere, Torus, Cylinder, Cone, Plane, Box, FunctionSurface>;

enum class NormalsMode { automatic, given, smooth, faceted, analytic };

// What loading (api/load_files.h) made of a model file for one object: triangles ready for
// build_normals, and how they map back to the file.
struct LoadedFileMesh {
  Mesh mesh;
  std::vector<uint32_t> file_vertex;  // per mesh vertex: the file's vertex index (source_vertex)
  // The file's own smoothing (OBJ `s`), one mask per triangle, used in smooth mode when the
  // object gives no smoothing_groups; empty: none.
  std::vector<uint32_t> smoothing_groups;
  NormalsMode automatic = NormalsMode::smooth;  // what "auto" is for this file (given when it has
                                                // normals, faceted for STL, else smooth)
};

enum class FileFormat { obj, ply, stl, gltf, glb };
struct FileGeometry {
  FileFormat format = FileFormat::obj;
  // Inline: as given (the file's text, or base64 of its bytes). From a part: the part's bytes,
  // filled in by api::attach_parts.
  SharedBytes data;
  std::string part;        // multipart part name, when the data comes from one
  SharedBytes mtl;         // OBJ: the MTL library's text (inline, or the bytes of mtl_part)
  std::string mtl_part;    // OBJ: multipart part holding the MTL
  bool mtl_given = false;  // an MTL was given (mtl or mtl_part), even an empty one
  // glTF / GLB: the bytes its buffers' relative URIs name, by the URI decoded (RFC 3986), which
  // is the name of the multipart part they came from (api::attach_parts). Never the filesystem.
  std::map<std::string, SharedBytes, std::less<>> resources;
  bool raw = false;                      // data is the file's bytes, never base64 (stored geometry)
  std::optional<LoadedFileMesh> loaded;  // set by loading; shade_geometry needs it
};

using Geometry = std::variant<Mesh, Primitive, FileGeometry>;

enum class NormalWeighting { uniform, area, angle };

struct NormalsOptions {
  NormalsMode mode = NormalsMode::automatic;
  NormalWeighting weighting = NormalWeighting::uniform;
  std::optional<float> crease_angle;                      // degrees
  std::optional<std::vector<uint32_t>> smoothing_groups;  // one bit mask per triangle
};

enum class ColorMaterial { none, ambient, diffuse, ambient_and_diffuse, specular, emission };
enum class FlatColor { average, provoking };
enum class FrontFace { ccw, cw };
enum class Cull { none, back, front };

struct ShadedMesh;
class ObjectBvh;

struct Object {
  std::string name;
  Geometry geometry;
  // Stored geometry (api/geometry_store.h): its content id, and the pieces' shaded meshes as
  // the caches hold them. Empty / null for geometry given inline.
  std::string geometry_key;
  std::shared_ptr<const ShadedMesh> shaded;  // set: shade_vertices uses it as it is
  // Stored geometry that is a mesh: the store's own, shared rather than copied per request
  // (`geometry` then holds an empty Mesh). Read through mesh_of().
  std::shared_ptr<const Mesh> stored_mesh;
  // Set (with `shaded`): that mesh's object-space BVH from the cache, which render() instances
  // instead of building one (core/object_bvh.h).
  std::shared_ptr<const ObjectBvh> bvh;
  glm::mat4 model{1.0f};  // object to world
  Material material;
  Material back_material;  // equals material unless given
  NormalsOptions normals;
  ColorMaterial color_material = ColorMaterial::none;
  std::optional<Shading> shading;  // overrides Scene::shading
  std::optional<Interpolation> interpolation;
  FlatColor flat_color = FlatColor::average;
  FrontFace front_face = FrontFace::ccw;
  Cull cull = Cull::none;
};

// The object's mesh: its stored one (Object::stored_mesh), else the Mesh of its geometry, else
// null (a primitive or a file).
inline const Mesh* mesh_of(const Object& o) {
  return o.stored_mesh ? o.stored_mesh.get() : std::get_if<Mesh>(&o.geometry);
}

// One view of a request with several (docs/API.md "views"): the scene's camera and image with
// the view's fields merged over them. Rendered from the one prepared scene
// (core/shared_geometry.h).
struct View {
  Camera camera;
  ImageSettings image;
};

// The turntable shorthand (core/turntable.h): `frames` views orbiting the scene's target (or,
// with camera.fit, the bounding sphere's centre) about `axis`. Unset angles and axis: the scene
// camera's own.
struct Turntable {
  int frames = 36;
  std::optional<glm::vec3> axis;
  std::optional<float> elevation;  // degrees, -90..90
  std::optional<float> azimuth;    // of the first frame, degrees
};

struct Scene {
  Camera camera;
  ImageSettings image;
  OutputSettings output;
  LightModel lighting;
  Shading shading = Shading::gouraud;
  Interpolation interpolation = Interpolation::perspective;
  VertexEncoding vertex_encoding = VertexEncoding::json;
  ColorSpace vertex_color_space = ColorSpace::linear;  // vertex_output.color_space
  // Every array there is, by default: an array is sent where the answer has it and it is listed.
  VertexFields vertex_fields = VertexFields::all();
  VertexFormat vertex_format = VertexFormat::json;
  bool vertex_format_given = false;  // false: Accept (server) or the extension (CLI) may choose
  std::vector<Light> lights;
  std::map<std::string, Material> materials;  // named materials, already resolved into objects
  std::vector<Object> objects;
  // Several views: the image is rendered once per view (its camera and image), the rest shared.
  // Empty: one image, of `camera` and `image`. A turntable is expanded into views once the
  // camera is fitted (api/requests.cpp); `turntable` stays, for /v1/validate to show.
  std::vector<View> views;
  std::optional<Turntable> turntable;
};

}  // namespace lightcast
