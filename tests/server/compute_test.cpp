// The compute routes' work without HTTP: validate, render with its ETag and If-None-Match, vertex
// colours, errors; and the arena's deadline.
#include "server/compute.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "api/scene_hash.h"

namespace lightcast::server {
namespace {

using namespace std::chrono_literals;

const std::string kTiny =
    R"({"image":{"width":8,"height":6},"objects":[{"primitive":{"type":"sphere","segments":8,"rings":4}}]})";

// compute_answer reads the body in place: kBodyPadding readable bytes after it.
std::string padded(const std::string& body) {
  std::string bytes;
  bytes.reserve(body.size() + api::kBodyPadding);
  bytes = body;  // within the capacity reserved
  return bytes;
}

Computed compute(ComputeKind kind, const std::string& body, const std::string& if_none_match = "") {
  const std::string bytes = padded(body);
  return compute_answer(kind, bytes, api::FileParts(), api::Limits(), if_none_match);
}

TEST(Compute, ValidateAnswersTheSceneWithoutAnETag) {
  const Computed c = compute(ComputeKind::validate, kTiny);
  ASSERT_TRUE(c.answer.ok()) << c.answer.body;
  EXPECT_EQ(c.answer.content_type, "application/json");
  EXPECT_NE(c.answer.body.find("\"valid\":true"), std::string::npos);
  EXPECT_TRUE(c.etag.empty());
  EXPECT_FALSE(c.not_modified);
}

TEST(Compute, RenderHasTheScenesETag) {
  const Computed c = compute(ComputeKind::render, kTiny);
  ASSERT_TRUE(c.answer.ok()) << c.answer.body;
  EXPECT_EQ(c.answer.content_type, "image/png");
  EXPECT_EQ(c.answer.pixels, 48u);
  auto scene = api::prepare_scene(kTiny, api::FileParts(), api::Limits());
  ASSERT_TRUE(std::holds_alternative<Scene>(scene));
  EXPECT_EQ(c.etag, render_etag(std::get<Scene>(scene)));
  ASSERT_GE(c.etag.size(), 3u);
  EXPECT_EQ(c.etag.front(), '"');
  EXPECT_EQ(c.etag.back(), '"');
  // The same scene written otherwise is the same scene.
  const std::string spaced =
      R"({ "objects": [ {"primitive": {"rings": 4, "segments": 8, "type": "sphere"}} ],
           "image": {"height": 6, "width": 8} })";
  EXPECT_EQ(compute(ComputeKind::render, spaced).etag, c.etag);
  std::string wider = kTiny;
  wider.replace(wider.find("\"width\":8"), 9, "\"width\":9");
  EXPECT_NE(compute(ComputeKind::render, wider).etag, c.etag);
}

TEST(Compute, IfNoneMatchTheETagSkipsTheRender) {
  const std::string etag = compute(ComputeKind::render, kTiny).etag;
  for (const std::string& inm : {etag, "W/" + etag, "\"other\", " + etag, std::string("*")}) {
    const Computed c = compute(ComputeKind::render, kTiny, inm);
    EXPECT_TRUE(c.not_modified) << inm;
    EXPECT_EQ(c.etag, etag);
    EXPECT_TRUE(c.answer.body.empty());
    EXPECT_EQ(c.answer.pixels, 0u);  // nothing was rendered
  }
  const Computed other = compute(ComputeKind::render, kTiny, "\"other\"");
  EXPECT_FALSE(other.not_modified);
  EXPECT_TRUE(other.answer.ok());
}

TEST(Compute, VertexColorsAnswerWithoutAnETag) {
  const Computed c = compute(ComputeKind::vertex_colors, kTiny, "*");
  ASSERT_TRUE(c.answer.ok()) << c.answer.body;
  EXPECT_EQ(c.answer.content_type, "application/json");
  EXPECT_NE(c.answer.body.find("\"colors\""), std::string::npos);
  EXPECT_TRUE(c.etag.empty());
  EXPECT_FALSE(c.not_modified);  // If-None-Match is for renders only
}

