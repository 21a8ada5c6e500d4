// Configured limits on what one request may ask for. The server sets them from its configuration;
// the parser refuses anything over them before allocating for it.
#pragma once

#include <cstddef>

namespace lightcast {

struct Limits {
  size_t max_lights = 64;
  int max_width = 16384;
  int max_height = 16384;
  size_t max_pixels = size_t{64} << 20;  // width * height
  int max_samples = 64;
  size_t max_vertices = size_t{20} << 20;   // input vertices per request, all objects together
  size_t max_triangles = size_t{20} << 20;  // triangles per request, after tessellation
  size_t max_objects = 4096;
};

}  // namespace lightcast
