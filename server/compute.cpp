#include "server/compute.h"

#include <httplib.h>

#include <variant>

#include "api/scene_hash.h"
#include "lightcast/version.h"
#include "server/accept.h"
#include "server/admission.h"
#include "server/body_memory.h"
#include "server/http_headers.h"
#include "server/log.h"
#include "server/metrics.h"
#include "server/request_body.h"
#include "server/server_timing.h"
#include "server/service.h"
#include "server/vertex_accept.h"

namespace lightcast::server {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

Computed compute_answer(ComputeKind kind, std::string_view body, const api::FileParts& parts,
                        const api::Limits& limits, const std::string& if_none_match,
                        api::GeometryStore* store, StageTimes* times, std::string_view accept) {
  Computed computed;
  if (kind == ComputeKind::upload) {
    if (!store || store->cache().budget() == 0) {
      computed.answer = api::error_answer(
          {404, "not_found", "this server has no geometry store (--store-bytes 0)", ""});
      return computed;
    }
    auto uploaded = api::upload_geometry(body, true, parts, limits, *store);
    if (auto* error = std::get_if<api::ApiError>(&uploaded)) {
      computed.answer = api::error_answer(std::move(*error));
      return computed;
    }
    const api::Upload& up = std::get<api::Upload>(uploaded);
    computed.answer.status = up.created ? 201 : 200;
    computed.answer.body = api::stored_geometry_json(*up.stored);
    computed.location = "/v1/meshes/" + up.stored->id;
    return computed;
  }
  const api::Work work = kind == ComputeKind::render          ? api::Work::render
                         : kind == ComputeKind::vertex_colors ? api::Work::vertex_colors
                                                              : api::Work::validate;
  api::RequestBody request{body, true, &parts, work};
  request.store = store;
  const VertexAccept accepted = vertex_accept(accept);
  if (kind == ComputeKind::vertex_colors) request.vertex_format = accepted.format;
  if (kind == ComputeKind::validate) {
    computed.answer = api::validate_request(request, limits, times);
    return computed;
  }
  auto parsed = api::parse_request(request, limits, times);
  if (auto* error = std::get_if<api::ApiError>(&parsed)) {
    computed.answer = api::error_answer(std::move(*error));
    return computed;
  }
  Scene& scene = std::get<Scene>(parsed);
  switch (kind) {
    case ComputeKind::render: {
      // Without output.format, Accept chooses; the scene then holds the format chosen, which
      // the ETag hashes (the same scene as PNG and as WebP are two representations).
      // An explicit output.format is answered whatever Accept says.
      if (!scene.output.format_given) {
        auto format = choose_image_format(accept, scene.output, scene.image);
        if (auto* error = std::get_if<api::ApiError>(&format)) {
          computed.answer = api::error_answer(std::move(*error));
          return computed;
        }
        scene.output = api::with_default_format(scene.output, std::get<ImageFormat>(format));
      }
      computed.etag = render_etag(scene);
      if (etag_matches(if_none_match, computed.etag)) {
        computed.not_modified = true;
        return computed;
      }
      computed.answer = api::render_scene(scene, std::nullopt, nullptr, store, times);
      break;
    }
    case ComputeKind::vertex_colors:
      if (!accepted.acceptable && !scene.vertex_format_given) {
        computed.answer = api::error_answer(
            {406, "not_acceptable",
             "Accept allows neither application/json nor model/gltf-binary, the per-vertex "
             "answer's formats (or give vertex_output.format)",
             ""});
        break;
      }
      computed.answer = api::vertex_colors_scene(scene, store, times);
      break;
    case ComputeKind::validate:
    case ComputeKind::upload:
      break;  // answered above
  }
  return computed;
}

std::string render_etag(const Scene& scene) {
  static const std::string seed = std::string("lightcast ") + kVersion + " render";
  std::string etag = "\"";
  etag += api::scene_hash(scene, seed);
  etag += '"';
  return etag;
}

void Service::compute(ComputeKind kind, const httplib::Request& req, httplib::Response& res,
                      const httplib::ContentReader& reader) {
  // Every answer says where its time went, refusals and errors too. `total` ends here, once the
  // answer is made: its sending comes after the header that reports it.
  const auto start = Clock::now();
  StageTimes times;
  run_pipeline(kind, req, res, reader, start, times);
  // A render's and a per-vertex answer's representation depend on Accept (when the scene does
  // not name the format): every answer of these routes says so, 304s and refusals included, as
  // a cache must key all of them.
  if (kind == ComputeKind::render || kind == ComputeKind::vertex_colors) add_vary(res, "Accept");
  times.add(Stage::total, ms_since(start));
  res.set_header("Server-Timing", server_timing(times));
}

void Service::run_pipeline(ComputeKind kind, const httplib::Request& req, httplib::Response& res,
                           const httplib::ContentReader& reader, Clock::time_point start,
                           StageTimes& times) {
  const auto deadline = start + config_.deadline;
  if (stopping_) return refuse_draining(res);
  if (!req.is_multipart_form_data() && !is_json(req.get_header_value("Content-Type"))) {
    res.set_header("Connection", "close");  // the body is not read: the connection cannot go on
    return send_error(res, 415, "unsupported_media_type",
                      "Content-Type \"" + req.get_header_value("Content-Type") +
                          "\" is not accepted; send application/json (curl: -H 'Content-Type: "
                          "application/json') or multipart/form-data");
  }
  BodyMemory::Hold hold(*body_memory_);  // what the body holds, until the answer is made
  auto stage_start = Clock::now();
  const ReceivedBody body =
      read_request_body(req, res, reader, {config_.max_body_bytes, config_.max_parts}, hold);
  times.add(Stage::read, ms_since(stage_start));
  if (body.problem != BodyProblem::none) return refuse_body(res, body.problem);

  // Only now, with the whole body here, does the request take (or wait for) a worker.
  if (stopping_) return refuse_draining(res);
  Admission::Ticket ticket;
  stage_start = Clock::now();
  const Admission::Outcome admitted = admission_->enter(deadline, ticket);
  times.add(Stage::queue, ms_since(stage_start));
  switch (admitted) {
    case Admission::Outcome::admitted:
      break;
    case Admission::Outcome::draining:
      return refuse_draining(res);
    case Admission::Outcome::overloaded:
    case Admission::Outcome::timed_out:
      metrics_->rejected("overloaded");
      res.set_header("Retry-After", "1");
      res.set_header("Connection", "close");
      return send_error(res, 503, "overloaded",
                        "every worker is busy and the queue is full; retry after a second");
  }
  try {
    run_compute(kind, req, res, body.scene.view(), body.parts, deadline, times);
  } catch (const std::bad_alloc&) {
    // The cost estimate let through what memory could not hold right now: the server's state,
    // not the request, so it may succeed later or elsewhere.
    metrics_->rejected("out_of_memory");
    res.set_header("Retry-After", "1");
    send_error(res, 503, "overloaded",
               "the server ran out of memory for this request; retry later or on another replica");
  } catch (const std::exception& e) {
    log_.write(LogLevel::error, "internal_error",
               {{"request_id", log_string(res.get_header_value("X-Request-Id"))},
                {"message", log_string(e.what())}});
    send_error(res, 500, "internal_error",
               "the server failed on this request (a bug: its log names the request id)");
  }
}

void Service::refuse_draining(httplib::Response& res) {
  metrics_->rejected("draining");
  res.set_header("Retry-After", "5");
  res.set_header("Connection", "close");
  send_error(res, 503, "overloaded", "the server is shutting down; try another replica");
}

void Service::refuse_body(httplib::Response& res, BodyProblem problem) {
  if (problem == BodyProblem::none) return;
  // A body not read to its end leaves the connection unusable; only a body without its scene
  // part was read whole.
  if (problem != BodyProblem::no_scene_part) res.set_header("Connection", "close");
  switch (problem) {
    case BodyProblem::none:
      break;  // returned above
    case BodyProblem::too_large:
      return send_error(
          res, 413, "too_large",
          "the body is over the limit of " + std::to_string(config_.max_body_bytes) + " bytes");
    case BodyProblem::no_memory:
      metrics_->rejected("body_memory");
      res.set_header("Retry-After", "1");
      return send_error(res, 503, "overloaded",
                        "the server holds as many request bodies as it may (" +
                            std::to_string(body_memory_->capacity()) +
                            " bytes together); retry after a second");
    case BodyProblem::too_many_parts:
      return send_error(
          res, 413, "too_large",
          "a multipart body may have at most " + std::to_string(config_.max_parts) + " parts");
    case BodyProblem::duplicate_part:
      return send_error(res, 400, "malformed_multipart", "a multipart part name appears twice");
    case BodyProblem::long_part_header:
      return send_error(res, 400, "malformed_multipart",
                        "a multipart part's name, file name and type are over 8192 bytes");
    case BodyProblem::timed_out:
      return send_error(
          res, 408, "request_timeout",
          "the body did not arrive within " + std::to_string(config_.body_timeout.count()) +
              " ms (or paused longer than " + std::to_string(config_.read_timeout.count()) + " s)");
    case BodyProblem::unreadable:
      return send_error(res, 400, "bad_request", "the body could not be read");
    case BodyProblem::malformed_multipart:
      return send_error(res, 400, "malformed_multipart",
                        "the multipart/form-data body is malformed");
    case BodyProblem::no_scene_part:
      return send_error(res, 400, "malformed_multipart",
                        "a multipart request needs a part named \"scene\" holding the scene JSON");
  }
}

void Service::run_compute(ComputeKind kind, const httplib::Request& req, httplib::Response& res,
                          std::string_view body, const api::FileParts& parts,
                          Clock::time_point deadline, StageTimes& times) {
  const std::string if_none_match = req.get_header_value("If-None-Match");
  // Several Accept fields are one list (RFC 9110, section 5.3).
  std::string accept;
  for (size_t i = 0, n = req.get_header_value_count("Accept"); i < n; ++i)
    accept += (i ? ", " : "") + req.get_header_value("Accept", i);
  Computed computed;
  // `times` is written on the arena's threads and read here only after run() has returned.
  const bool finished = arena_->run(*deadlines_, deadline, [&] {
    computed = compute_answer(kind, body, parts, config_.limits, if_none_match, store_.get(),
                              &times, accept);
  });

  if (!finished) {
    metrics_->rejected("deadline");
    return send_error(res, 504, "deadline_exceeded",
                      "the request took longer than the server's deadline of " +
                          std::to_string(config_.deadline.count()) + " ms and was abandoned");
  }
  if (!computed.etag.empty()) res.set_header("ETag", computed.etag);
  if (computed.not_modified) {
    res.status = 304;
    return;
  }
  api::Answer& answer = computed.answer;
  if (!computed.location.empty()) {  // an upload: 201 Created, or 200 when already stored
    res.status = answer.status;
    res.set_header("Location", computed.location);
    move_content(res, std::move(answer.body), "application/json");
    return;
  }
  if (!answer.ok()) {
    if (answer.status >= 500 && answer.status != 503 && answer.status != 504) {
      log_.write(LogLevel::error, "internal_error",
                 {{"request_id", log_string(res.get_header_value("X-Request-Id"))},
                  {"message", log_string(answer.internal_detail)}});
    }
    res.status = answer.status;
    move_content(res, std::move(answer.body), "application/json");
    return;
  }
  metrics_->shaded(answer.pixels, answer.samples, answer.vertices, answer.triangles);
  res.status = 200;
  send_body(res, std::move(answer.body), answer.content_type);
}

}  // namespace lightcast::server
