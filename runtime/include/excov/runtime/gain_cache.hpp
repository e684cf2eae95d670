// I(s) kept between replans. I(s) reads only the map's labels inside the
// state's frustum box (position + Tables::yaw(s.yaw).box), so a cached value
// stays exact until a label in that box changes. The owner says where the
// map may have changed (`invalidate`: a VoxelMap lists the blocks whose
// labels changed), and every entry whose box meets that region is dropped;
// the rest are reused. Goal selection re-evaluates most
// candidates each replan while the MAV's scans change the map only near it,
// so most of its I(s) calls (the planner's largest cost) become lookups.
// Standard library only.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

#include "excov/runtime/lattice.hpp"
#include "excov/runtime/tables.hpp"

namespace excov {

class GainCache {
 public:
  explicit GainCache(const Tables& tables) : tables_(&tables) {}

  [[nodiscard]] std::optional<std::uint32_t> find(LatticeState s) const {
    const auto it = gains_.find(s);
    if (it == gains_.end()) return std::nullopt;
    return it->second;
  }
  void store(LatticeState s, std::uint32_t gain) { gains_[s] = gain; }

  // The map's labels may have changed inside `changed`: drop every entry
  // whose frustum box meets one of its boxes (one pass over the entries).
  void invalidate(std::span<const KeyBox> changed) {
    if (changed.empty() || gains_.empty()) return;
    KeyBox all = changed.front();
    for (const KeyBox& c : changed) all = {min(all.min, c.min), max(all.max, c.max)};
    for (auto it = gains_.begin(); it != gains_.end();) {
      const KeyBox& b = tables_->yaw(it->first.yaw).box;
      const KeyBox f{it->first.position + b.min, it->first.position + b.max};
      bool meets = false;
      if (overlap(f, all))
        for (const KeyBox& c : changed)
          if ((meets = overlap(f, c))) break;
      it = meets ? gains_.erase(it) : std::next(it);
    }
  }
  void invalidate(const KeyBox& changed) { invalidate(std::span<const KeyBox>(&changed, 1)); }
  void clear() { gains_.clear(); }

  [[nodiscard]] std::size_t size() const { return gains_.size(); }
  [[nodiscard]] std::size_t bytes() const {
    return gains_.size() * (sizeof(LatticeState) + sizeof(std::uint32_t) + 2 * sizeof(void*)) + gains_.bucket_count() * sizeof(void*);
  }

 private:
  static VoxelKey min(VoxelKey a, VoxelKey b) { return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; }
  static VoxelKey max(VoxelKey a, VoxelKey b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }
  static bool overlap(const KeyBox& a, const KeyBox& b) {
    return a.min.x <= b.max.x && a.max.x >= b.min.x && a.min.y <= b.max.y && a.max.y >= b.min.y && a.min.z <= b.max.z &&
           a.max.z >= b.min.z;
  }
  const Tables* tables_;
  std::unordered_map<LatticeState, std::uint32_t> gains_;
};

}  // namespace excov
