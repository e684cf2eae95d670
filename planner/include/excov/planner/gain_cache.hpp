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
// Standard library only.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "excov/planner/detail/erase_meeting.hpp"
#include "excov/planner/detail/flat_state_map.hpp"
#include "excov/planner/frustum_footprint.hpp"
#include "excov/planner/lattice.hpp"
#include "excov/runtime/tables.hpp"

namespace excov {

class GainCache {
 public:
  explicit GainCache(const Tables& tables) : tables_(&tables), footprints_(tables) {}

  // What is known of I(s): its value, or (exact false) an upper bound, as
  // information_gain_above answers at or below its floor.
  struct Known {
    std::uint32_t value;
    bool exact;
  };
  [[nodiscard]] std::optional<Known> find(LatticeState s) const {
    const auto* e = gains_.find(s);
    if (!e) return std::nullopt;
    return Known{e->second & ~kAtMost, (e->second & kAtMost) == 0};
  }
  void store(LatticeState s, std::uint32_t gain) { gains_.assign(s, gain & ~kAtMost); }
  // I(s) <= bound.
  void store_at_most(LatticeState s, std::uint32_t bound) { gains_.assign(s, (bound & ~kAtMost) | kAtMost); }

  // The map's labels may have changed inside `changed`, and the voxels
  // `opened` (in key order, inside `changed`) may have stopped being
  // occupied or become unknown (LabelChanges). An entry whose frustum holds
  // an opened voxel (FrustumFootprints::reads, exact) is dropped; one that
  // may read `changed` otherwise is kept as an upper bound: there voxels
  // only turned known or occupied, which counts fewer unknown voxels and
  // hides more, so I(s) can only have fallen. One pass over the entries;
  // `opened` is searched only for those meeting `changed`, and only within
  // their frustum box's x range.
  void invalidate(std::span<const KeyBox> changed, std::span<const VoxelKey> opened) {
    visit_reading(changed, [&](auto& entry, const KeyBox& f) {
      const auto first = std::lower_bound(opened.begin(), opened.end(), VoxelKey{f.min.x, kKeyRange.min.y, kKeyRange.min.z});
      for (auto v = first; v != opened.end() && v->x <= f.max.x; ++v)
        if (f.contains(*v) && footprints_.reads(entry.first, *v)) return true;  // drop
      entry.second |= kAtMost;
      return false;
    });
  }
  // Any change inside `changed`: every entry that may read it is dropped.
  void invalidate(std::span<const KeyBox> changed) {
    visit_reading(changed, [](const auto&, const KeyBox&) { return true; });
  }
  void invalidate(const KeyBox& changed) { invalidate(std::span<const KeyBox>(&changed, 1)); }
  void clear() { gains_.clear(); }

  [[nodiscard]] std::size_t size() const { return gains_.size(); }
  [[nodiscard]] std::size_t bytes() const {
    return gains_.bytes() + footprints_.bytes();
  }

 private:
  static constexpr std::uint32_t kAtMost = 1u << 31;  // above any frustum's voxel count
  // Values are I(s) <= |V_psi| (far below 2^30: a frustum's voxels fit in
  // memory), so with kAtMost they stay below FlatStateMap's markers.
  static_assert((kAtMost | ((1u << 30) - 1)) < detail::FlatStateMap::kErased);
  // act(entry, frustum box) for each entry that may read a changed box (its
  // frustum box meets it, and a cell of its footprint); true erases it.
  template <class Act>
  void visit_reading(std::span<const KeyBox> changed, Act act) {
    const auto box_of = [&](LatticeState st) {
      const KeyBox& b = tables_->yaw(st.yaw).box;
      return KeyBox{st.position + b.min, st.position + b.max};
    };
    const auto reads = [&](LatticeState st, const KeyBox& c) { return footprints_.may_meet(st, c); };
    detail::visit_meeting(gains_, changed, box_of, reads, act);
  }
  const Tables* tables_;
  FrustumFootprints footprints_;
  detail::FlatStateMap gains_;  // values below kErased: a frustum's voxel count, with kAtMost
};

}  // namespace excov
