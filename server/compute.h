// The compute routes (POST /v1/render, /v1/vertex-colors, /v1/validate). A request's pipeline is
// Service::compute (compute.cpp): its body (request_body.h), a worker (Admission), then
// compute_answer() in the ComputeArena under the request's deadline, then the HTTP answer.
#pragma once

#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <chrono>
#include <string>
#include <string_view>

#include "api/file_parts.h"
#include "api/limits.h"
#include "api/requests.h"
#include "core/cancellation.h"
#include "core/scene.h"
#include "core/stage_times.h"
#include "server/deadline_watch.h"

namespace lightcast::server {

enum class ComputeKind { render, vertex_colors, validate, upload };

// What compute_answer() came to.
struct Computed {
  api::Answer answer;         // unset when not_modified
  std::string etag;           // a render's ETag (quoted), once its scene is parsed
  bool not_modified = false;  // If-None-Match named the ETag: nothing was rendered
  std::string location;       // an upload's Location (answer.status 201 or 200)
};

// Parses the scene in `body`, hashes it for a render's ETag and computes the answer, on the calling
// thread. kBodyPadding readable bytes must follow `body` (a ReceivedBody's scene has them). Throws
// Cancelled (the deadline) and what memory cannot hold (std::bad_alloc). `store`: what refs
// name and where derived data is cached; uploads go into it. `times` (when given) gets the
// stages it ran, as far as it got when it throws. `accept`: the request's Accept value, which
// chooses a render's format when the scene gives no output.format (server/accept.h; the ETag
// then names the format chosen), and a vertex-colors answer's when its scene gives none
// (server/vertex_accept.h: 406 when it refuses both).
Computed compute_answer(ComputeKind kind, std::string_view body, const api::FileParts& parts,
                        const api::Limits& limits, const std::string& if_none_match,
                        api::GeometryStore* store = nullptr, StageTimes* times = nullptr,
                        std::string_view accept = {});

// A render's ETag: the scene's hash, seeded with the version, since another version may render the
// same scene differently.
std::string render_etag(const Scene& scene);

// Every request computes in one fixed arena, so that concurrent requests share the cores
// instead of oversubscribing them; each runs under a TBB context its deadline can cancel.
class ComputeArena {
 public:
  explicit ComputeArena(unsigned threads) : arena_(static_cast<int>(threads)) {}

  // Runs `f` in the arena; false when the deadline cancelled it (its result is then garbage).
  // Exceptions other than cancellation come out of here, after the watch has let go.
  template <class F>
  bool run(DeadlineWatch& watch, std::chrono::steady_clock::time_point deadline, F&& f) {
    bool cancelled = false;
    arena_.execute([&] {
      tbb::task_group_context context;
      DeadlineWatch::Registration registration(watch, &context, deadline);
      tbb::task_group group(context);
      try {
        // The status, not the context: wait() resets a cancelled context before it returns.
        cancelled = group.run_and_wait([&] { f(); }) == tbb::task_group_status::canceled;
      } catch (const Cancelled&) {
        cancelled = true;
      }
    });
    return !cancelled;
  }

 private:
  tbb::task_arena arena_;
};

}  // namespace lightcast::server
