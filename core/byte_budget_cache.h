// A thread-safe LRU of immutable values under one byte budget: the geometry store and the data
// derived from it (shaded meshes, loaded models, visibility) share it, so that one flag bounds
// them all. Values are shared_ptr<const T>: evicting an entry drops the cache's reference only,
// so what a request in flight holds stays valid until it lets go. Two callers asking for the
// same missing key build it once: the second waits for the first.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>

namespace lightcast {

// What a kind of entry has done; `kind` is the key's prefix up to its first ':'.
struct CacheKindStats {
  size_t bytes = 0, entries = 0;
  size_t hits = 0, misses = 0, evictions = 0;
};

class ByteBudgetCache {
 public:
  explicit ByteBudgetCache(size_t budget_bytes) : budget_(budget_bytes) {}

  size_t budget() const { return budget_; }

  // The value under `key` (nullptr if absent or of another type), counted as a hit or a miss
  // of its kind; a hit makes it the most recently used.
  template <class T>
  std::shared_ptr<const T> find(const std::string& key) {
    return std::static_pointer_cast<const T>(find_erased(key, true));
  }
  // As find(), without counting or touching: for metadata reads (GET /v1/meshes/<id>).
  template <class T>
  std::shared_ptr<const T> peek(const std::string& key) {
    return std::static_pointer_cast<const T>(find_erased(key, false));
  }

  // Stores `value` of `bytes` under `key` (replacing what was there), evicting the least
  // recently used entries to make room. False (nothing stored) when bytes exceed the budget.
  template <class T>
  bool put(const std::string& key, std::shared_ptr<const T> value, size_t bytes) {
    return put_erased(key, std::move(value), bytes);
  }

  // The value under `key`, or `build()`'s (a pair: shared_ptr<const T>, its bytes) stored
  // under it. Concurrent callers for one key wait for one build; if that build throws, its
  // caller gets the exception and one waiter builds again. `hit` says which it was. A value
  // over the budget is returned but not kept.
  template <class T, class Build>
  std::shared_ptr<const T> get_or_build(const std::string& key, Build&& build,
                                        bool* hit = nullptr) {
    return std::static_pointer_cast<const T>(get_or_build_erased(
        key,
        [&]() -> std::pair<std::shared_ptr<const void>, size_t> {
          auto [value, bytes] = build();
          return {std::shared_ptr<const void>(std::move(value)), bytes};
        },
        hit));
  }

  // Removes `key`; false if it was not there.
  bool erase(const std::string& key);
  // Every entry of every kind.
  void clear();

  CacheKindStats stats(const std::string& kind) const;
  size_t bytes() const;

  // How long a caller waiting for another's build sleeps between checks of its own
  // cancellation (core/cancellation.h): a waiter past its deadline stops waiting.
  static constexpr int kWaitSliceMs = 10;

 private:
  struct Entry {
    std::string key;
    std::shared_ptr<const void> value;
    size_t bytes;
  };
  using Lru = std::list<Entry>;  // front: most recently used

  std::shared_ptr<const void> find_erased(const std::string& key, bool count);
  bool put_erased(const std::string& key, std::shared_ptr<const void> value, size_t bytes);
  std::shared_ptr<const void> get_or_build_erased(
      const std::string& key,
      const std::function<std::pair<std::shared_ptr<const void>, size_t>()>& build, bool* hit);
  void evict_until_fits(size_t incoming);  // with mutex_ held
  void remove(Lru::iterator it);           // with mutex_ held
  CacheKindStats& kind_of(const std::string& key);

  const size_t budget_;
  mutable std::mutex mutex_;
  std::condition_variable built_;
  Lru lru_;
  std::unordered_map<std::string, Lru::iterator> index_;
  std::unordered_set<std::string> building_;  // keys being built
  std::unordered_map<std::string, CacheKindStats> kinds_;
  size_t bytes_ = 0;
};

}  // namespace lightcast
