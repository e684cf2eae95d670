// I(s) kept between replans. I(s) reads only the map's labels at the
// state's frustum voxels, so a cached value stays exact until one of those
// labels changes. The owner says where the map may have changed
// (`invalidate`: a VoxelMap lists the blocks whose labels changed), and
// every entry whose frustum may hold a voxel of that region (its box meets
// it, and so does a cell of its FrustumFootprints) becomes an upper bound
// on I(s), or is dropped when one of its frustum voxels changed in a way
// that may raise I(s) (opened); the rest are reused. Goal selection re-evaluates most
// candidates each replan while the MAV's scans change the map only near it,
// so most of its I(s) calls (the planner's largest cost) become lookups.
// An entry is I(s) itself or an upper bound on it (a floored evaluation
// that stopped early); both depend on the same labels.
//
// Layout: one word per state id of the planner's StateIndex; an
// invalidation visits only the ids of the index's blocks near the change.
// Standard library only.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "excov/planner/frustum_footprint.hpp"
#include "excov/planner/state_index.hpp"
#include "excov/runtime/tables.hpp"

namespace excov {

class GainCache {
 public:
  GainCache(const Tables& tables, StateIndex& index);

  [[nodiscard]] const StateIndex& index() const { return *index_; }

  // What is known of I(s): its value, or (exact false) an upper bound, as
  // information_gain_above answers at or below its floor. By the state's
  // id in index(), or by the state.
  struct Known {
    std::uint32_t value;
    bool exact;
  };
  [[nodiscard]] std::optional<Known> find(std::uint32_t id) const {
    if (id >= values_.size() || values_[id] == kNone) return std::nullopt;
    return Known{values_[id] & ~kAtMost, (values_[id] & kAtMost) == 0};
  }
  [[nodiscard]] std::optional<Known> find(LatticeState s) const { return find(index_->find(s)); }
  void store(std::uint32_t id, std::uint32_t gain) { set(id, gain & ~kAtMost); }
  // I(s) <= bound.
  void store_at_most(std::uint32_t id, std::uint32_t bound) { set(id, (bound & ~kAtMost) | kAtMost); }
  void store(LatticeState s, std::uint32_t gain) { store(index_->id_of(s), gain); }
  void store_at_most(LatticeState s, std::uint32_t bound) { store_at_most(index_->id_of(s), bound); }

  // The map's labels may have changed inside `changed`, and the voxels
  // `opened` (in key order, inside `changed`) may have stopped being
  // occupied or become unknown (LabelChanges). An entry whose frustum holds
  // an opened voxel (FrustumFootprints::reads, exact) is dropped; one that
  // may read `changed` otherwise is kept as an upper bound: there voxels
  // only turned known or occupied, which counts fewer unknown voxels and
  // hides more, so I(s) can only have fallen. `opened` is searched only for
  // the entries meeting `changed`, and only within their frustum box's x
  // range.
  void invalidate(std::span<const KeyBox> changed, std::span<const VoxelKey> opened);
  // Any change inside `changed`: every entry that may read it is dropped.
  void invalidate(std::span<const KeyBox> changed);
  void invalidate(const KeyBox& changed) { invalidate(std::span<const KeyBox>(&changed, 1)); }

  [[nodiscard]] std::size_t size() const { return live_; }
  [[nodiscard]] std::size_t bytes() const { return values_.capacity() * sizeof(std::uint32_t) + footprints_.bytes(); }

 private:
  static constexpr std::uint32_t kAtMost = 1u << 31;  // above any frustum's voxel count
  static constexpr std::uint32_t kNone = ~0u;         // nothing known (kAtMost with every value bit: no real entry)
  void set(std::uint32_t id, std::uint32_t word) {
    if (id >= values_.size()) values_.resize(std::max<std::size_t>(std::size_t{id} + 1, index_->size()), kNone);
    live_ += values_[id] == kNone;
    values_[id] = word;
  }
  // act(id, its state, its frustum box) for each entry that may read a
  // changed box (its frustum box meets it, and a cell of its footprint);
  // true drops it.
  template <class Act>
  void visit_reading(std::span<const KeyBox> changed, Act act);

  const Tables* tables_;
  StateIndex* index_;
  FrustumFootprints footprints_;
  KeyBox reach_{};  // the hull of every yaw's frustum box (offsets)
  std::vector<std::uint32_t> values_;  // by id: I(s), with kAtMost an upper bound; kNone nothing
  std::size_t live_ = 0;
};

}  // namespace excov
