// Format by Accept over real HTTP (server/accept.h): each image type, 406, the explicit format
// winning, Vary: Accept, and ETags that name the format chosen.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "server_process.h"
#include "shared_server.h"
#include "vary.h"

namespace lightcast::testing {
namespace {

using nlohmann::json;

const std::string kScene =
    R"({"image":{"width":32,"height":24},"lights":[{}],"objects":[{"primitive":{"type":"sphere","segments":8,"rings":4}}]})";

class AcceptTest : public SharedServerTest<AcceptTest> {
 protected:
  httplib::Result post(const std::string& accept, const std::string& body = kScene,
                       const std::string& if_none_match = "") {
    httplib::Headers headers;
    if (!accept.empty()) headers.emplace("Accept", accept);
    if (!if_none_match.empty()) headers.emplace("If-None-Match", if_none_match);
    return client->Post("/v1/render", headers, body, "application/json");
  }
};

TEST_F(AcceptTest, EachImageTypeIsAnsweredInIt) {
  const struct {
    const char* type;
    std::string magic;
    size_t at;
  } types[] = {{"image/png", "\x89PNG", 0},
               {"image/webp", "WEBP", 8},
               {"image/jpeg", "\xff\xd8\xff", 0},
               {"image/tiff", "II*", 0},
               {"image/x-exr", "\x76\x2f\x31\x01", 0}};
  for (const auto& t : types) {
    auto r = post(t.type);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << t.type << " " << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), t.type);
    EXPECT_EQ(r->body.substr(t.at, t.magic.size()), t.magic) << t.type;
    EXPECT_TRUE(varies_on(*r, "Accept")) << t.type;
  }
}

TEST_F(AcceptTest, WithoutAcceptOrAnyTypeItIsPng) {
  for (const char* accept : {"", "*/*", "image/*", "image/webp;q=0.5, image/png"}) {
    auto r = post(accept);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << accept;
    EXPECT_EQ(r->get_header_value("Content-Type"), "image/png") << accept;
  }
  // A browser's <img> Accept prefers WebP.
  auto r = post("image/avif,image/webp,image/apng,image/svg+xml,image/*,*/*;q=0.8");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/webp");
}

TEST_F(AcceptTest, NothingProducibleIs406WithAJsonError) {
  for (const char* accept : {"application/json", "image/gif", "image/*;q=0", "image/png;q=0"}) {
    auto r = post(accept);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 406) << accept;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
    const json e = json::parse(r->body)["error"];
    EXPECT_EQ(e["code"], "not_acceptable") << r->body;
    EXPECT_NE(e["message"].get<std::string>().find("image/webp"), std::string::npos);
    EXPECT_TRUE(varies_on(*r, "Accept"));
  }
  // EXR cannot carry sRGB: asking only for EXR with color_space srgb is 406 too.
  json scene = json::parse(kScene);
  scene["output"] = {{"color_space", "srgb"}};
  auto r = post("image/x-exr", scene.dump());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 406) << r->body;
  // A 16-bit request takes the next acceptable format that has 16 bits.
  scene["output"] = {{"bit_depth", 16}};
  r = post("image/webp, image/jpeg, image/tiff;q=0.5", scene.dump());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/tiff");
}

TEST_F(AcceptTest, AnExplicitFormatWinsOverAccept) {
  json scene = json::parse(kScene);
  scene["output"] = {{"format", "jpeg"}};
  for (const char* accept : {"image/webp", "application/json", "image/jpeg;q=0"}) {
    auto r = post(accept, scene.dump());
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << accept;
    EXPECT_EQ(r->get_header_value("Content-Type"), "image/jpeg") << accept;
  }
}

TEST_F(AcceptTest, ETagNamesTheFormatAndIfNoneMatchKeepsToIt) {
  auto png = post("image/png");
  auto webp = post("image/webp");
  ASSERT_TRUE(png);
  ASSERT_TRUE(webp);
  const std::string png_tag = png->get_header_value("ETag"),
                    webp_tag = webp->get_header_value("ETag");
  ASSERT_FALSE(png_tag.empty());
  ASSERT_FALSE(webp_tag.empty());
  EXPECT_NE(png_tag, webp_tag);
  // The PNG's tag with Accept: image/webp is another representation: rendered again.
  auto other = post("image/webp", kScene, png_tag);
  ASSERT_TRUE(other);
  EXPECT_EQ(other->status, 200);
  EXPECT_EQ(other->get_header_value("ETag"), webp_tag);
  // The same choice: 304, with its Vary.
  for (const auto& [accept, tag] :
       {std::pair{std::string("image/webp"), webp_tag},
        std::pair{std::string("image/png"), png_tag}, std::pair{std::string(""), png_tag}}) {
    auto again = post(accept, kScene, tag);
    ASSERT_TRUE(again);
    EXPECT_EQ(again->status, 304) << accept;
    EXPECT_EQ(again->get_header_value("ETag"), tag);
    EXPECT_TRUE(varies_on(*again, "Accept"));
  }
  // The explicit format and the same format by Accept are the same representation.
  json scene = json::parse(kScene);
  scene["output"] = {{"format", "webp"}};
  auto explicit_webp = post("", scene.dump(), webp_tag);
  ASSERT_TRUE(explicit_webp);
  EXPECT_EQ(explicit_webp->status, 304);
}

TEST_F(AcceptTest, VaryOnTheNegotiatedRoutesOnly) {
  // Errors of the route too: a cache keys them by Accept as well.
  auto r =
      post("image/webp", R"({"objects":[{"primitive":{"type":"cube"}}],"image":{"width":-1}})");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 422);
  EXPECT_TRUE(varies_on(*r, "Accept"));
  // vertex-colors negotiates too (JSON or GLB), and keeps its Accept-Encoding.
  auto v = client->Post("/v1/vertex-colors", kScene, "application/json");
  ASSERT_TRUE(v);
  EXPECT_TRUE(varies_on(*v, "Accept"));
  EXPECT_TRUE(varies_on(*v, "Accept-Encoding"));
  // validate answers JSON whatever Accept says.
  auto d = client->Post("/v1/validate", kScene, "application/json");
  ASSERT_TRUE(d);
  EXPECT_FALSE(varies_on(*d, "Accept"));
  EXPECT_TRUE(varies_on(*d, "Accept-Encoding"));
}

TEST_F(AcceptTest, WebpQualityAndSrgbOverHttp) {
  json scene = json::parse(kScene);
  scene["output"] = {{"quality", 80}, {"color_space", "srgb"}};
  auto lossy = post("image/webp", scene.dump());
  ASSERT_TRUE(lossy);
  ASSERT_EQ(lossy->status, 200) << lossy->body;
  // Lossy: "VP8 " (the frame is opaque, so no alpha chunk), or VP8X with one.
  EXPECT_EQ(lossy->body.substr(12, 3), "VP8");
  EXPECT_NE(lossy->body.substr(12, 4), "VP8L");
  scene["output"] = {{"color_space", "srgb"}};
  auto lossless = post("image/webp", scene.dump());
  ASSERT_TRUE(lossless);
  EXPECT_EQ(lossless->body.substr(12, 4), "VP8L");
  EXPECT_NE(lossy->get_header_value("ETag"), lossless->get_header_value("ETag"));
}

}  // namespace
}  // namespace lightcast::testing
