#include "api/scene_hash.h"

#include <xxhash.h>

#include <cstdio>
#include <type_traits>

#include "core/cancellation.h"

namespace lightcast::api {
namespace {

// Feeds fields into one XXH3 stream. Every variable-length item is preceded by its length and
// every variant by its index, so that different scenes cannot produce the same byte stream.
class Hasher {
 public:
  Hasher() : state_(XXH3_createState()) {
    if (!state_) throw std::bad_alloc();
    XXH3_128bits_reset(state_);
  }
  ~Hasher() { XXH3_freeState(state_); }
  Hasher(const Hasher&) = delete;
  Hasher& operator=(const Hasher&) = delete;

  // Large buffers (meshes, model files: hundreds of MB) in pieces, checking for cancellation
  // between them; XXH3's streaming state makes the hash the same however the input is cut.
  void bytes(const void* data, size_t size) {
    constexpr size_t kPiece = size_t{4} << 20;
    const auto* p = static_cast<const char*>(data);
    while (size > kPiece) {
      XXH3_128bits_update(state_, p, kPiece);
      throw_if_cancelled();
      p += kPiece, size -= kPiece;
    }
    XXH3_128bits_update(state_, p, size);
  }

  template <class T>
  requires std::is_arithmetic_v<T> || std::is_enum_v<T>
  void operator()(T value) { bytes(&value, sizeof value); }
  void operator()(bool value) {
    const unsigned char b = value ? 1 : 0;
    bytes(&b, 1);
  }
  template <int N, class T, glm::qualifier Q>
  void operator()(const glm::vec<N, T, Q>& v) {
    for (int i = 0; i < N; ++i) (*this)(v[i]);
  }
  void operator()(const glm::mat4& m) {
    for (int c = 0; c < 4; ++c) (*this)(m[c]);
  }
  void operator()(std::string_view s) {
    (*this)(uint64_t{s.size()});
    bytes(s.data(), s.size());
  }
  void operator()(const std::string& s) { (*this)(std::string_view(s)); }
  template <class T>
  void operator()(const std::vector<T>& v) {
    (*this)(uint64_t{v.size()});
    bytes(v.data(), v.size() * sizeof(T));
  }
  template <class T>
  void operator()(const std::optional<T>& v) {
    (*this)(v.has_value());
    if (v) (*this)(*v);
  }

  std::string hex() {
    const XXH128_hash_t h = XXH3_128bits_digest(state_);
    char buffer[33];
    std::snprintf(buffer, sizeof buffer, "%016llx%016llx",
                  static_cast<unsigned long long>(h.high64),
                  static_cast<unsigned long long>(h.low64));
    return buffer;
  }

 private:
  XXH3_state_t* state_;
};

void hash(Hasher& h, const Material& m) {
  h(m.ambient), h(m.diffuse), h(m.specular), h(m.emission), h(m.shininess);
}

void hash(Hasher& h, const Light& l) {
  h(l.position), h(l.ambient), h(l.diffuse), h(l.specular), h(l.spot_direction);
  h(l.spot_exponent), h(l.spot_cutoff);
  h(l.attenuation.constant), h(l.attenuation.linear), h(l.attenuation.quadratic);
  h(l.space);
}

void hash(Hasher& h, const Camera& c) {
  h(c.position), h(c.target), h(c.up), h(c.view_matrix);
  h(c.projection), h(c.fov_y), h(c.height), h(c.near), h(c.far), h(c.projection_matrix);
  // Requests hash the fitted camera (fit cleared); a scene hashed before its fit has the
  // fit's parameters in the hash instead.
  h(c.fit.has_value());
  if (c.fit) h(c.fit->azimuth), h(c.fit->elevation), h(c.fit->margin), h(c.fit->target_given);
}

void hash(Hasher& h, const ImageSettings& image) {
  h(image.width), h(image.height), h(image.background), h(image.samples);
  h(image.region.has_value());
  if (image.region)
    h(image.region->x0), h(image.region->y0), h(image.region->x1), h(image.region->y1);
}

void hash(Hasher& h, const Primitive& p) {
  h(uint64_t{p.index()});
  std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Sphere>) {
          h(s.radius), h(s.segments), h(s.rings);
        } else if constexpr (std::is_same_v<T, Torus>) {
          h(s.major_radius), h(s.minor_radius), h(s.segments), h(s.rings);
        } else if constexpr (std::is_same_v<T, Cylinder> || std::is_same_v<T, Cone>) {
          h(s.radius), h(s.height), h(s.segments), h(s.caps);
        } else if constexpr (std::is_same_v<T, Plane>) {
          h(s.size), h(s.resolution);
        } else if constexpr (std::is_same_v<T, Box>) {
          h(s.size);
        } else {
          static_assert(std::is_same_v<T, FunctionSurface>);
          h(s.z), h(s.x_range), h(s.y_range), h(s.resolution);
        }
      },
      p);
}

