// What the service makes of request header values: media types, content codings, If-None-Match.
#include "server/http_headers.h"

#include <gtest/gtest.h>

namespace lightcast::server {
namespace {

TEST(HttpHeaders, MediaTypeIsLowerCaseWithoutParametersOrSpaces) {
  EXPECT_EQ(media_type("application/json"), "application/json");
  EXPECT_EQ(media_type("Application/JSON; charset=UTF-8"), "application/json");
  EXPECT_EQ(media_type("  text/plain  ;q=1;x=y"), "text/plain");
  EXPECT_EQ(media_type("multipart/form-data; boundary=XYZ"), "multipart/form-data");
  EXPECT_EQ(media_type(""), "");
  EXPECT_EQ(media_type("; charset=utf-8"), "");
}

TEST(HttpHeaders, JsonIsApplicationJsonAnyPlusJsonOrNoType) {
  EXPECT_TRUE(is_json("application/json"));
  EXPECT_TRUE(is_json("APPLICATION/JSON; charset=utf-8"));
  EXPECT_TRUE(is_json("application/vnd.lightcast.scene+json"));
  EXPECT_TRUE(is_json("application/ld+JSON ; profile=x"));
  EXPECT_TRUE(is_json(""));  // no label: most likely a scene
  EXPECT_TRUE(is_json(" ;charset=utf-8"));
  EXPECT_FALSE(is_json("text/plain"));
  EXPECT_FALSE(is_json("application/x-www-form-urlencoded"));
  EXPECT_FALSE(is_json("+json"));  // a suffix needs a type before it
  EXPECT_FALSE(is_json("application/jsonx"));
  EXPECT_FALSE(is_json("text/json-seq"));
}

TEST(HttpHeaders, CompressedIsAnyCodingButIdentity) {
  EXPECT_FALSE(is_compressed(""));
  EXPECT_FALSE(is_compressed("identity"));
  EXPECT_FALSE(is_compressed("IDENTITY"));
  EXPECT_TRUE(is_compressed("gzip"));
  EXPECT_TRUE(is_compressed("Deflate"));
  EXPECT_TRUE(is_compressed("br"));
}

TEST(HttpHeaders, AsciiLowerLeavesOtherBytesAlone) {
  EXPECT_EQ(ascii_lower("GzIp"), "gzip");
  EXPECT_EQ(ascii_lower("\xC3\x84-A"), "\xC3\x84-a");
}

TEST(HttpHeaders, VaryWithAddsAFieldOnce) {
  EXPECT_EQ(vary_with("", "Accept"), "Accept");
  EXPECT_EQ(vary_with(" , ", "Accept"), "Accept");
  EXPECT_EQ(vary_with("Origin", "Accept"), "Origin, Accept");
  EXPECT_EQ(vary_with("Origin, Accept-Encoding", "Accept"), "Origin, Accept-Encoding, Accept");
  EXPECT_EQ(vary_with("Origin, accept", "Accept"), "Origin, accept");  // case-insensitive
  EXPECT_EQ(vary_with("Accept ,Origin", "Accept"), "Accept ,Origin");
  EXPECT_EQ(vary_with("*", "Accept"), "*");  // already varies on everything
  EXPECT_EQ(vary_with("Accept-Encoding", "Accept"), "Accept-Encoding, Accept");
}

TEST(HttpHeaders, IfNoneMatchNamesTheTag) {
  const std::string etag = "\"abc\"";
  EXPECT_TRUE(etag_matches("\"abc\"", etag));
  EXPECT_FALSE(etag_matches("", etag));
  EXPECT_FALSE(etag_matches("\"abd\"", etag));
  EXPECT_FALSE(etag_matches("abc", etag));  // unquoted: another tag
}

TEST(HttpHeaders, IfNoneMatchListsWeakTagsAndStar) {
  const std::string etag = "\"abc\"";
  EXPECT_TRUE(etag_matches("W/\"abc\"", etag));  // weak comparison, as for GET
  EXPECT_TRUE(etag_matches("\"x\", \"abc\"", etag));
  EXPECT_TRUE(etag_matches("\"x\",W/\"abc\",\"y\"", etag));
  EXPECT_TRUE(etag_matches("  ,, \"abc\"  ", etag));
  EXPECT_FALSE(etag_matches("\"x\", W/\"y\"", etag));
  EXPECT_TRUE(etag_matches("*", etag));
  EXPECT_TRUE(etag_matches("\"x\", *", etag));
  EXPECT_FALSE(etag_matches("w/\"abc\"", etag));  // the weak prefix is case-sensitive
  EXPECT_FALSE(etag_matches(",", etag));
}

}  // namespace
}  // namespace lightcast::server
