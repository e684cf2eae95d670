// Which 16^3-voxel blocks of a dense copy kept from the map are out of
// date: every block until its owner first brings it up to date, and again
// after an invalidation that meets it. GainBound (unknown voxels per cell)
// and GainLabels (the labels) keep their copies by it, with the contract
// of GainCache: every change of the map's labels is passed to invalidate.
// Standard library only.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "excov/runtime/voxel_key.hpp"

namespace excov::detail {

class StaleBlocks {
 public:
  static constexpr std::int32_t kVoxelShift = 4;  // 16^3 voxels a block

  StaleBlocks() = default;
  // Blocks [lo, lo + n), all out of date.
  StaleBlocks(VoxelKey lo, VoxelKey n)
      : lo_(lo), n_(n), stale_(static_cast<std::size_t>(n.x) * static_cast<std::size_t>(n.y) * static_cast<std::size_t>(n.z), 1),
        count_(stale_.size()) {}

  static VoxelKey block_of_voxel(VoxelKey k) { return {k.x >> kVoxelShift, k.y >> kVoxelShift, k.z >> kVoxelShift}; }

  // The blocks meeting these voxel boxes are out of date.
  void invalidate(std::span<const KeyBox> changed) {
    if (stale_.empty()) return;
    const VoxelKey last = lo_ + n_ + VoxelKey{-1, -1, -1};
    for (const KeyBox& r : changed) {
      const VoxelKey a = block_of_voxel(r.min), b = block_of_voxel(r.max);
      const VoxelKey lo{std::max(a.x, lo_.x), std::max(a.y, lo_.y), std::max(a.z, lo_.z)};
      const VoxelKey hi{std::min(b.x, last.x), std::min(b.y, last.y), std::min(b.z, last.z)};
      for (std::int32_t z = lo.z; z <= hi.z; ++z)
        for (std::int32_t y = lo.y; y <= hi.y; ++y)
          for (std::int32_t x = lo.x; x <= hi.x; ++x) {
            std::uint8_t& st = stale_[index({x, y, z})];
            count_ += st == 0;
            st = 1;
          }
    }
  }

  // update(block) for each out-of-date block of [b0, b1] (blocks inside
  // the range), which is then up to date.
  template <class Update>
  void bring_up_to_date(VoxelKey b0, VoxelKey b1, Update update) {
    if (count_ == 0) return;
    for (std::int32_t z = b0.z; z <= b1.z; ++z)
      for (std::int32_t y = b0.y; y <= b1.y; ++y)
        for (std::int32_t x = b0.x; x <= b1.x; ++x) {
          std::uint8_t& st = stale_[index({x, y, z})];
          if (!st) continue;
          update(VoxelKey{x, y, z});
          st = 0;
          --count_;
        }
  }

  // Blocks up to date.
  [[nodiscard]] std::size_t fresh() const { return stale_.size() - count_; }
  [[nodiscard]] std::size_t bytes() const { return stale_.capacity(); }

 private:
  [[nodiscard]] std::size_t index(VoxelKey b) const {
    return (static_cast<std::size_t>(b.z - lo_.z) * static_cast<std::size_t>(n_.y) + static_cast<std::size_t>(b.y - lo_.y)) *
               static_cast<std::size_t>(n_.x) +
           static_cast<std::size_t>(b.x - lo_.x);
  }

  VoxelKey lo_{}, n_{};
  std::vector<std::uint8_t> stale_;  // per block, x fastest
  std::size_t count_ = 0;            // blocks out of date
};

}  // namespace excov::detail
