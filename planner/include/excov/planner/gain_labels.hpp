// The labels I(s) reads, kept dense over every frustum box of a state in
// the flight volume, so that an I(s) query reads them in place instead of
// first gathering its frustum's box from the map (a copy of tens of
// kilobytes a query, about a third of the query's time).
//
// The grid holds what GainView's gather gives (the map's cells, unknown
// outside the flight volume read as free) over the volume grown by every
// yaw's frustum box, in 16^3 blocks; each yaw gets a copy of its YawFrame
// whose dense index points into the grid's layout, and the query is the
// runtime's own core on it (information_gain_of_cells): the same answer as
// information_gain_above through the view, by construction and by test.
// A block is copied when a query first needs it and again after its
// invalidation (`invalidate`, the contract of GainCache and GainBound):
// the grid never reads stale. A state whose box leaves the grid, a map
// whose key range does not hold it, or every state when the grid would
// pass kMaxBytes (an unbounded volume), is answered by
// information_gain_above as before. Ask it always of the same map through
// the same volume. Standard library only.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "excov/planner/detail/stale_blocks.hpp"
#include "excov/planner/gain_view.hpp"
#include "excov/runtime/lattice_state.hpp"
#include "excov/runtime/occupancy_map.hpp"
#include "excov/runtime/queries.hpp"
#include "excov/runtime/tables.hpp"
#include "excov/runtime/voxel_key.hpp"

namespace excov {

class GainLabels {
 public:
  static constexpr std::int32_t kBlockShift = detail::StaleBlocks::kVoxelShift;  // 16^3 voxels a block
  static constexpr std::int64_t kMaxBytes = std::int64_t{1} << 27;

  GainLabels(const Tables& t, const KeyBox& volume) : tables_(&t) {
    KeyBox reach{{0, 0, 0}, {0, 0, 0}};
    for (std::size_t y = 0; y < t.yaw_count(); ++y) reach = reach.hull(t.yaw(YawBin(static_cast<std::uint16_t>(y))).box);
    const std::int64_t vmin[3] = {volume.min.x, volume.min.y, volume.min.z}, vmax[3] = {volume.max.x, volume.max.y, volume.max.z};
    const std::int64_t rmin[3] = {reach.min.x, reach.min.y, reach.min.z}, rmax[3] = {reach.max.x, reach.max.y, reach.max.z};
    const std::int64_t kmin[3] = {kKeyRange.min.x, kKeyRange.min.y, kKeyRange.min.z},
                       kmax[3] = {kKeyRange.max.x, kKeyRange.max.y, kKeyRange.max.z};
    std::int64_t lo[3], n[3], bytes = 1;
    for (int a = 0; a < 3; ++a) {
      lo[a] = (vmin[a] + rmin[a]) >> kBlockShift;
      n[a] = ((vmax[a] + rmax[a]) >> kBlockShift) - lo[a] + 1;
      if (n[a] < 1) return;  // an empty volume
      if ((lo[a] << kBlockShift) < kmin[a] || ((lo[a] + n[a]) << kBlockShift) - 1 > kmax[a]) return;  // past the keys
      bytes *= n[a] << kBlockShift;
      if (bytes > kMaxBytes) return;
    }
    const VoxelKey block_lo{static_cast<std::int32_t>(lo[0]), static_cast<std::int32_t>(lo[1]), static_cast<std::int32_t>(lo[2])};
    const VoxelKey blocks_n{static_cast<std::int32_t>(n[0]), static_cast<std::int32_t>(n[1]), static_cast<std::int32_t>(n[2])};
    origin_ = {block_lo.x << kBlockShift, block_lo.y << kBlockShift, block_lo.z << kBlockShift};
    size_ = {blocks_n.x << kBlockShift, blocks_n.y << kBlockShift, blocks_n.z << kBlockShift};
    grid_.assign(static_cast<std::size_t>(bytes), 0);
    blocks_ = detail::StaleBlocks(block_lo, blocks_n);
    // Each yaw's voxels at their offsets in the grid from the box's corner.
    index_.resize(t.yaw_count());
    frames_.resize(t.yaw_count());
    for (std::size_t y = 0; y < t.yaw_count(); ++y) {
      const YawFrame& f = t.yaw(YawBin(static_cast<std::uint16_t>(y)));
      std::vector<std::uint32_t>& idx = index_[y];
      idx.reserve(f.dense_index.size());
      const std::uint32_t sx = static_cast<std::uint32_t>(f.size_x), sxy = sx * static_cast<std::uint32_t>(f.size_y);
      for (const std::uint32_t i : f.dense_index) {
        const std::uint32_t z = i / sxy, yy = i % sxy / sx, x = i % sx;
        idx.push_back(static_cast<std::uint32_t>(offset(static_cast<std::int32_t>(x), static_cast<std::int32_t>(yy),
                                                        static_cast<std::int32_t>(z))));
      }
      frames_[y] = f;
      frames_[y].dense_index = idx;
    }
  }
  GainLabels(const GainLabels&) = delete;
  GainLabels& operator=(const GainLabels&) = delete;

