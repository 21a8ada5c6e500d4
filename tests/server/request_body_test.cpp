// Reading a compute request's body: plain and multipart, the limits, the bodies' memory, and why a
// body is refused. cpp-httplib's readers are stood in for by functions handing over chunks.
#include "server/request_body.h"

#include <gtest/gtest.h>
#include <httplib.h>

#include <optional>
#include <string>
#include <vector>

#include "api/requests.h"

namespace lightcast::server {
namespace {

struct Part {
  std::string name;
  std::string content;
};

// What a fake reader saw: how many chunks it handed over before a receiver said stop.
struct Reading {
  size_t chunks_handed = 0;
  bool called = false;
};

httplib::Request plain_request(std::optional<size_t> length, std::string encoding = "") {
  httplib::Request req;
  req.headers.emplace("Content-Type", "application/json");
  if (length) req.headers.emplace("Content-Length", std::to_string(*length));
  if (!encoding.empty()) req.headers.emplace("Content-Encoding", encoding);
  return req;
}

httplib::Request multipart_request() {
  httplib::Request req;
  req.headers.emplace("Content-Type", "multipart/form-data; boundary=XYZ");
  return req;
}

// A plain body in `chunks`; `ok`: whether the read itself succeeds once every chunk is taken.
httplib::ContentReader plain_reader(std::vector<std::string> chunks, Reading& reading,
                                    bool ok = true) {
  return httplib::ContentReader(
      [chunks, &reading, ok](httplib::ContentReceiver receive) {
        reading.called = true;
        for (const std::string& c : chunks) {
          ++reading.chunks_handed;
          if (!receive(c.data(), c.size())) return false;
        }
        return ok;
      },
      [](httplib::MultipartContentHeader, httplib::ContentReceiver) {
        ADD_FAILURE() << "a plain body read as multipart";
        return false;
      });
}

httplib::ContentReader multipart_reader(std::vector<Part> parts, Reading& reading, bool ok = true) {
  return httplib::ContentReader(
      [](httplib::ContentReceiver) {
        ADD_FAILURE() << "a multipart body read as plain";
        return false;
      },
      [parts, &reading, ok](httplib::MultipartContentHeader header,
                            httplib::ContentReceiver receive) {
        reading.called = true;
        for (const Part& p : parts) {
          ++reading.chunks_handed;
          httplib::MultipartFormData form;
          form.name = p.name;
          if (!header(form) || !receive(p.content.data(), p.content.size())) return false;
        }
        return ok;
      });
}

constexpr BodyLimits kLimits{1000, 4};

TEST(RequestBody, PlainBodyIsTheSceneWithPaddingAndHeldMemory) {
  BodyMemory memory(1 << 20);
  Reading reading;
  const std::string scene = R"({"objects":[]})";
  {
    BodyMemory::Hold hold(memory);
    const ReceivedBody body = read_request_body(plain_request(scene.size()), httplib::Response(),
                                                plain_reader({scene}, reading), kLimits, hold);
    ASSERT_EQ(body.problem, BodyProblem::none);
    EXPECT_EQ(body.scene.view(), scene);
    EXPECT_GE(body.scene.capacity(), scene.size() + api::kBodyPadding);
    EXPECT_TRUE(body.parts.empty());
    EXPECT_GE(hold.held(),
              body.scene.capacity());  // pages rounded up are held too
    EXPECT_EQ(memory.used(), hold.held());
  }
  EXPECT_EQ(memory.used(), 0u);  // given back with the hold
}

TEST(RequestBody, BodyWithoutLengthGrowsAsItArrives) {
  BodyMemory memory(1 << 20);
  BodyMemory::Hold hold(memory);
  Reading reading;
  const ReceivedBody body =
      read_request_body(plain_request(std::nullopt), httplib::Response(),
                        plain_reader({"{\"obj", "ects\":", "[]}"}, reading), kLimits, hold);
  ASSERT_EQ(body.problem, BodyProblem::none);
  EXPECT_EQ(body.scene.view(), R"({"objects":[]})");
  EXPECT_GE(body.scene.capacity(), body.scene.size() + api::kBodyPadding);
}

TEST(RequestBody, OverTheLimitIsTooLargeButTheRestIsReadUpToTheBound) {
  BodyMemory memory(1 << 20);
  BodyMemory::Hold hold(memory);
  Reading reading;
  // 1500 bytes: over the limit of 1000, within the bound of twice that. Read to the end, so that
  // the client gets to read the 413.
  ReceivedBody body = read_request_body(
      plain_request(std::nullopt), httplib::Response(),
      plain_reader({std::string(600, ' '), std::string(600, ' '), std::string(300, ' ')}, reading),
      kLimits, hold);
  EXPECT_EQ(body.problem, BodyProblem::too_large);
  EXPECT_EQ(reading.chunks_handed, 3u);
  // Beyond the bound the reading stops.
  Reading beyond;
  body = read_request_body(
      plain_request(std::nullopt), httplib::Response(),
      plain_reader({std::string(1500, ' '), std::string(600, ' '), std::string(600, ' ')}, beyond,
                   /*ok=*/false),
      kLimits, hold);
  EXPECT_EQ(body.problem, BodyProblem::too_large);
  EXPECT_EQ(beyond.chunks_handed, 2u);
}

TEST(RequestBody, AnnouncedBeyondTheBoundIsRefusedUnread) {
  BodyMemory memory(1 << 20);
  BodyMemory::Hold hold(memory);
  Reading reading;
  const ReceivedBody body = read_request_body(plain_request(2001), httplib::Response(),
                                              plain_reader({"{}"}, reading), kLimits, hold);
  EXPECT_EQ(body.problem, BodyProblem::too_large);
  EXPECT_FALSE(reading.called);
  EXPECT_EQ(memory.used(), 0u);
}

TEST(RequestBody, CompressedBodyStopsAtTheLimit) {
  BodyMemory memory(1 << 20);
  BodyMemory::Hold hold(memory);
  Reading reading;
  const ReceivedBody body = read_request_body(
      plain_request(std::nullopt, "GZIP"), httplib::Response(),
      plain_reader({std::string(600, ' '), std::string(600, ' '), std::string(600, ' ')}, reading,
                   /*ok=*/false),
      kLimits, hold);
  EXPECT_EQ(body.problem, BodyProblem::too_large);
  EXPECT_EQ(reading.chunks_handed,
            2u);  // what the library inflated past the limit: no more
}

TEST(RequestBody, LibrarysOwnPayloadLimitIsTooLarge) {
  BodyMemory memory(1 << 20);
  BodyMemory::Hold hold(memory);
  Reading reading;
  httplib::Response res;
  res.status = 413;  // cpp-httplib's reader says so when its payload limit is passed
  const ReceivedBody body = read_request_body(plain_request(std::nullopt), res,
                                              plain_reader({"{}"}, reading, false), kLimits, hold);
  EXPECT_EQ(body.problem, BodyProblem::too_large);
}

TEST(RequestBody, BodiesBeyondTheirMemoryAreRefused) {
  BodyMemory memory(512);  // less than one page of the body's mapping
  BodyMemory::Hold hold(memory);
  Reading announced;
  ReceivedBody body =
      read_request_body(plain_request(100), httplib::Response(),
                        plain_reader({std::string(100, ' ')}, announced), kLimits, hold);
  EXPECT_EQ(body.problem, BodyProblem::no_memory);
  EXPECT_FALSE(announced.called);  // refused before reading
  Reading growing;
  body = read_request_body(plain_request(std::nullopt), httplib::Response(),
                           plain_reader({std::string(100, ' ')}, growing), kLimits, hold);
  EXPECT_EQ(body.problem, BodyProblem::no_memory);
  EXPECT_TRUE(growing.called);
}

TEST(RequestBody, FailedReadsAreUnreadableOrMalformedMultipart) {
  BodyMemory memory(1 << 20);
  BodyMemory::Hold hold(memory);
  Reading a, b;
  EXPECT_EQ(read_request_body(plain_request(std::nullopt), httplib::Response(),
                              plain_reader({"{"}, a, /*ok=*/false), kLimits, hold)
                .problem,
            BodyProblem::unreadable);
  EXPECT_EQ(read_request_body(multipart_request(), httplib::Response(),
                              multipart_reader({{"scene", "{}"}}, b, /*ok=*/false), kLimits, hold)
                .problem,
            BodyProblem::malformed_multipart);
}

TEST(RequestBody, MultipartSceneAndParts) {
  BodyMemory memory(1 << 20);
  BodyMemory::Hold hold(memory);
  Reading reading;
  const std::string stl(300, '\x01');
  const ReceivedBody body = read_request_body(
      multipart_request(), httplib::Response(),
      multipart_reader({{"mesh", stl}, {"scene", "{}"}, {"mtl", "newmtl a\n"}}, reading), kLimits,
      hold);
  ASSERT_EQ(body.problem, BodyProblem::none);
  EXPECT_EQ(body.scene.view(), "{}");
  EXPECT_GE(body.scene.capacity(), body.scene.size() + api::kBodyPadding);
  ASSERT_EQ(body.parts.size(), 2u);  // "scene" is not among them
  EXPECT_EQ(body.parts.at("mesh").view(), stl);
  EXPECT_EQ(body.parts.at("mtl").view(), "newmtl a\n");
}

TEST(RequestBody, MultipartRefusals) {
  BodyMemory memory(1 << 20);
  BodyMemory::Hold hold(memory);
  auto problem = [&](std::vector<Part> parts) {
    Reading reading;
    return read_request_body(multipart_request(), httplib::Response(),
                             multipart_reader(std::move(parts), reading), kLimits, hold)
        .problem;
  };
  EXPECT_EQ(problem({{"model", "x"}}), BodyProblem::no_scene_part);
  EXPECT_EQ(problem({{"scene", "{}"}, {"scene", "{}"}}), BodyProblem::duplicate_part);
  EXPECT_EQ(problem({{"scene", "{}"}, {"a", ""}, {"b", ""}, {"c", ""}, {"d", ""}}),
            BodyProblem::too_many_parts);  // kLimits: 4
  EXPECT_EQ(problem({{std::string(8193, 'n'), ""}, {"scene", "{}"}}),
            BodyProblem::long_part_header);
  EXPECT_EQ(problem({{"scene", "{}"}, {"big", std::string(1001, 'x')}}), BodyProblem::too_large);
}

}  // namespace
}  // namespace lightcast::server
