// The Server-Timing header's text for given stage times: order, rounding, cache markers.
#include "server/server_timing.h"

#include <gtest/gtest.h>

#include <limits>

namespace lightcast::server {
namespace {

TEST(ServerTiming, NothingRanIsEmpty) {
  EXPECT_EQ(server_timing(StageTimes()), "");
}

TEST(ServerTiming, OneStageInMillisecondsToThreeDecimals) {
  StageTimes t;
  t.add(Stage::total, 2.0104);
  EXPECT_EQ(server_timing(t), "total;dur=2.010");
  t = StageTimes();
  t.add(Stage::total, 12.3456);
  EXPECT_EQ(server_timing(t), "total;dur=12.346");
  t = StageTimes();
  t.add(Stage::parse, 0.0004);
  EXPECT_EQ(server_timing(t), "parse;dur=0.000");
}

TEST(ServerTiming, StagesInPipelineOrderWhateverTheOrderTheyRan) {
  StageTimes t;
  t.add(Stage::total, 40);
  t.add(Stage::encode, 3.5);
  t.add(Stage::trace, 20.25);
  t.add(Stage::queue, 0.001);
  t.add(Stage::read, 0.125);
  t.add(Stage::parse, 1);
  t.add(Stage::load, 2);
  t.add(Stage::normals, 4);
  t.add(Stage::bvh, 5);
  t.add(Stage::shade, 6);
  EXPECT_EQ(server_timing(t),
            "read;dur=0.125, queue;dur=0.001, parse;dur=1.000, load;dur=2.000, normals;dur=4.000, "
            "bvh;dur=5.000, trace;dur=20.250, shade;dur=6.000, encode;dur=3.500, "
            "total;dur=40.000");
}

TEST(ServerTiming, CacheUseIsTheDescription) {
  StageTimes t;
  t.add(Stage::normals, 0.5);
  t[Stage::normals].cache = CacheUse::hit;
  t.add(Stage::bvh, 7.25);
  t[Stage::bvh].cache = CacheUse::miss;
  t.add(Stage::trace, 1);                // no cache: no description
  t[Stage::load].cache = CacheUse::hit;  // a stage that did not run stays out, outcome or not
  EXPECT_EQ(server_timing(t),
            "normals;dur=0.500;desc=\"hit\", bvh;dur=7.250;desc=\"miss\", trace;dur=1.000");
}

TEST(ServerTiming, DurationsAreNeverNegativeNorOutOfRange) {
  StageTimes t;
  t.add(Stage::trace, -0.25);
  t.add(Stage::shade, std::numeric_limits<double>::quiet_NaN());
  t.add(Stage::total, std::numeric_limits<double>::infinity());
  EXPECT_EQ(server_timing(t), "trace;dur=0.000, shade;dur=0.000, total;dur=1000000000000.000");
}

}  // namespace
}  // namespace lightcast::server
