// Content negotiation (server/accept.h) on many Accept values, worked out by hand from RFC 9110
// section 12.5.1: weights, wildcards and their precedence, q=0, ties, malformed elements; and
// the render format chosen from it for the request's output settings.
#include "server/accept.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace lightcast::server {
namespace {

const std::vector<std::string> kImages = {"image/png", "image/webp", "image/jpeg", "image/tiff",
                                          "image/x-exr"};

// The chosen type, or "" when nothing is acceptable.
std::string pick(std::string_view accept, const std::vector<std::string>& offered = kImages) {
  const auto i = negotiate(accept, offered);
  return i ? offered[*i] : "";
}

TEST(Accept, NoneOrAnythingGivesTheFirst) {
  EXPECT_EQ(pick(""), "image/png");
  EXPECT_EQ(pick("*/*"), "image/png");
  EXPECT_EQ(pick("image/*"), "image/png");
  EXPECT_EQ(pick("  */*  "), "image/png");
  // Nothing valid in it: as if absent.
  EXPECT_EQ(pick("garbage"), "image/png");
  EXPECT_EQ(pick(",,"), "image/png");
}

TEST(Accept, ExactTypesAnyCase) {
  EXPECT_EQ(pick("image/webp"), "image/webp");
  EXPECT_EQ(pick("IMAGE/WebP"), "image/webp");
  EXPECT_EQ(pick("image/jpeg"), "image/jpeg");
  EXPECT_EQ(pick("image/tiff"), "image/tiff");
  EXPECT_EQ(pick("image/x-exr"), "image/x-exr");
  EXPECT_EQ(pick("image/png"), "image/png");
}

TEST(Accept, HighestWeightWinsTiesToServerOrder) {
  EXPECT_EQ(pick("image/png;q=0.5, image/webp"), "image/webp");
  EXPECT_EQ(pick("image/webp;q=0.9, image/jpeg;q=0.95"), "image/jpeg");
  EXPECT_EQ(pick("image/jpeg, image/webp"), "image/webp");  // tie: webp before jpeg
  EXPECT_EQ(pick("image/tiff;q=0.3, image/x-exr;q=0.3"), "image/tiff");
  EXPECT_EQ(pick("image/webp;q=1.0, image/png;q=1"), "image/png");
  EXPECT_EQ(pick("image/webp;q=0.001"), "image/webp");
  EXPECT_EQ(pick("image/webp;q=0.501,image/png;q=0.5"), "image/webp");
}

TEST(Accept, QZeroIsNotAcceptable) {
  EXPECT_EQ(pick("image/png;q=0"), "");
  EXPECT_EQ(pick("image/png;q=0.000"), "");
  EXPECT_EQ(pick("image/*;q=0"), "");
  EXPECT_EQ(pick("*/*;q=0"), "");
  EXPECT_EQ(pick("image/png;q=0, image/webp;q=0"), "");
}

TEST(Accept, MoreSpecificRangesOverrideWildcards) {
  // RFC 9110's example form: the specific range decides for its type whatever its weight.
  EXPECT_EQ(pick("image/*, image/png;q=0"), "image/webp");
  EXPECT_EQ(pick("image/png;q=0, */*"), "image/webp");
  EXPECT_EQ(pick("*/*;q=0.1, image/jpeg;q=0.5"), "image/jpeg");
  EXPECT_EQ(pick("image/*;q=0.2, image/tiff;q=0.3"), "image/tiff");
  EXPECT_EQ(pick("*/*;q=0, image/*;q=0.4"), "image/png");
  EXPECT_EQ(pick("image/*;q=0, image/x-exr"), "image/x-exr");
  EXPECT_EQ(pick("*/*;q=0.9, image/*;q=0, image/webp;q=0.1"), "image/webp");
}

TEST(Accept, OtherTypesOnly) {
  EXPECT_EQ(pick("application/json"), "");
  EXPECT_EQ(pick("text/html, application/xhtml+xml"), "");
  EXPECT_EQ(pick("image/gif, image/avif"), "");
  EXPECT_EQ(pick("video/*"), "");
}

TEST(Accept, EqualWeightsGoToTheTypeNamedOverAWildcard) {
  EXPECT_EQ(pick("image/*, image/tiff"), "image/tiff");
  EXPECT_EQ(pick("*/*, image/jpeg"), "image/jpeg");
  EXPECT_EQ(pick("*/*, image/*"), "image/png");  // type/* over */*, png first among them
  EXPECT_EQ(pick("image/*, image/tiff;q=0.9"), "image/png");  // the weight first
  EXPECT_EQ(pick("image/x-exr, image/webp"), "image/webp");   // both named: our order
}

TEST(Accept, BrowserDefaults) {
  // Chromium's <img> request, Firefox's, and a page navigation.
  EXPECT_EQ(pick("image/avif,image/webp,image/apng,image/svg+xml,image/*,*/*;q=0.8"), "image/webp");
  EXPECT_EQ(pick("image/avif,image/webp,*/*"), "image/webp");
  EXPECT_EQ(pick("text/html,application/xhtml+xml,application/xml;q=0.9,*/*;q=0.8"), "image/png");
}

TEST(Accept, ParametersSpacesAndExtensions) {
  EXPECT_EQ(pick("image/webp ; q=0.9 , image/png ; q=0.8"), "image/webp");
  EXPECT_EQ(pick("image/png;level=1;q=0.2, image/webp;q=0.3"), "image/webp");
  EXPECT_EQ(pick("image/webp;Q=0.9, image/png;q=0.1"), "image/webp");  // "q" any case
  EXPECT_EQ(pick("image/png;q=0.1;ext=1, image/jpeg;q=0.2"), "image/jpeg");
  EXPECT_EQ(pick("image/png;x=\"a,b;q=1\";q=0.1, image/jpeg;q=0.2"), "image/jpeg");
  EXPECT_EQ(pick("\timage/tiff\t"), "image/tiff");
}

TEST(Accept, MalformedElementsAreSkipped) {
  // Invalid weights drop their element; the rest still counts.
  EXPECT_EQ(pick("image/png;q=2, image/jpeg;q=0.1"), "image/jpeg");
  EXPECT_EQ(pick("image/png;q=1.001, image/tiff;q=0.1"), "image/tiff");
  EXPECT_EQ(pick("image/png;q=0.1234, image/tiff;q=0.1"), "image/tiff");
  EXPECT_EQ(pick("image/png;q=abc, image/tiff;q=0.1"), "image/tiff");
  EXPECT_EQ(pick("image/png;q=-0.5, image/tiff;q=0.1"), "image/tiff");
  EXPECT_EQ(pick("image/png;q=.5, image/tiff;q=0.1"), "image/tiff");
  EXPECT_EQ(pick("image, image/jpeg;q=0.4"), "image/jpeg");
  EXPECT_EQ(pick("*/png, image/jpeg;q=0.4"), "image/jpeg");
  EXPECT_EQ(pick("image/, image/jpeg;q=0.4"), "image/jpeg");
  EXPECT_EQ(pick("im age/png, image/jpeg;q=0.4"), "image/jpeg");
}

TEST(Accept, ParseAcceptWeights) {
  const auto r = parse_accept("image/webp;q=0.75, */*;q=0.1, Image/PNG");
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].type, "image");
  EXPECT_EQ(r[0].subtype, "webp");
  EXPECT_EQ(r[0].weight, 750);
  EXPECT_EQ(r[1].type, "*");
  EXPECT_EQ(r[1].weight, 100);
  EXPECT_EQ(r[2].subtype, "png");
  EXPECT_EQ(r[2].weight, 1000);
  EXPECT_EQ(accept_weight(r, "image/jpeg"), 100);
  EXPECT_EQ(accept_weight(r, "image/png"), 1000);
  // Equally specific ranges: the highest.
  EXPECT_EQ(accept_weight(parse_accept("image/png;q=0.2, image/png;q=0.6"), "image/png"), 600);
}

