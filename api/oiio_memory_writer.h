// OpenImageIO's writers into memory (api/image_encoder.cpp), for the encoders inside api/ only:
// OpenImageIO is a private dependency of lightcast_api, so this header is not for other targets.
#pragma once

#include <OpenImageIO/imageio.h>

#include <cstddef>
#include <string>

namespace lightcast::api::detail {

// One image written by the OIIO plugin `plugin` ("jpeg", "tiff", "openexr") into memory from
// `pixels` of `type` (converted to the spec's per-channel formats), into a string reserved at
// `file_bound` bytes (an upper bound of the file, which memory admission counted).
// `rows_per_write`: rows handed over per write_scanlines call (0: a few MB worth; -1: the whole
// image in one write_image call, for tests). Throws std::runtime_error when the writer fails.
std::string write_with_oiio(const char* plugin, const OIIO::ImageSpec& spec, OIIO::TypeDesc type,
                            const void* pixels, size_t file_bound, int rows_per_write);

}  // namespace lightcast::api::detail