void hash(Hasher& h, const Geometry& g) {
  h(uint64_t{g.index()});
  if (const auto* mesh = std::get_if<Mesh>(&g)) {
    h(mesh->positions), h(mesh->indices), h(mesh->normals), h(mesh->colors);
  } else if (const auto* primitive = std::get_if<Primitive>(&g)) {
    hash(h, *primitive);
  } else {
    // The content, not where it came from (the part's names).
    const auto& file = std::get<FileGeometry>(g);
    h(file.format), h(file.data.view()), h(file.mtl.view()), h(file.mtl_given);
    h(uint64_t{file.resources.size()});
    for (const auto& [name, bytes] : file.resources) h(name), h(bytes.view());
    h(file.loaded.has_value());
    if (file.loaded) {
      const auto& m = file.loaded->mesh;
      h(m.positions), h(m.indices), h(m.normals), h(m.colors);
      h(file.loaded->file_vertex), h(file.loaded->smoothing_groups), h(file.loaded->automatic);
    }
  }
}

void hash(Hasher& h, const Object& o) {
  h(o.name);
  // Stored geometry is named by its content's hash (and a file's pieces by their place in it).
  h(o.geometry_key);
  if (o.geometry_key.empty()) hash(h, o.geometry);
  h(o.model);
  hash(h, o.material);
  hash(h, o.back_material);
  h(o.normals.mode), h(o.normals.weighting), h(o.normals.crease_angle),
      h(o.normals.smoothing_groups);
  h(o.color_material), h(o.shading), h(o.interpolation), h(o.flat_color), h(o.front_face),
      h(o.cull);
}

}  // namespace

std::string scene_hash(const Scene& scene, const std::string& salt) {
  Hasher h;
  h(salt);
  hash(h, scene.camera);
  hash(h, scene.image);
  h(scene.output.format), h(scene.output.bit_depth), h(scene.output.passes);
  // quality only where it makes a difference: png, tiff and exr ignore it (the same image).
  const bool lossy =
      scene.output.format == ImageFormat::jpeg || scene.output.format == ImageFormat::webp;
  h(scene.output.color_space), h(lossy ? scene.output.quality.value_or(0) : 0);
  h(scene.vertex_color_space);
  h(scene.lighting.model), h(scene.lighting.ambient), h(scene.lighting.local_viewer);
  h(scene.lighting.two_side), h(scene.lighting.separate_specular);
  h(scene.shading), h(scene.interpolation), h(scene.vertex_encoding), h(scene.vertex_fields.bits);
  h(scene.vertex_format);
  h(uint64_t{scene.lights.size()});
  for (const auto& light : scene.lights) hash(h, light);
  h(uint64_t{scene.objects.size()});
  for (const auto& object : scene.objects) hash(h, object);
  // Several views (after this, so that a scene of one view hashes as it always did).
  if (!scene.views.empty() || scene.turntable || scene.output.animated) {
    h(std::string("views"));
    h(uint64_t{scene.views.size()});
    for (const View& v : scene.views) {
      hash(h, v.camera);
      hash(h, v.image);
    }
    h(scene.turntable.has_value());
    if (const auto& t = scene.turntable)
      h(t->frames), h(t->axis.has_value()), h(t->axis.value_or(glm::vec3(0.0f))), h(t->elevation),
          h(t->azimuth);
    h(scene.output.animated), h(scene.output.frame_delay_ms), h(scene.output.loops);
  }
  return h.hex();
}

}  // namespace lightcast::api
