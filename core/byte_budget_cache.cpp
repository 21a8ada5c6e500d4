#include "core/byte_budget_cache.h"

#include <chrono>

#include "core/cancellation.h"

namespace lightcast {

CacheKindStats& ByteBudgetCache::kind_of(const std::string& key) {
  return kinds_[key.substr(0, key.find(':'))];
}

void ByteBudgetCache::remove(Lru::iterator it) {
  CacheKindStats& k = kind_of(it->key);
  k.bytes -= it->bytes;
  k.entries -= 1;
  bytes_ -= it->bytes;
  index_.erase(it->key);
  lru_.erase(it);
}

void ByteBudgetCache::evict_until_fits(size_t incoming) {
  while (!lru_.empty() && bytes_ + incoming > budget_) {
    auto last = std::prev(lru_.end());
    kind_of(last->key).evictions += 1;
    remove(last);
  }
}

std::shared_ptr<const void> ByteBudgetCache::find_erased(const std::string& key, bool count) {
  std::lock_guard lock(mutex_);
  const auto it = index_.find(key);
  if (it == index_.end()) {
    if (count) kind_of(key).misses += 1;
    return nullptr;
  }
  if (count) {
    kind_of(key).hits += 1;
    lru_.splice(lru_.begin(), lru_, it->second);
  }
  return it->second->value;
}

bool ByteBudgetCache::put_erased(const std::string& key, std::shared_ptr<const void> value,
                                 size_t bytes) {
  std::lock_guard lock(mutex_);
  if (const auto it = index_.find(key); it != index_.end()) remove(it->second);
  if (bytes > budget_) return false;
  evict_until_fits(bytes);
  lru_.push_front(Entry{key, std::move(value), bytes});
  index_[key] = lru_.begin();
  CacheKindStats& k = kind_of(key);
  k.bytes += bytes;
  k.entries += 1;
  bytes_ += bytes;
  return true;
}

std::shared_ptr<const void> ByteBudgetCache::get_or_build_erased(
    const std::string& key,
    const std::function<std::pair<std::shared_ptr<const void>, size_t>()>& build, bool* hit) {
  {
    std::unique_lock lock(mutex_);
    for (;;) {
      if (const auto it = index_.find(key); it != index_.end()) {
        kind_of(key).hits += 1;
        lru_.splice(lru_.begin(), lru_, it->second);
        if (hit) *hit = true;
        return it->second->value;
      }
      if (!building_.count(key)) break;
      // Another request builds it: wait, but not past this request's own deadline. If that
      // build failed (or was too large to keep), this caller builds it itself.
      built_.wait_for(lock, std::chrono::milliseconds(kWaitSliceMs));
      lock.unlock();
      throw_if_cancelled();
      lock.lock();
    }
    kind_of(key).misses += 1;
    building_.insert(key);
  }
  if (hit) *hit = false;
  std::pair<std::shared_ptr<const void>, size_t> made;
  try {
    made = build();
  } catch (...) {
    std::lock_guard lock(mutex_);
    building_.erase(key);
    built_.notify_all();
    throw;
  }
  std::lock_guard lock(mutex_);
  building_.erase(key);
  if (made.second <= budget_) {
    if (const auto it = index_.find(key); it != index_.end()) remove(it->second);
    evict_until_fits(made.second);
    lru_.push_front(Entry{key, made.first, made.second});
    index_[key] = lru_.begin();
    CacheKindStats& k = kind_of(key);
    k.bytes += made.second;
    k.entries += 1;
    bytes_ += made.second;
  }
  built_.notify_all();
  return made.first;
}

bool ByteBudgetCache::erase(const std::string& key) {
  std::lock_guard lock(mutex_);
  const auto it = index_.find(key);
  if (it == index_.end()) return false;
  remove(it->second);
  return true;
}

void ByteBudgetCache::clear() {
  std::lock_guard lock(mutex_);
  while (!lru_.empty()) remove(lru_.begin());
}

CacheKindStats ByteBudgetCache::stats(const std::string& kind) const {
  std::lock_guard lock(mutex_);
  const auto it = kinds_.find(kind);
  return it == kinds_.end() ? CacheKindStats{} : it->second;
}

size_t ByteBudgetCache::bytes() const {
  std::lock_guard lock(mutex_);
  return bytes_;
}

}  // namespace lightcast
