// The searches' priority queue where keys are integer costs that each edge
// raises by at least 1 and at most span - 1 (Dijkstra over the table's
// primitives, whose cost_ms > 0 the verifier checks): a ring of buckets, one
// per key value (Dial 1969). Items leave in (key, item) order, as from the
// binary heap it stands in for: a bucket is sorted when it becomes the
// front, and no item can join it then (every key pushed afterwards exceeds
// the front's). Push is O(1) and pop O(1) but for that sort of a few items
// and the empty buckets stepped over; a binary heap moves 32-byte items
// through log2(n) levels on both. The buckets keep their capacity: after a
// search as large, a search allocates nothing. Standard library only.
#pragma once

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace excov::detail {

template <class Item>  // ordered by operator<, which breaks ties between equal keys
class BucketQueue {
 public:
  // Empty, for keys from `first` on that stay below the front's key +
  // `span` (span >= 2: the largest edge cost + 1).
  void reset(std::uint32_t span, std::uint64_t first = 0) {
    const std::size_t n = std::bit_ceil(std::size_t{span});
    if (ring_.size() < n) ring_.resize(n);
    for (auto& b : ring_) b.clear();
    mask_ = ring_.size() - 1;
    front_ = first;
    next_ = 0;
    sorted_ = false;
    size_ = 0;
  }
  // Precondition: front key <= key < front key + span, and key > front key
  // once the front has been popped from.
  void push(std::uint64_t key, const Item& item) {
    ring_[key & mask_].push_back(item);
    ++size_;
  }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  // The least (key, item); precondition: !empty().
  std::pair<std::uint64_t, Item> pop() {
    for (;;) {
      std::vector<Item>& b = ring_[front_ & mask_];
      if (next_ < b.size()) {
        if (!sorted_) {
          std::sort(b.begin(), b.end());
          sorted_ = true;
        }
        --size_;
        return {front_, b[next_++]};
      }
      b.clear();
      next_ = 0;
      sorted_ = false;
      ++front_;
    }
  }
  [[nodiscard]] std::size_t bytes() const {
    std::size_t n = ring_.capacity() * sizeof(std::vector<Item>);
    for (const auto& b : ring_) n += b.capacity() * sizeof(Item);
    return n;
  }

 private:
  std::vector<std::vector<Item>> ring_;
  std::size_t mask_ = 0;
  std::uint64_t front_ = 0;  // the front bucket's key
  std::size_t next_ = 0;     // its next item
  bool sorted_ = false;      // it has been sorted
  std::size_t size_ = 0;
};

}  // namespace excov::detail
