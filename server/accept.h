// Content negotiation by the Accept header (RFC 9110, section 12.5.1): which of the media types
// the server can produce the client prefers. For POST /v1/render without output.format.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "api/api_error.h"
#include "core/scene.h"

namespace lightcast::server {

// One media range of an Accept value: type and subtype in lower case ("*" for a wildcard),
// weight in thousandths (q=0.5 is 500; no q is 1000).
struct MediaRange {
  std::string type, subtype;
  int weight = 1000;
};

// The media ranges of an Accept value, in order. Elements that are not a media range, or whose
// q is not a qvalue (0 to 1 with at most three decimals), are skipped; media type parameters
// and accept extensions are ignored (no type lightcast answers has parameters).
std::vector<MediaRange> parse_accept(std::string_view accept);

// The weight the ranges give `media_type` (lower case "type/subtype"): that of the most specific
// range matching it (type/subtype over type/* over */*; of equally specific ones the highest), 0
// when none matches. Ranges from an empty Accept value (none, or none valid) are taken as */*.
int accept_weight(const std::vector<MediaRange>& ranges, std::string_view media_type);

// Of `offered` (media types in the server's order of preference), the index of the one the
// client prefers: the highest weight; of equal weights, one named by its own range over one only
// a wildcard matches (then type/* over */*), then the earlier; nullopt when every weight is 0
// ("not acceptable"). An Accept value without a valid range accepts anything (the first).
std::optional<size_t> negotiate(std::string_view accept, std::span<const std::string> offered);

// The image format of a render whose scene gives no output.format: of png, webp, jpeg, tiff,
// exr (that order of preference, png first as without Accept) those that can carry the
// request's output settings (its bit_depth, color_space; webp's size limit), the one `accept`
// prefers. 406 not_acceptable, naming what was asked for and what could be answered, when
// `accept` allows none of them.
std::variant<ImageFormat, api::ApiError> choose_image_format(std::string_view accept,
                                                             const OutputSettings& output,
                                                             const ImageSettings& image);

}  // namespace lightcast::server
