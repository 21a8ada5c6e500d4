// Encoding a rendered 1920x1080 frame: every format and bit depth, ms and bytes. The target: PNG
// 8-bit under 40 ms at no more than 1.5 MB. Times are wall-clock (the PNG writer and OIIO's
// encoders use more than one thread); counters give the answer's size and the CPU time of all
// threads (on a busy machine the wall time is up to that).
//
// The frame is what the renderer makes of a typical scene, traced here with the real lighting
// equation so as not to depend on the renderer: a floor whose normals follow the height field
// 0.3 sin(2x) cos(2z) (shaded per pixel, colour varying across it) and a glossy red sphere, lit
// by a point light and a directional one, over a flat background, one sample per pixel; seen
// whole and close up (the floor filling the frame), smooth-shaded and faceted; and a height field
// that fills the frame, the worst case for the answer's size.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "api/image_encoder.h"
#include "api/png_writer.h"
#include "core/camera.h"
#include "core/lighting.h"

namespace lightcast {
namespace {

// With `faceted`, flat shading: the sphere in 64 x 32 facets and the floor in 0.25-unit squares,
// each lit once at its centre, as a tessellated mesh would be.
Image render_frame(int width, int height, const Camera& camera, bool faceted) {
  const glm::mat4 view = view_matrix(camera);
  const glm::mat4 to_world = glm::inverse(view);

  std::vector<Light> lights(2);
  lights[0].position = {3.0f, 4.0f, 5.0f, 1.0f};
  lights[1].position = {-1.0f, 0.5f, 0.3f, 0.0f};
  lights[1].diffuse = lights[1].specular = {0.25f, 0.3f, 0.45f, 1.0f};
  const LightingContext ctx = prepare_lighting(LightModel{}, lights, view);

  Material sphere;
  sphere.diffuse = {0.8f, 0.1f, 0.1f, 1.0f};
  sphere.specular = {1.0f, 1.0f, 1.0f, 1.0f};
  sphere.shininess = 48.0f;
  const glm::vec3 centre{0.0f, 1.0f, 0.0f};

  Image image{width, height, Buffer<float>(4 * size_t(width) * height, 0.0f)};
  const float tan_half = std::tan(glm::radians(camera.fov_y) / 2);
  const float aspect = float(width) / height;
  const glm::vec3 eye = camera.position;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const glm::vec3 d_eye{(2 * (x + 0.5f) / width - 1) * tan_half * aspect,
                            (1 - 2 * (y + 0.5f) / height) * tan_half, -1.0f};
      const glm::vec3 d = glm::normalize(glm::vec3(to_world * glm::vec4(d_eye, 0.0f)));
      Color c{0.1f, 0.12f, 0.18f, 1.0f};  // background
      glm::vec3 p, n;
      Material m;
      bool hit = false;
      const glm::vec3 oc = eye - centre;
      const float b = glm::dot(oc, d), disc = b * b - (glm::dot(oc, oc) - 1.0f);
      if (disc >= 0) {
        p = eye + (-b - std::sqrt(disc)) * d;
        n = p - centre;
        if (faceted) {
          const float step_t = 2 * std::numbers::pi_v<float> / 64,
                      step_p = std::numbers::pi_v<float> / 32;
          const float t = (std::floor(std::atan2(n.y, n.x) / step_t) + 0.5f) * step_t;
          const float f =
              (std::floor(std::acos(std::clamp(n.z, -1.0f, 1.0f)) / step_p) + 0.5f) * step_p;
          n = {std::sin(f) * std::cos(t), std::sin(f) * std::sin(t), std::cos(f)};
          p = centre + n;
        }
        m = sphere;
        hit = true;
      } else if (d.y < 0) {
        p = eye + (-eye.y / d.y) * d;
        if (std::abs(p.x) < 8 && std::abs(p.z) < 8) {
          if (faceted)
            p = {(std::floor(4 * p.x) + 0.5f) / 4, 0.0f, (std::floor(4 * p.z) + 0.5f) / 4};
          n = {-0.6f * std::cos(2 * p.x) * std::cos(2 * p.z), 1.0f,
               0.6f * std::sin(2 * p.x) * std::sin(2 * p.z)};
          m.diffuse = {0.45f + 0.3f * std::sin(0.5f * p.x), 0.55f,
                       0.4f + 0.3f * std::cos(0.4f * p.z), 1.0f};
          m.specular = {0.3f, 0.3f, 0.3f, 1.0f};
          m.shininess = 16.0f;
          hit = true;
        }
      }
      if (hit) {
        const glm::vec3 p_eye = glm::vec3(view * glm::vec4(p, 1.0f));
        const glm::vec3 n_eye = glm::mat3(view) * n;  // view is rigid
        c = light_vertex(ctx, m, p_eye, n_eye);
      }
      float* px = image.pixel(x, y);
      for (int k = 0; k < 4; ++k) px[k] = c[k];
    }
  }
  return image;
}

