#pragma once
/// \file
/// An exact, bounded memo of a pure function of N doubles (internal): a value is found only for
/// a key equal to a stored one **bit for bit** (so -0.0 and 0.0, or neighbouring doubles, are
/// different keys), which makes a memoised answer the very bits the function would compute
/// again. It holds at most `capacity` entries: once full, it is emptied before the next entry
/// (memory stays bounded; answers stay exact). Not thread-safe: one planning call owns one (the
/// planners keep all state on the call's stack).

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <unordered_map>

namespace hrmplan::detail {

template <int N, class Value>
class BitMemo {
 public:
  using Key = std::array<double, N>;

  explicit BitMemo(std::size_t capacity = 4096) : capacity_(capacity) { map_.reserve(capacity < 4096 ? capacity : 4096); }

  /// The stored value of `k` (bitwise equal key), or null.
  const Value* find(const Key& k) const {
    const auto it = map_.find(Bits(k));
    return it == map_.end() ? nullptr : &it->second;
  }

  /// Stores v under k (replacing an equal key's); empties the memo first when it is full.
  /// A capacity of 0 stores nothing.
  void put(const Key& k, const Value& v) {
    if (capacity_ == 0) return;
    if (map_.size() >= capacity_) map_.clear();
    map_[Bits(k)] = v;
  }

  std::size_t size() const { return map_.size(); }
  std::size_t capacity() const { return capacity_; }

 private:
  /// The key's bit patterns.
  struct Bits {
    std::array<std::uint64_t, N> w;
    explicit Bits(const Key& k) { std::memcpy(w.data(), k.data(), sizeof(w)); }
    bool operator==(const Bits& o) const { return w == o.w; }
  };
  struct Hash {
    std::size_t operator()(const Bits& b) const {
      std::uint64_t h = 0x9e3779b97f4a7c15ull;
      for (std::uint64_t x : b.w) {
        h ^= x + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
        h *= 0xff51afd7ed558ccdull;
        h ^= h >> 33;
      }
      return std::size_t(h);
    }
  };
  std::size_t capacity_;
  std::unordered_map<Bits, Value, Hash> map_;
};

}  // namespace hrmplan::detail
