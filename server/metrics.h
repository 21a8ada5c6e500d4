// The Prometheus metrics of GET /metrics, kept with prometheus-cpp's registry (thread-safe
// counters and histograms) and written in its text exposition format.
#pragma once

#include <memory>
#include <string>
#include <string_view>

namespace prometheus {
class Registry;
}

namespace lightcast {
class ByteBudgetCache;
}

namespace lightcast::server {

class Metrics {
 public:
  Metrics();
  ~Metrics();

  // One finished HTTP request. `route` is the matched route ("/v1/render"), or "unmatched" so
  // that random paths cannot blow up the label set.
  // Labels from fixed sets, whatever the client sends: a known method or "other"; a status.
  static std::string method_label(std::string_view method);
  static std::string status_label(int status);

  void request(const std::string& route, const std::string& method, int status, double seconds,
               size_t bytes_in, size_t bytes_out);
  void shaded(size_t pixels, size_t samples, size_t vertices, size_t triangles);
  void rejected(const std::string& reason);  // overloaded, draining, deadline

  // The exposition text; gauges of the moment are passed in.
  // `store`: the geometry store's cache, whose series are added (lightcast_store_*).
  std::string text(size_t in_flight, size_t queue_depth, size_t workers, size_t queue_capacity,
                   bool ready, const ByteBudgetCache* store = nullptr);

 private:
  struct Families;
  std::shared_ptr<prometheus::Registry> registry_;
  std::unique_ptr<Families> families_;
};

}  // namespace lightcast::server
