// Reading a compute request's body: a plain JSON body, or a multipart/form-data body of a "scene"
// part and model file parts. It is read before the request waits for a worker, so that a slow
// upload holds a connection thread but no worker; what bodies hold together is bounded
// (BodyMemory), and so is each body, as it arrives (chunked or compressed bodies have no usable
// length: what is counted is what the HTTP library hands over, decompressed).
#pragma once

#include <cstddef>

#include "api/file_parts.h"
#include "server/body_buffer.h"
#include "server/body_memory.h"

namespace httplib {
struct Request;
struct Response;
class ContentReader;
}  // namespace httplib

namespace lightcast::server {

// Why a body was not taken; each has its own answer (Service::refuse_body, compute.cpp).
enum class BodyProblem {
  none,
  too_large,            // over the limit: announced, received, or decompressed
  no_memory,            // all bodies together would hold more than BodyMemory allows
  too_many_parts,       // more multipart parts than the limit
  duplicate_part,       // a multipart part name twice
  long_part_header,     // a part's name, file name and type together over 8 KiB
  timed_out,            // the body did not arrive in time (GuardedStream)
  unreadable,           // a plain body that could not be read
  malformed_multipart,  // a multipart body that could not be parsed
  no_scene_part,        // a multipart body without the part "scene"
};

struct BodyLimits {
  size_t max_bytes = 0;  // a body, decompressed (multipart: its parts and their headers)
  size_t max_parts = 0;  // parts of a multipart body
};

struct ReceivedBody {
  BodyProblem problem = BodyProblem::none;
  // The scene JSON (the plain body, or the "scene" part), with api::kBodyPadding bytes of capacity
  // beyond its size so that the parser reads it in place.
  BodyBuffer scene;
  api::FileParts parts;  // every other multipart part
};

// Reads the body through `reader`. What its buffers take is taken through `hold`, which the caller
// keeps for as long as the body is used. `res` only for the status cpp-httplib sets when the body
// is over its own payload limit.
ReceivedBody read_request_body(const httplib::Request& req, const httplib::Response& res,
                               const httplib::ContentReader& reader, const BodyLimits& limits,
                               BodyMemory::Hold& hold);

}  // namespace lightcast::server
