// A hash map from lattice states to 32-bit values in one flat array (open
// addressing, linear probing from detail::local_slot, so the states of a
// 4^3 cube sit in neighbouring slots), for GainCache: goal selection looks
// up every candidate it settles (10,000 a replan late on the office), and
// every scan's invalidation passes over all entries, which a node-based
// std::unordered_map makes a pointer chase each. An erased entry leaves a
// tombstone (erasing while iterating keeps the iteration's order); the
// table is rebuilt when live entries and tombstones fill half of it.
// Values must stay below kErased. Standard library only.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <vector>

#include "excov/planner/lattice.hpp"

namespace excov::detail {

class FlatStateMap {
 public:
  struct Entry {
    LatticeState first;
    std::uint32_t second;  // the value; kEmpty and kErased mark free slots
  };
  static constexpr std::uint32_t kEmpty = ~0u, kErased = ~0u - 1;

  // Iterates the live entries in slot order (as visit_meeting needs).
  class iterator {
   public:
    using iterator_category = std::forward_iterator_tag;
    using difference_type = std::ptrdiff_t;
    using value_type = Entry;
    using pointer = Entry*;
    using reference = Entry&;
    iterator(Entry* at, Entry* end) : at_(at), end_(end) { skip(); }
    Entry& operator*() const { return *at_; }
    Entry* operator->() const { return at_; }
    iterator& operator++() {
      ++at_;
      skip();
      return *this;
    }
    bool operator==(const iterator& o) const { return at_ == o.at_; }

   private:
    friend class FlatStateMap;
    void skip() {
      while (at_ != end_ && at_->second >= kErased) ++at_;
    }
    Entry* at_;
    Entry* end_;
  };
  iterator begin() { return {slots_.data(), slots_.data() + slots_.size()}; }
  iterator end() { return {slots_.data() + slots_.size(), slots_.data() + slots_.size()}; }
  // Erases the entry at `it`; returns the next.
  iterator erase(iterator it) {
    it.at_->second = kErased;
    --size_;
    ++erased_;
    return ++it;
  }

  [[nodiscard]] const Entry* find(const LatticeState& s) const {
    if (slots_.empty()) return nullptr;
    for (std::size_t i = local_slot(s, mask());; i = (i + 1) & mask()) {
      const Entry& e = slots_[i];
      if (e.second == kEmpty) return nullptr;
      if (e.second != kErased && e.first == s) return &e;
    }
  }
  // Sets s's value (value < kErased), inserting s if new.
  void assign(const LatticeState& s, std::uint32_t value) {
    if (2 * (size_ + erased_ + 1) > slots_.size()) rebuild();
    std::size_t i = local_slot(s, mask()), tomb = slots_.size();
    for (;; i = (i + 1) & mask()) {
      Entry& e = slots_[i];
      if (e.second == kEmpty) break;
      if (e.second == kErased) {
        if (tomb == slots_.size()) tomb = i;
      } else if (e.first == s) {
        e.second = value;
        return;
      }
    }
    if (tomb != slots_.size()) {
      i = tomb;
      --erased_;
    }
    slots_[i] = {s, value};
    ++size_;
  }
  void clear() {
    slots_.clear();
    size_ = erased_ = 0;
  }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] std::size_t bytes() const { return slots_.capacity() * sizeof(Entry); }

 private:
  [[nodiscard]] std::size_t mask() const { return slots_.size() - 1; }
  // Twice the slots when live entries fill a quarter, else the same number
  // without the tombstones.
  void rebuild() {
    std::vector<Entry> old(std::max<std::size_t>(std::size_t{1} << 12, 4 * (size_ + 1) > slots_.size() ? 2 * slots_.size() : slots_.size()),
                           Entry{{}, kEmpty});
    old.swap(slots_);
    size_ = erased_ = 0;
    for (const Entry& e : old)
      if (e.second < kErased) {
        std::size_t i = local_slot(e.first, mask());
        while (slots_[i].second != kEmpty) i = (i + 1) & mask();
        slots_[i] = e;
        ++size_;
      }
  }

  std::vector<Entry> slots_;
  std::size_t size_ = 0, erased_ = 0;
};

}  // namespace excov::detail
