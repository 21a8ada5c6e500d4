// A multipart/mixed body (RFC 2046 section 5.1.3): the answer to a request with several views,
// one part per view in order.
#pragma once

#include <string>
#include <vector>

namespace lightcast::api {

struct MixedPart {
  std::string content_type;
  std::string filename;  // Content-Disposition: inline; filename="..."
  std::string body;
};

// The body of `parts`, each part headed by Content-Type, Content-Disposition (inline, its file
// name) and X-Lightcast-View (its index), with a boundary that occurs in no part's body;
// `boundary` gets it (for the answer's Content-Type, multipart/mixed; boundary=...). The
// boundary depends only on the bodies, so the same answer is the same bytes.
std::string multipart_mixed(const std::vector<MixedPart>& parts, std::string& boundary);

}  // namespace lightcast::api
