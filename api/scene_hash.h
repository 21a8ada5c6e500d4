// A fingerprint of a parsed scene, for HTTP ETags: two requests that parse to the same scene
// (whatever their whitespace, key order, number spelling, defaults written out or left out,
// arrays or base64) get the same hash, and any change that can change the answer changes it.
#pragma once

#include <string>

#include "core/scene.h"

namespace lightcast::api {

// 128-bit XXH3 over every field of the scene, salted with `salt` (the server passes its version
// and the answer kind, so that a new release or another endpoint never reuses an old tag).
// Returned as 32 hex digits. Checks for cancellation while it hashes large buffers (throws
// Cancelled, core/cancellation.h).
std::string scene_hash(const Scene& scene, const std::string& salt);

}  // namespace lightcast::api
