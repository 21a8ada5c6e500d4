#include "server/accept.h"

#include <algorithm>
#include <cctype>

#include "api/image_encoder.h"
#include "api/pass_encoder.h"
#include "api/requests.h"

namespace lightcast::server {
namespace {

bool is_space(char c) {
  return c == ' ' || c == '\t';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

// RFC 9110 token characters (tchar).
bool is_token(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) ||
                    std::string_view("!#$%&'*+-.^_`|~").find(c) != std::string_view::npos;
    if (!ok) return false;
  }
  return true;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// qvalue = ( "0" [ "." 0*3DIGIT ] ) / ( "1" [ "." 0*3("0") ] ), in thousandths; nullopt if not.
std::optional<int> qvalue(std::string_view s) {
  if (s.empty() || (s[0] != '0' && s[0] != '1')) return std::nullopt;
  int value = (s[0] - '0') * 1000;
  if (s.size() == 1) return value;
  if (s[1] != '.' || s.size() > 5) return std::nullopt;
  int scale = 100;
  for (char c : s.substr(2)) {
    if (c < '0' || c > '9') return std::nullopt;
    value += (c - '0') * scale;
    scale /= 10;
  }
  if (value > 1000) return std::nullopt;  // 1.001 and up
  return value;
}

// Splits on `sep` outside quoted strings (a parameter value may be a quoted string with commas).
std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> parts;
  bool quoted = false;
  size_t start = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (quoted && s[i] == '\\') {
      ++i;
    } else if (s[i] == '"') {
      quoted = !quoted;
    } else if (!quoted && s[i] == sep) {
      parts.push_back(s.substr(start, i - start));
      start = i + 1;
    }
  }
  parts.push_back(s.substr(start));
  return parts;
}

std::optional<MediaRange> parse_range(std::string_view element) {
  const auto params = split(element, ';');
  const std::string_view range = trim(params[0]);
  const size_t slash = range.find('/');
  if (slash == std::string_view::npos) return std::nullopt;
  MediaRange r;
  r.type = lower(range.substr(0, slash));
  r.subtype = lower(range.substr(slash + 1));
  if (!is_token(r.type) || !is_token(r.subtype)) return std::nullopt;
  if (r.type == "*" && r.subtype != "*") return std::nullopt;  // "*/png" is no media range
  for (size_t i = 1; i < params.size(); ++i) {
    const std::string_view p = trim(params[i]);
    const size_t eq = p.find('=');
    if (eq == std::string_view::npos) continue;
    if (lower(trim(p.substr(0, eq))) != "q") continue;  // a media type parameter: ignored
    const auto q = qvalue(trim(p.substr(eq + 1)));
    if (!q) return std::nullopt;
    r.weight = *q;
    break;  // what follows the weight are accept extensions
  }
  return r;
}

}  // namespace

std::vector<MediaRange> parse_accept(std::string_view accept) {
  std::vector<MediaRange> ranges;
  for (std::string_view element : split(accept, ',')) {
    if (trim(element).empty()) continue;  // "a, , b": empty list elements are allowed
    if (auto r = parse_range(element)) ranges.push_back(std::move(*r));
  }
  return ranges;
}

namespace {

// The weight of the most specific range matching `media_type`, and that specificity (0 */*,
// 1 type/*, 2 type/subtype; -1 when none matches).
std::pair<int, int> match(const std::vector<MediaRange>& ranges, std::string_view media_type) {
  const size_t slash = media_type.find('/');
  const std::string_view type = media_type.substr(0, slash);
  const std::string_view subtype =
      slash == std::string_view::npos ? std::string_view() : media_type.substr(slash + 1);
  int best_specificity = -1, weight = 0;
  for (const MediaRange& r : ranges) {
    int specificity;
    if (r.type == "*")
      specificity = 0;
    else if (r.type != type)
      continue;
    else if (r.subtype == "*")
      specificity = 1;
    else if (r.subtype != subtype)
      continue;
    else
      specificity = 2;
    if (specificity > best_specificity) {
      best_specificity = specificity;
      weight = r.weight;
    } else if (specificity == best_specificity) {
      weight = std::max(weight, r.weight);
    }
  }
  return {weight, best_specificity};
}

}  // namespace

int accept_weight(const std::vector<MediaRange>& ranges, std::string_view media_type) {
  if (ranges.empty()) return 1000;
  return match(ranges, media_type).first;
}

std::optional<size_t> negotiate(std::string_view accept, std::span<const std::string> offered) {
  const std::vector<MediaRange> ranges = parse_accept(accept);
  if (ranges.empty()) return offered.empty() ? std::nullopt : std::optional<size_t>(0);
  std::optional<size_t> best;
  std::pair<int, int> best_match{0, -1};
  for (size_t i = 0; i < offered.size(); ++i) {
    const auto m = match(ranges, offered[i]);
    // The highest weight; of equal weights, the type the client named over one a wildcard
    // let in (a browser's "image/webp,image/*,*/*;q=0.8" asks for WebP); then our order.
    if (m.first > 0 && m > best_match) best = i, best_match = m;
  }
  return best;
}

std::variant<ImageFormat, api::ApiError> choose_image_format(std::string_view accept,
                                                             const OutputSettings& output,
                                                             const ImageSettings& image) {
  static constexpr ImageFormat kPreference[] = {
      ImageFormat::png, ImageFormat::webp, ImageFormat::jpeg, ImageFormat::tiff, ImageFormat::exr};
  std::vector<ImageFormat> formats;
  std::vector<std::string> types;
  for (ImageFormat f : kPreference) {
    // An animation is an animated PNG (api/apng_writer.h).
    if (output.animated && f != ImageFormat::png) continue;
    const OutputSettings candidate = api::with_default_format(output, f);
    if (api::output_problem(candidate, image) || api::check_passes(candidate)) continue;
    formats.push_back(f);
    types.push_back(api::content_type(f));
  }
  if (auto i = negotiate(accept, types)) return formats[*i];
  std::string can;
  for (const std::string& t : types) can += (can.empty() ? "" : ", ") + t;
  return api::ApiError{406, "not_acceptable",
                       "the Accept header (\"" + std::string(trim(accept)) +
                           "\") allows none of the types this render can be answered in: " + can +
                           " (or give output.format, which is answered whatever Accept says)",
                       ""};
}

}  // namespace lightcast::server