// The hardest to compress: a lit height field z = sin(u) cos(v) filling the frame, seen straight
// down, its colour varying across it, so that no two neighbouring pixels are alike (Blinn-Phong
// with two lights, evaluated directly).
Image heightfield_frame(int width, int height) {
  Image image{width, height, Buffer<float>(4 * size_t(width) * height, 0.0f)};
  const glm::vec3 to_light[2] = {glm::normalize(glm::vec3(0.5f, 0.5f, 0.7f)),
                                 glm::normalize(glm::vec3(-0.6f, 0.2f, 0.77f))};
  const glm::vec3 light[2] = {{1.0f, 0.9f, 0.8f}, {0.3f, 0.4f, 0.6f}};
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const float u = (x + 0.5f) / width * 12 - 6, v = (y + 0.5f) / height * 6.75f - 3.375f;
      const glm::vec3 n =
          glm::normalize(glm::vec3(-std::cos(u) * std::cos(v), std::sin(u) * std::sin(v), 1.0f));
      const glm::vec3 colour{0.5f + 0.4f * std::sin(0.3f * u), 0.5f + 0.4f * std::sin(0.4f * v + 1),
                             0.6f};
      glm::vec3 c = 0.04f * colour;
      for (int i = 0; i < 2; ++i) {
        const float n_l = glm::dot(n, to_light[i]);
        if (n_l <= 0) continue;
        const glm::vec3 h = glm::normalize(to_light[i] + glm::vec3(0.0f, 0.0f, 1.0f));
        c += light[i] * (colour * n_l + 0.6f * std::pow(std::max(glm::dot(n, h), 0.0f), 32.0f));
      }
      float* px = image.pixel(x, y);
      for (int k = 0; k < 3; ++k) px[k] = std::min(c[k], 1.0f);
      px[3] = 1.0f;
    }
  }
  return image;
}

// The scene as a whole: sphere, floor to the horizon, background above.
Camera scene_camera() {
  Camera camera;
  camera.position = {0.0f, 1.6f, 6.0f};
  camera.target = {0.0f, 0.6f, 0.0f};
  return camera;
}

// Looking down at the floor, which fills the frame: every pixel shaded, none flat; harder to
// compress (the size of the answer is bounded by this kind of frame, not the first).
Camera closeup_camera() {
  Camera camera;
  camera.position = {3.0f, 2.5f, 3.5f};
  camera.target = {1.6f, 0.0f, 0.8f};
  return camera;
}

enum class Frame { scene, closeup, scene_faceted, closeup_faceted, heightfield };

const Image& frame(Frame f) {
  static const Image frames[] = {render_frame(1920, 1080, scene_camera(), false),
                                 render_frame(1920, 1080, closeup_camera(), false),
                                 render_frame(1920, 1080, scene_camera(), true),
                                 render_frame(1920, 1080, closeup_camera(), true),
                                 heightfield_frame(1920, 1080)};
  return frames[static_cast<int>(f)];
}

double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

// Runs `encode` (returning the answer's size) and reports the size and the CPU time of all
// threads per encode, which says how much of the machine an answer takes.
template <class F>
void run(benchmark::State& state, F&& encode) {
  size_t bytes = 0;
  const double cpu0 = process_cpu_ms();
  for (auto _ : state) bytes = encode();
  state.counters["bytes"] = static_cast<double>(bytes);
  state.counters["cpu_ms"] = (process_cpu_ms() - cpu0) / static_cast<double>(state.iterations());
}

void BM_Encode(benchmark::State& state, ImageFormat format, int bits) {
  const Image& image = frame(Frame::scene);
  OutputSettings output;
  output.format = format;
  output.bit_depth = bits;
  run(state, [&] { return api::encode_image(image, output).size(); });
}

// WebP lossy at `quality`, or in sRGB (what the transfer function costs on top of a format).
void BM_EncodeWith(benchmark::State& state, ImageFormat format, int quality, bool srgb) {
  const Image& image = frame(Frame::scene);
  OutputSettings output;
  output.format = format;
  if (quality > 0) output.quality = quality;
  if (srgb) output.color_space = ColorSpace::srgb;
  run(state, [&] { return api::encode_image(image, output).size(); });
}