  // information_gain_above(view, tables, s, floor, scratch), the same
  // answer and errors.
  template <OccupancyMap M>
  Result<std::uint32_t> gain_above(const GainView<M>& view, LatticeState s, std::uint32_t floor, QueryScratch& scratch) {
    const Tables& t = *tables_;
    if (grid_.empty() || !t.valid(s.yaw) || view.voxel_size_um() != t.voxel_size_um())
      return information_gain_above(view, t, s, floor, scratch);
    const KeyBox& b = t.yaw(s.yaw).box;
    const VoxelKey lo = s.position + b.min, hi = s.position + b.max;
    const KeyBox range = view.key_range();
    if (!inside(lo) || !inside(hi) || !kKeyRange.contains(s.position) || !range.contains(s.position) ||
        !range.contains(lo) || !range.contains(hi) || !range.contains(origin_) ||
        !range.contains(origin_ + size_ + VoxelKey{-1, -1, -1}))
      return information_gain_above(view, t, s, floor, scratch);
    blocks_.bring_up_to_date(detail::StaleBlocks::block_of_voxel(lo), detail::StaleBlocks::block_of_voxel(hi),
                             [&](VoxelKey block) { copy(view, block); });
    const std::uint8_t* cells = grid_.data() + offset(lo.x - origin_.x, lo.y - origin_.y, lo.z - origin_.z);
    return information_gain_of_cells(t, frames_[s.yaw.value()], cells, floor, scratch);
  }

  // The map's labels may have changed inside these boxes.
  void invalidate(std::span<const KeyBox> changed) { blocks_.invalidate(changed); }
  void invalidate(const KeyBox& changed) { invalidate(std::span<const KeyBox>(&changed, 1)); }

  // False when the grid was not made (the volume too large or empty): every
  // query then gathers.
  [[nodiscard]] bool dense() const { return !grid_.empty(); }
  // Blocks copied and not invalidated since.
  [[nodiscard]] std::size_t blocks() const { return blocks_.fresh(); }
  [[nodiscard]] std::size_t bytes() const {
    std::size_t n = grid_.capacity() + blocks_.bytes() + frames_.capacity() * sizeof(YawFrame);
    for (const auto& i : index_) n += i.capacity() * sizeof(std::uint32_t);
    return n;
  }

 private:
  static constexpr std::int32_t kBlock = 1 << kBlockShift;
  [[nodiscard]] bool inside(VoxelKey k) const {
    return k.x >= origin_.x && k.y >= origin_.y && k.z >= origin_.z && k.x < origin_.x + size_.x &&
           k.y < origin_.y + size_.y && k.z < origin_.z + size_.z;
  }
  // Grid index of (x, y, z) from its origin, x fastest.
  [[nodiscard]] std::size_t offset(std::int32_t x, std::int32_t y, std::int32_t z) const {
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(size_.y) + static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(size_.x) +
           static_cast<std::size_t>(x);
  }
  template <OccupancyMap M>
  void copy(const GainView<M>& view, VoxelKey block) {
    const VoxelKey k0{block.x << kBlockShift, block.y << kBlockShift, block.z << kBlockShift};
    view.gather({k0, k0 + VoxelKey{kBlock - 1, kBlock - 1, kBlock - 1}}, scratch_.data());
    const std::uint8_t* from = scratch_.data();
    for (std::int32_t z = 0; z < kBlock; ++z)
      for (std::int32_t y = 0; y < kBlock; ++y, from += kBlock)
        std::copy_n(from, kBlock, grid_.data() + offset(k0.x - origin_.x, k0.y - origin_.y + y, k0.z - origin_.z + z));
  }

  const Tables* tables_;
  VoxelKey origin_{}, size_{};      // voxels, whole blocks
  std::vector<std::uint8_t> grid_;  // the cells, x fastest, over origin_ .. origin_ + size_ - 1
  detail::StaleBlocks blocks_;      // blocks not copied since their last invalidation
  std::vector<std::vector<std::uint32_t>> index_;  // per yaw: its voxels' offsets from its box's corner
  std::vector<YawFrame> frames_;                   // per yaw: its frame with index_ for its dense index
  std::array<std::uint8_t, std::size_t{kBlock} * kBlock * kBlock> scratch_{};
};

}  // namespace excov
