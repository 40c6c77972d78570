#pragma once
// A bounded, thread-safe LRU of default selections. The default choice depends only on the
// sides (the limits only decide whether the sides are valid, which is checked before any
// lookup), so a hit returns exactly what select_default would compute.

#include <cstddef>
#include <cstdint>
#include <list>
#include <mutex>
#include <optional>
#include <unordered_map>
#include <utility>
#include <vector>

#include "qp/core/types.h"

namespace qp {

/// Counters of a SelectionCache, read together under its lock.
struct SelectionCacheStats {
  std::uint64_t hits = 0;
  std::uint64_t misses = 0;     ///< lookups that found nothing (only counted while enabled)
  std::uint64_t evictions = 0;  ///< entries dropped to stay within the capacity
  std::size_t size = 0;         ///< entries held now
  std::size_t capacity = 0;     ///< 0 = the cache is off
};

/// Least-recently-used map sides -> default PatternChoice, at most `capacity` entries. Every
/// member may be called from any number of threads at once (one mutex; the work under it is
/// a hash lookup and a list splice).
class SelectionCache {
 public:
  static constexpr std::size_t kDefaultCapacity = 4096;

  /// `capacity` 0 turns the cache off: lookups miss without counting, inserts are ignored.
  explicit SelectionCache(std::size_t capacity = kDefaultCapacity);

  /// The cached choice for `sides`, marking it most recently used; counts a hit or a miss.
  std::optional<PatternChoice> find(const std::vector<int>& sides);
  /// Stores (or refreshes) the choice for `sides`, evicting the least recently used entry
  /// when full.
  void insert(const std::vector<int>& sides, const PatternChoice& choice);
  /// Changes the capacity, evicting as needed; 0 turns the cache off and empties it.
  void set_capacity(std::size_t capacity);
  /// Drops every entry (counters are kept).
  void clear();
  SelectionCacheStats stats() const;

 private:
  struct Hash {
    std::size_t operator()(const std::vector<int>& v) const noexcept;
  };
  using Entry = std::pair<std::vector<int>, PatternChoice>;

  void evict_to(std::size_t capacity);  // requires mutex_

  mutable std::mutex mutex_;
  std::size_t capacity_;
  std::list<Entry> lru_;  ///< most recently used first
  std::unordered_map<std::vector<int>, std::list<Entry>::iterator, Hash> index_;
  SelectionCacheStats counters_;
};

}  // namespace qp
