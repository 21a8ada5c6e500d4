// output.passes over the whole request path (api/requests.h): the files decoded by OpenImageIO
// and their values checked against what the scene makes by hand, and the errors naming
// /output/passes/<i>.
#include "api/pass_encoder.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "api/request_cost.h"
#include "api/requests.h"
#include "api/scene_hash.h"
#include "tests/decode_image.h"

namespace lightcast {
namespace {

using test_images::Decoded;

// A 2 x 2 square at z = 0 in front of the default camera (z_e = -5), 33 x 33 pixels, and a
// second one, larger, behind it at z = -1.
nlohmann::json scene(nlohmann::json output) {
  const nlohmann::json square = {{"positions", {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0}},
                                 {"indices", {0, 1, 2, 0, 2, 3}}};
  return {{"image", {{"width", 33}, {"height", 33}}},
          {"output", output},
          {"lights", {{{"position", {0, 0, 1, 0}}}}},
          {"objects",
           {{{"name", "front"}, {"mesh", square}},
            {{"name", "back"},
             {"mesh", square},
             {"transform", {{"translate", {0, 0, -1}}, {"scale", {3, 3, 3}}}}}}}};
}

api::Answer answer(const nlohmann::json& body) {
  return api::render_request(body.dump(), api::Limits{});
}

// glFrustum's window z of z_e = -5 under n = 0.1, f = 1000 (GL 2.1 section 2.11.2).
double expected_depth() {
  const double n = 0.1, f = 1000.0, ze = -5.0;
  return 0.5 * ((-(f + n) / (f - n) * ze - 2.0 * f * n / (f - n)) / -ze) + 0.5;
}

constexpr size_t kCentre = 16 * 33 + 16;

TEST(PassEncoder, ExrCarriesEveryPassUnderStandardNames) {
  for (int bits : {16, 32}) {
    const api::Answer a =
        answer(scene({{"format", "exr"},
                      {"bit_depth", bits},
                      {"passes", {"color", "depth", "distance", "normal", "object_id"}}}));
    ASSERT_EQ(a.status, 200) << a.body;
    EXPECT_EQ(a.content_type, "image/x-exr");
    const Decoded d = test_images::decode_image(a.body, "x.exr", OIIO::TypeDesc::FLOAT);
    const std::vector<std::string> names = {"R",        "G",   "B",   "A",   "Z",
                                            "distance", "N.X", "N.Y", "N.Z", "id"};
    ASSERT_EQ(d.spec.nchannels, int(names.size()));
    // OIIO lists R G B A first and the others as the file sorts them (alphabetically).
    std::vector<std::string> got(d.spec.channelnames.begin(), d.spec.channelnames.end());
    std::vector<std::string> sorted_got = got, sorted_names = names;
    std::sort(sorted_got.begin(), sorted_got.end());
    std::sort(sorted_names.begin(), sorted_names.end());
    EXPECT_EQ(sorted_got, sorted_names);
    const auto channel = [&](const std::string& n) {
      return int(std::find(got.begin(), got.end(), n) - got.begin());
    };
    const auto at = [&](size_t px, const std::string& n) {
      return d.floats[px * d.spec.nchannels + channel(n)];
    };
    // id is float32 whatever the bit depth (exact); the planes half at 16 bits.
    EXPECT_EQ(d.spec.channelformat(channel("id")), OIIO::TypeDesc::FLOAT);
    EXPECT_EQ(d.spec.channelformat(channel("Z")),
              bits == 16 ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
    const double tol = bits == 16 ? 1e-3 : 1e-6;
    EXPECT_NEAR(at(kCentre, "Z"), expected_depth(), tol);
    EXPECT_NEAR(at(kCentre, "distance"), 5.0, bits == 16 ? 5e-3 : 1e-5);
    EXPECT_NEAR(at(kCentre, "N.Z"), 1.0, tol);
    EXPECT_EQ(at(kCentre, "N.X"), 0.0f);
    EXPECT_EQ(at(kCentre, "id"), 1.0f);
    EXPECT_EQ(at(0, "id"), 2.0f);  // the corner sees the larger square behind
    EXPECT_EQ(at(kCentre, "A"), 1.0f);
  }
  // Background: depth 1, distance +inf, id 0 (a frame of one square, the corner empty).
  nlohmann::json one = scene({{"format", "exr"}, {"passes", {"depth", "distance", "object_id"}}});
  one["objects"].erase(1);
  const api::Answer a = answer(one);
  ASSERT_EQ(a.status, 200) << a.body;
  const Decoded d = test_images::decode_image(a.body, "x.exr", OIIO::TypeDesc::FLOAT);
  ASSERT_EQ(d.spec.nchannels, 3);
  for (int c = 0; c < 3; ++c) {
    const std::string n = d.spec.channelnames[c];
    const float v = d.floats[c];
    if (n == "Z") {
      EXPECT_EQ(v, 1.0f);
    } else if (n == "distance") {
      EXPECT_EQ(v, std::numeric_limits<float>::infinity());
    } else {
      EXPECT_EQ(v, 0.0f) << n;
    }
  }
}

TEST(PassEncoder, PngCarriesOnePassAs16BitGreyOrRgbNormals) {
  api::Answer a = answer(scene({{"format", "png"}, {"passes", {"depth"}}}));
  ASSERT_EQ(a.status, 200) << a.body;
  Decoded d = test_images::decode_image(a.body, "x.png", OIIO::TypeDesc::UINT16);
  EXPECT_EQ(d.spec.nchannels, 1);
  EXPECT_EQ(d.spec.format, OIIO::TypeDesc::UINT16);
  EXPECT_EQ(d.ints[kCentre], uint16_t(std::lround(expected_depth() * 65535.0)));

  a = answer(scene({{"format", "png"}, {"passes", {"object_id"}}}));
  ASSERT_EQ(a.status, 200) << a.body;
  d = test_images::decode_image(a.body, "x.png", OIIO::TypeDesc::UINT16);
  EXPECT_EQ(d.spec.nchannels, 1);
  EXPECT_EQ(d.ints[kCentre], 1);
  EXPECT_EQ(d.ints[0], 2);

  a = answer(scene({{"format", "png"}, {"passes", {"normal"}}}));
  ASSERT_EQ(a.status, 200) << a.body;
  d = test_images::decode_image(a.body, "x.png", OIIO::TypeDesc::UINT16);
  EXPECT_EQ(d.spec.nchannels, 3);
  EXPECT_EQ(d.spec.format, OIIO::TypeDesc::UINT8);
  // (0, 0, 1) * 0.5 + 0.5 = (0.5, 0.5, 1): round(127.5) = 128 (ties away from zero), 255. Read as
  // UINT16, OIIO scales 8-bit values by 257.
  EXPECT_EQ(d.ints[3 * kCentre] / 257, 128);
  EXPECT_EQ(d.ints[3 * kCentre + 2] / 257, 255);

  a = answer(scene({{"format", "tiff"}, {"passes", {"depth"}}}));
  ASSERT_EQ(a.status, 200) << a.body;
  d = test_images::decode_image(a.body, "x.tif", OIIO::TypeDesc::UINT16);
  EXPECT_EQ(d.spec.nchannels, 1);
  EXPECT_EQ(d.ints[kCentre], uint16_t(std::lround(expected_depth() * 65535.0)));
}

TEST(PassEncoder, ColourPassIsTodaysImage) {
  for (const char* format : {"png", "exr", "jpeg", "tiff"}) {
    nlohmann::json plain = scene({{"format", format}});
    const api::Answer a = answer(plain);
    const api::Answer b = answer(scene({{"format", format}, {"passes", {"color"}}}));
    ASSERT_EQ(a.status, 200);
    EXPECT_EQ(a.body, b.body) << format;
  }
}

TEST(PassEncoder, ErrorsNameThePass) {
  const auto error = [](const nlohmann::json& output) {
    const api::Answer a = answer(scene(output));
    EXPECT_EQ(a.status, 422) << a.body;
    return a.error.path;
  };
  EXPECT_EQ(error({{"format", "jpeg"}, {"passes", {"color", "depth"}}}), "/output/passes/1");
  EXPECT_EQ(error({{"format", "png"}, {"passes", {"depth", "normal"}}}), "/output/passes/1");
  EXPECT_EQ(error({{"format", "png"}, {"passes", {"distance"}}}), "/output/passes/0");
  EXPECT_EQ(error({{"format", "tiff"}, {"passes", {"distance"}}}), "/output/passes/0");
  EXPECT_EQ(error({{"format", "exr"}, {"passes", {"depth", "depth"}}}), "/output/passes/1");
  EXPECT_EQ(error({{"format", "exr"}, {"passes", {"albedo"}}}), "/output/passes/0");
  EXPECT_EQ(error({{"format", "exr"}, {"passes", nlohmann::json::array()}}), "/output/passes");
  EXPECT_EQ(error({{"format", "exr"}, {"passes", "depth"}}), "/output/passes");
  // The format from the CLI's file name (none given in the scene): checked at render time.
  const api::Answer a = api::render_request(scene({{"passes", {"color", "depth"}}}).dump(),
                                            api::Limits{}, ImageFormat::jpeg);
  EXPECT_EQ(a.status, 422);
  EXPECT_EQ(a.error.path, "/output/passes/1");
}

// The passes change the answer: they are part of the ETag's hash, order included.
TEST(PassEncoder, PassesAreHashed) {
  const auto hash = [](const nlohmann::json& output) {
    auto p = api::prepare_scene(scene(output).dump(), {}, api::Limits{});
    return api::scene_hash(std::get<Scene>(p), "");
  };
  const std::string colour = hash({{"format", "exr"}});
  EXPECT_EQ(colour, hash({{"format", "exr"}, {"passes", {"color"}}}));
  EXPECT_NE(colour, hash({{"format", "exr"}, {"passes", {"color", "depth"}}}));
  EXPECT_NE(hash({{"format", "exr"}, {"passes", {"depth", "color"}}}),
            hash({{"format", "exr"}, {"passes", {"color", "depth"}}}));
}

TEST(PassEncoder, ValidateShowsThePasses) {
  const auto parsed = api::prepare_scene(
      scene({{"format", "exr"}, {"passes", {"normal", "object_id"}}}).dump(), {}, api::Limits{});
  ASSERT_TRUE(std::holds_alternative<Scene>(parsed));
  EXPECT_EQ(std::get<Scene>(parsed).output.passes,
            (std::vector<Pass>{Pass::normal, Pass::object_id}));
}

// Admission counts the planes, the kept hits and the larger file; the files stay within the bound
// that admission and the writer's reservation use.
TEST(PassEncoder, CostCountsThePassesAndTheBoundHolds) {
  const auto parsed = [](const nlohmann::json& output) {
    auto p = api::prepare_scene(scene(output).dump(), {}, api::Limits{});
    return std::get<Scene>(std::move(p));
  };
  api::CostInputs in;
  in.work = api::Work::render;
  in.threads = 2;
  Scene colour = parsed({{"format", "exr"}});
  Scene all = parsed(
      {{"format", "exr"}, {"passes", {"color", "depth", "distance", "normal", "object_id"}}});
  for (Scene* s : {&colour, &all}) s->image.width = s->image.height = 1024;
  const size_t pixels = 1024 * 1024;
  const size_t extra =
      api::estimate_request(all, in).bytes - api::estimate_request(colour, in).bytes;
  // At least the planes (24 B a pixel) and the hits (32 B a sample), whichever phase is the peak.
  EXPECT_GE(extra, pixels * 24);
  const api::PassBytes b = api::pass_bytes(1024, 1024, 1, all.output);
  EXPECT_EQ(b.planes, pixels * 24);
  EXPECT_EQ(b.hits, pixels * 32);
  for (const nlohmann::json& output :
       {nlohmann::json{{"format", "exr"},
                       {"passes", {"color", "depth", "distance", "normal", "object_id"}}},
        nlohmann::json{{"format", "exr"}, {"bit_depth", 16}, {"passes", {"normal", "object_id"}}},
        nlohmann::json{{"format", "png"}, {"passes", {"depth"}}},
        nlohmann::json{{"format", "png"}, {"bit_depth", 16}, {"passes", {"normal"}}},
        nlohmann::json{{"format", "tiff"}, {"passes", {"object_id"}}}}) {
    const api::Answer a = answer(scene(output));
    ASSERT_EQ(a.status, 200) << a.body;
    Scene s = parsed(output);
    EXPECT_LE(a.body.size(), api::passes_encoded_size_bound(33, 33, s.output)) << output.dump();
    EXPECT_GT(api::passes_encoded_size_bound(33, 33, s.output), 0u);
  }
}

}  // namespace
}  // namespace lightcast