// The PNG writer with other filter/level/strategy choices, to show why the default is chosen.
void BM_Png8Variant(benchmark::State& state, Frame f, api::PngFilter filter, int level, bool rle) {
  const Image& image = frame(f);
  run(state, [&] { return api::write_png(image, 8, {level, filter, rle}).size(); });
}

// OpenImageIO's own PNG writer (one thread), from 8-bit samples: defaults (level 6, adaptive
// filtering), or the given level and libpng filter mask.
void BM_Png8Oiio(benchmark::State& state, Frame f, int level, int filter) {
  const Image& image = frame(f);
  std::vector<unsigned char> q(image.rgba.size());
  for (size_t i = 0; i < q.size(); ++i)
    q[i] = static_cast<unsigned char>(std::lround(std::clamp(image.rgba[i], 0.0f, 1.0f) * 255));
  run(state, [&] {
    std::vector<unsigned char> out;
    OIIO::Filesystem::IOVecOutput proxy(out);
    OIIO::ImageSpec spec(image.width, image.height, 4, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:UnassociatedAlpha", 1);
    if (level >= 0) {
      spec.attribute("png:compressionLevel", level);
      spec.attribute("png:filter", filter);
    }
    auto writer = OIIO::ImageOutput::create("png");
    writer->set_ioproxy(&proxy);
    if (!writer->open("memory.png", spec) ||
        !writer->write_image(OIIO::TypeDesc::UINT8, q.data()) || !writer->close())
      state.SkipWithError("OIIO png failed");
    return out.size();
  });
}

constexpr int kPngFilterSub = 0x10;  // libpng's PNG_FILTER_SUB

#define BENCH(fn, name, ...) \
  BENCHMARK_CAPTURE(fn, name, __VA_ARGS__)->Unit(benchmark::kMillisecond)->UseRealTime()

// What the API answers (PNG: paeth + RLE, the default of PngOptions).
BENCH(BM_Encode, png8, ImageFormat::png, 8);
BENCH(BM_Encode, png16, ImageFormat::png, 16);
BENCH(BM_Encode, jpeg_q95, ImageFormat::jpeg, 8);
BENCH(BM_Encode, tiff8, ImageFormat::tiff, 8);
BENCH(BM_Encode, tiff16, ImageFormat::tiff, 16);
BENCH(BM_Encode, exr_half, ImageFormat::exr, 16);
BENCH(BM_Encode, exr_float, ImageFormat::exr, 32);
BENCH(BM_Encode, webp_lossless, ImageFormat::webp, 8);
BENCH(BM_EncodeWith, webp_q80, ImageFormat::webp, 80, false);
BENCH(BM_EncodeWith, png8_srgb, ImageFormat::png, 0, true);

// The choice, on both frames.
#define VARIANTS(frame)                                                                   \
  BENCH(BM_Png8Variant, frame##_none_l1, Frame::frame, api::PngFilter::none, 1, false);   \
  BENCH(BM_Png8Variant, frame##_sub_l1, Frame::frame, api::PngFilter::sub, 1, false);     \
  BENCH(BM_Png8Variant, frame##_up_l1, Frame::frame, api::PngFilter::up, 1, false);       \
  BENCH(BM_Png8Variant, frame##_paeth_l1, Frame::frame, api::PngFilter::paeth, 1, false); \
  BENCH(BM_Png8Variant, frame##_sub_l2, Frame::frame, api::PngFilter::sub, 2, false);     \
  BENCH(BM_Png8Variant, frame##_sub_rle, Frame::frame, api::PngFilter::sub, 1, true);     \
  BENCH(BM_Png8Variant, frame##_up_rle, Frame::frame, api::PngFilter::up, 1, true);       \
  BENCH(BM_Png8Variant, frame##_paeth_rle, Frame::frame, api::PngFilter::paeth, 1, true); \
  BENCH(BM_Png8Oiio, frame##_oiio_defaults, Frame::frame, -1, 0);                         \
  BENCH(BM_Png8Oiio, frame##_oiio_l1_sub, Frame::frame, 1, kPngFilterSub)
VARIANTS(scene);
VARIANTS(closeup);
#define FEW(frame)                                                                    \
  BENCH(BM_Png8Variant, frame##_sub_l1, Frame::frame, api::PngFilter::sub, 1, false); \
  BENCH(BM_Png8Variant, frame##_sub_rle, Frame::frame, api::PngFilter::sub, 1, true); \
  BENCH(BM_Png8Variant, frame##_paeth_rle, Frame::frame, api::PngFilter::paeth, 1, true)
FEW(scene_faceted);
FEW(closeup_faceted);
FEW(heightfield);

}  // namespace
}  // namespace lightcast

BENCHMARK_MAIN();