TEST(Compute, BadScenesAreErrorAnswers) {
  for (ComputeKind kind :
       {ComputeKind::render, ComputeKind::vertex_colors, ComputeKind::validate}) {
    Computed c = compute(kind, R"({"objects": [)");
    EXPECT_EQ(c.answer.status, 400);
    EXPECT_EQ(c.answer.error.code, "malformed_json");
    EXPECT_TRUE(c.etag.empty());
    c = compute(kind, R"({"lights":[{"spot_cutoff":95}]})");
    EXPECT_EQ(c.answer.status, 422);
    EXPECT_EQ(c.answer.error.path, "/lights/0/spot_cutoff");
  }
}

// The names of the stages `times` holds, in pipeline order.
std::vector<std::string> stages_of(const StageTimes& times) {
  std::vector<std::string> names;
  for (size_t i = 0; i < kStageCount; ++i)
    if (times.stages[i].ran) names.push_back(stage_name(static_cast<Stage>(i)));
  return names;
}

std::vector<std::string> timed(ComputeKind kind, const std::string& body,
                               const std::string& if_none_match = "") {
  const std::string bytes = padded(body);
  StageTimes times;
  compute_answer(kind, bytes, api::FileParts(), api::Limits(), if_none_match, nullptr, &times);
  return stages_of(times);
}

using Names = std::vector<std::string>;

TEST(Compute, TimesTheStagesEachKindRuns) {
  EXPECT_EQ(timed(ComputeKind::render, kTiny),
            (Names{"parse", "normals", "bvh", "trace", "shade", "encode"}));
  EXPECT_EQ(timed(ComputeKind::vertex_colors, kTiny),
            (Names{"parse", "normals", "shade", "encode"}));
  EXPECT_EQ(timed(ComputeKind::validate, kTiny), (Names{"parse", "encode"}));
  // Model files are loaded by render and vertex-colors, not by validate.
  const std::string file = R"({"image":{"width":8,"height":6},"objects":[{"file":{"format":"obj",)"
                           R"("data":"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"}}]})";
  EXPECT_EQ(timed(ComputeKind::render, file),
            (Names{"parse", "load", "normals", "bvh", "trace", "shade", "encode"}));
  EXPECT_EQ(timed(ComputeKind::validate, file), (Names{"parse", "encode"}));
}

TEST(Compute, TimesWhatRanBeforeAnErrorOrANotModified) {
  for (ComputeKind kind : {ComputeKind::render, ComputeKind::vertex_colors, ComputeKind::validate})
    EXPECT_EQ(timed(kind, R"({"objects": [)"), Names{"parse"});
  const std::string etag = compute(ComputeKind::render, kTiny).etag;
  EXPECT_EQ(timed(ComputeKind::render, kTiny, etag), Names{"parse"});  // 304: hashed, not drawn
}

TEST(ComputeArena, RunsToTheEndWithinTheDeadline) {
  DeadlineWatch watch;
  ComputeArena arena(2);
  int ran = 0;
  EXPECT_TRUE(arena.run(watch, std::chrono::steady_clock::now() + 1h, [&] { ++ran; }));
  EXPECT_EQ(ran, 1);
}

TEST(ComputeArena, TheDeadlineCancels) {
  DeadlineWatch watch;
  ComputeArena arena(1);
  const auto give_up = std::chrono::steady_clock::now() + 10s;
  EXPECT_FALSE(arena.run(watch, std::chrono::steady_clock::now() + 20ms, [&] {
    while (std::chrono::steady_clock::now() < give_up) {
      throw_if_cancelled();
      std::this_thread::sleep_for(1ms);
    }
  }));
  EXPECT_LT(std::chrono::steady_clock::now(), give_up);
  EXPECT_EQ(watch.stuck(0ms), 0u);  // the registration went with the run
}

TEST(ComputeArena, OtherExceptionsComeOut) {
  DeadlineWatch watch;
  ComputeArena arena(1);
  EXPECT_THROW(arena.run(watch, std::chrono::steady_clock::now() + 1h,
                         [] { throw std::runtime_error("a bug"); }),
               std::runtime_error);
  EXPECT_THROW(
      arena.run(watch, std::chrono::steady_clock::now() + 1h, [] { throw std::bad_alloc(); }),
      std::bad_alloc);
}

}  // namespace
}  // namespace lightcast::server