OutputSettings absent() {
  return OutputSettings{};
}

ImageFormat chosen(std::string_view accept, const OutputSettings& out = absent(),
                   const ImageSettings& image = {}) {
  auto r = choose_image_format(accept, out, image);
  EXPECT_TRUE(std::holds_alternative<ImageFormat>(r)) << accept;
  return std::holds_alternative<ImageFormat>(r) ? std::get<ImageFormat>(r) : ImageFormat::png;
}

TEST(ChooseImageFormat, EachType) {
  EXPECT_EQ(chosen(""), ImageFormat::png);
  EXPECT_EQ(chosen("image/webp"), ImageFormat::webp);
  EXPECT_EQ(chosen("image/jpeg"), ImageFormat::jpeg);
  EXPECT_EQ(chosen("image/tiff"), ImageFormat::tiff);
  EXPECT_EQ(chosen("image/x-exr"), ImageFormat::exr);
}

TEST(ChooseImageFormat, OnlyWhatTheSettingsAllow) {
  OutputSettings sixteen;
  sixteen.bit_depth = 16;
  sixteen.bit_depth_given = true;
  // 16 bits: webp and jpeg cannot; the next acceptable one is taken.
  EXPECT_EQ(chosen("image/webp, image/tiff;q=0.5", sixteen), ImageFormat::tiff);
  EXPECT_EQ(chosen("image/x-exr", sixteen), ImageFormat::exr);  // half
  OutputSettings srgb;
  srgb.color_space = ColorSpace::srgb;
  EXPECT_EQ(chosen("image/x-exr, image/png;q=0.1", srgb), ImageFormat::png);
  ImageSettings huge;
  huge.width = 20000;
  EXPECT_EQ(chosen("image/webp, image/jpeg;q=0.9", absent(), huge), ImageFormat::jpeg);
}

TEST(ChooseImageFormat, NotAcceptableNamesWhatCouldBeAnswered) {
  OutputSettings srgb;
  srgb.color_space = ColorSpace::srgb;
  auto r = choose_image_format("image/x-exr", srgb, {});
  ASSERT_TRUE(std::holds_alternative<api::ApiError>(r));
  const api::ApiError& e = std::get<api::ApiError>(r);
  EXPECT_EQ(e.status, 406);
  EXPECT_EQ(e.code, "not_acceptable");
  EXPECT_NE(e.message.find("image/x-exr"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("image/png, image/webp, image/jpeg, image/tiff"), std::string::npos)
      << e.message;
  auto json = choose_image_format("application/json", absent(), {});
  ASSERT_TRUE(std::holds_alternative<api::ApiError>(json));
  EXPECT_EQ(std::get<api::ApiError>(json).status, 406);
}

}  // namespace
}  // namespace lightcast::server
