// The per-vertex answer's format from Accept (server/vertex_accept.h), against RFC 9110's rules
// for media ranges: q-values, the most specific range deciding, q=0 refusing.
#include "server/vertex_accept.h"

#include <gtest/gtest.h>

namespace lightcast::server {
namespace {

std::optional<VertexFormat> format(const char* accept) {
  const VertexAccept a = vertex_accept(accept);
  EXPECT_TRUE(a.acceptable) << accept;
  return a.format;
}

TEST(VertexAccept, NoHeaderOrNoPreferenceLeavesTheDefault) {
  EXPECT_EQ(format(""), std::nullopt);
  EXPECT_EQ(format("*/*"), std::nullopt);  // curl's, fetch()'s
  EXPECT_EQ(format("application/json, model/gltf-binary"), std::nullopt);
}

TEST(VertexAccept, TheHigherQualityWins) {
  EXPECT_EQ(format("model/gltf-binary"), VertexFormat::glb);
  EXPECT_EQ(format("Model/GLTF-Binary"), VertexFormat::glb);  // case-insensitive
  EXPECT_EQ(format("model/gltf-binary, */*;q=0.8"), VertexFormat::glb);
  EXPECT_EQ(format("application/json;q=0.5, model/gltf-binary"), VertexFormat::glb);
  EXPECT_EQ(format("application/json, model/gltf-binary;q=0.9"), VertexFormat::json);
  EXPECT_EQ(format("application/json"), VertexFormat::json);
  EXPECT_EQ(format("model/*"), VertexFormat::glb);
  EXPECT_EQ(format("application/*"), VertexFormat::json);
  EXPECT_EQ(format("text/html, application/xhtml+xml, */*;q=0.8"), std::nullopt);
}

TEST(VertexAccept, TheMostSpecificRangeDecides) {
  // */* welcomes both, but model/gltf-binary;q=0 refuses the GLB in particular.
  EXPECT_EQ(format("*/*, model/gltf-binary;q=0"), VertexFormat::json);
  EXPECT_EQ(format("model/gltf-binary;q=0.2, */*;q=0.5"), VertexFormat::json);
  EXPECT_EQ(format("model/gltf-binary ; q=1.0 , application/json ; q=0.1"), VertexFormat::glb);
}

TEST(VertexAccept, RefusingBothIsNotAcceptable) {
  for (const char* accept :
       {"text/html", "image/png", "application/json;q=0", "*/*;q=0",
        "model/gltf-binary;q=0, application/json;q=0", "application/json;q=abc, text/html"}) {
    const VertexAccept a = vertex_accept(accept);
    EXPECT_FALSE(a.acceptable) << accept;
    EXPECT_EQ(a.format, std::nullopt) << accept;
  }
}

TEST(VertexAccept, AnAcceptWithoutAValidRangeIsAbsentAsForRenders) {
  // Elements that are not media ranges, or whose q is not a qvalue, are skipped (server/accept.h);
  // nothing left is no Accept at all: the default, JSON.
  for (const char* accept : {"application/json;q=abc", "json", "model/gltf-binary;q=1.5"}) {
    EXPECT_EQ(format(accept), std::nullopt) << accept;
  }
  // What is left still decides.
  EXPECT_EQ(format("application/json;q=abc, model/gltf-binary"), VertexFormat::glb);
}

}  // namespace
}  // namespace lightcast::server
