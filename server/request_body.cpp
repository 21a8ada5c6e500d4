#include "server/request_body.h"

#include <httplib.h>

#include <algorithm>
#include <map>
#include <memory>
#include <string>

#include "api/requests.h"
#include "server/guarded_stream.h"
#include "server/http_headers.h"
#include "server/http_server.h"

namespace lightcast::server {
namespace {

ReceivedBody refused(BodyProblem problem) {
  ReceivedBody body;
  body.problem = problem;
  return body;
}

}  // namespace

ReceivedBody read_request_body(const httplib::Request& req, const httplib::Response& res,
                               const httplib::ContentReader& reader, const BodyLimits& limits,
                               BodyMemory::Hold& hold) {
  const bool multipart = req.is_multipart_form_data();
  const size_t limit = limits.max_bytes;
  // Past the limit a plain body's rest is read and dropped, up to a bound, so that a client
  // still sending gets to read the 413 instead of a reset connection; a body announced beyond
  // the bound is refused without reading it, and beyond it the connection is cut. A compressed
  // body stops at the limit: inflating more is only work.
  const size_t discard_bound = limit + std::min<size_t>(limit, size_t{64} << 20);
  const size_t announced = size_t(req.get_header_value<uint64_t>("Content-Length"));
  if (announced > discard_bound) return refused(BodyProblem::too_large);

  const bool compressed = is_compressed(req.get_header_value("Content-Encoding"));
  BodyProblem stop = BodyProblem::none;  // why a receiver stopped the reading
  BodyBuffer body;
  std::map<std::string, BodyBuffer, std::less<>> received_parts;
  size_t received = 0;
  bool over_limit = false;
  auto count = [&](size_t n) {
    received += n;
    if (received > limit) {
      over_limit = true;
      if (compressed) {
        stop = BodyProblem::too_large;
        return false;
      }
    }
    return received <= discard_bound;
  };
  // Appends to a buffer whose growth is taken from the bodies' memory first.
  auto append = [&](BodyBuffer& to, const char* data, size_t n) {
    const size_t need = to.size() + n + api::kBodyPadding;
    if (to.capacity() < need) {
      const size_t grown = std::max(need, std::min(to.capacity() * 2, limit + api::kBodyPadding));
      const size_t old_capacity = to.capacity();
      if (!hold.take(grown - old_capacity) || !to.reserve(grown)) {
        stop = BodyProblem::no_memory;
        return false;
      }
      // Pages are rounded up: what the mapping has beyond `grown` is held too.
      if (!hold.take(to.capacity() - grown)) {
        stop = BodyProblem::no_memory;
        return false;
      }
    }
    to.append(data, n);
    return true;
  };
  bool read_ok;
  if (!multipart) {
    // A body that gives its length is sized for it at once (never beyond the limit).
    const size_t first = std::min(announced, limit);
    if (first > 0 &&
        !(hold.take(first + api::kBodyPadding) && body.reserve(first + api::kBodyPadding) &&
          hold.take(body.capacity() - (first + api::kBodyPadding)))) {
      stop = BodyProblem::no_memory;
      read_ok = false;
    } else {
      read_ok = reader([&](const char* data, size_t n) {
        if (!count(n)) return false;
        if (over_limit) return true;
        return append(body, data, n);
      });
    }
  } else {
    BodyBuffer* current = nullptr;
    // Part headers cost their names and types; bounded so that thousands of parts with long
    // names cannot add up to what a body may not.
    constexpr size_t kMaxPartHeaderBytes = 8 * 1024;
    read_ok = reader(
        [&](const httplib::MultipartFormData& part) {
          if (received_parts.size() >= limits.max_parts) {
            stop = BodyProblem::too_many_parts;
            return false;
          }
          const size_t header_bytes =
              part.name.size() + part.filename.size() + part.content_type.size();
          if (header_bytes > kMaxPartHeaderBytes) {
            stop = BodyProblem::long_part_header;
            return false;
          }
          if (!count(header_bytes) || !hold.take(header_bytes + 64)) {
            if (stop == BodyProblem::none) stop = BodyProblem::no_memory;
            return false;
          }
          auto [it, inserted] = received_parts.emplace(part.name, BodyBuffer());
          if (!inserted) {
            stop = BodyProblem::duplicate_part;
            return false;
          }
          current = &it->second;
          return true;
        },
        [&](const char* data, size_t n) {
          if (!count(n)) return false;
          if (over_limit) return true;
          return append(*current, data, n);
        });
  }
  if (stop != BodyProblem::none) return refused(stop);
  if (over_limit || res.status == 413) return refused(BodyProblem::too_large);
  if (!read_ok) {
    if (const GuardedStream* stream = current_stream(); stream && stream->body_timed_out())
      return refused(BodyProblem::timed_out);
    return refused(multipart ? BodyProblem::malformed_multipart : BodyProblem::unreadable);
  }
  ReceivedBody result;
  if (multipart) {
    auto scene_part = received_parts.find("scene");
    if (scene_part == received_parts.end()) return refused(BodyProblem::no_scene_part);
    body = std::move(scene_part->second);
    received_parts.erase(scene_part);
    if (body.capacity() < body.size() + api::kBodyPadding) {
      const size_t old_capacity = body.capacity();
      if (!hold.take(body.size() + api::kBodyPadding - old_capacity) ||
          !body.reserve(body.size() + api::kBodyPadding))
        return refused(BodyProblem::too_large);
    }
    // Moved, not copied: every object naming a part shares its one buffer.
    for (auto& [name, bytes] : received_parts) {
      auto owner = std::make_shared<const BodyBuffer>(std::move(bytes));
      const std::string_view view = owner->view();
      result.parts.emplace(name, SharedBytes(std::move(owner), view));
    }
  }
  result.scene = std::move(body);
  return result;
}

}  // namespace lightcast::server
