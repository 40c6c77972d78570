#include "qp/core/select/selection_cache.h"

namespace qp {

std::size_t SelectionCache::Hash::operator()(const std::vector<int>& v) const noexcept {
  // FNV-1a over the side counts.
  std::uint64_t h = 1469598103934665603ULL;
  for (int x : v) {
    h ^= static_cast<std::uint32_t>(x);
    h *= 1099511628211ULL;
  }
  return static_cast<std::size_t>(h ^ (h >> 32));
}

SelectionCache::SelectionCache(std::size_t capacity) : capacity_(capacity) {}

std::optional<PatternChoice> SelectionCache::find(const std::vector<int>& sides) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (capacity_ == 0) return std::nullopt;
  auto it = index_.find(sides);
  if (it == index_.end()) {
    ++counters_.misses;
    return std::nullopt;
  }
  ++counters_.hits;
  lru_.splice(lru_.begin(), lru_, it->second);
  return it->second->second;
}

void SelectionCache::insert(const std::vector<int>& sides, const PatternChoice& choice) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (capacity_ == 0) return;
  auto it = index_.find(sides);
  if (it != index_.end()) {
    it->second->second = choice;
    lru_.splice(lru_.begin(), lru_, it->second);
    return;
  }
  evict_to(capacity_ - 1);
  lru_.emplace_front(sides, choice);
  index_.emplace(sides, lru_.begin());
}

void SelectionCache::set_capacity(std::size_t capacity) {
  std::lock_guard<std::mutex> lock(mutex_);
  capacity_ = capacity;
  evict_to(capacity);
}

void SelectionCache::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  index_.clear();
  lru_.clear();
}

SelectionCacheStats SelectionCache::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  SelectionCacheStats s = counters_;
  s.size = lru_.size();
  s.capacity = capacity_;
  return s;
}

void SelectionCache::evict_to(std::size_t capacity) {
  while (lru_.size() > capacity) {
    index_.erase(lru_.back().first);
    lru_.pop_back();
    ++counters_.evictions;
  }
}

}  // namespace qp
