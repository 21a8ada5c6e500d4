// Configured limits on what one request may ask for. The server sets them from its configuration,
// the CLI uses the defaults; the parser refuses anything over them before allocating for it, and
// request_cost.h holds a request to max_request_memory.
#pragma once

#include <cstddef>

namespace lightcast::api {

struct Limits {
  size_t max_lights = 64;
  int max_width = 16384;
  int max_height = 16384;
  size_t max_pixels = size_t{64} << 20;  // width * height
  int max_samples = 64;
  size_t max_vertices = size_t{20} << 20;   // input vertices per request, all objects together
  size_t max_triangles = size_t{20} << 20;  // triangles per request, after tessellation
  size_t max_objects = 4096;
  // Several views in one request (views, turntable): how many, and their pixels together (each
  // view's image within max_pixels too; the memory of each is admitted by cost as well).
  size_t max_views = 360;
  size_t max_view_pixels = size_t{256} << 20;
  // What one request may make, all its buffers together (the parsed body, loaded files,
  // tessellated and faceted vertices, normals, BVH, image and samples, answer), estimated before
  // anything is allocated; over it: 413 too_large. The default lets two workers compute at once
  // in a 4 GiB container with room for the bodies being received and the process itself.
  size_t max_request_memory = size_t{1536} << 20;
};

}  // namespace lightcast::api
