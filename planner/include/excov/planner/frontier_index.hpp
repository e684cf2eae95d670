// Where the frontier voxels are (known free, inside the flight volume, with
// an unknown face neighbour inside it), per 16^3 block of the map as a
// summed-volume table of their count, so that "is there a frontier voxel in
// this box?" costs a few lookups per block instead of a pass over the box's
// voxels and their neighbours (near_frontier in goal_selection.hpp, the
// reference it must equal).
//
// Goal selection asks it once per settled position: late in an
// exploration, the search settles most of the known space, and the direct
// test was the largest part of a replan. Blocks are counted when first
// needed and dropped where the map may have changed (`invalidate`, the
// contract of GainCache); a block's count reads its neighbours one voxel
// deep, so a change drops the blocks within one voxel of it. Standard
// library only.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

#include "excov/planner/detail/block_id.hpp"
#include "excov/planner/detail/erase_meeting.hpp"
#include "excov/planner/detail/hashed_bytes.hpp"
#include "excov/runtime/occupancy_map.hpp"
#include "excov/runtime/voxel_key.hpp"

namespace excov {

class FrontierIndex {
 public:
  static constexpr std::int32_t kShift = 4;  // 16^3 voxels a block
  static constexpr std::int32_t kEdge = 1 << kShift;

  // Whether some frontier voxel of `volume` lies within `reach` (Chebyshev)
  // of p: near_frontier(map, p, reach, volume, ...) for the map as it is now
  // (if every change since the counts were taken was passed to invalidate).
  // A call with another volume than the last starts afresh.
  template <OccupancyMap M>
  bool near(const M& map, VoxelKey p, std::int32_t reach, const KeyBox& volume) {
    if (volume_ != volume) {
      blocks_.clear();
      volume_ = volume;
    }
    // Frontier voxels lie in the volume: clip the query to it.
    const KeyBox q{{std::max(p.x - reach, volume.min.x), std::max(p.y - reach, volume.min.y), std::max(p.z - reach, volume.min.z)},
                   {std::min(p.x + reach, volume.max.x), std::min(p.y + reach, volume.max.y), std::min(p.z + reach, volume.max.z)}};
    if (q.min.x > q.max.x || q.min.y > q.max.y || q.min.z > q.max.z) return false;
    for (std::int32_t bz = q.min.z >> kShift; bz <= q.max.z >> kShift; ++bz)
      for (std::int32_t by = q.min.y >> kShift; by <= q.max.y >> kShift; ++by)
        for (std::int32_t bx = q.min.x >> kShift; bx <= q.max.x >> kShift; ++bx) {
          const Block& b = block(map, {bx, by, bz});
          if (b.sums.empty()) continue;  // no frontier voxel in it
          const VoxelKey o{bx << kShift, by << kShift, bz << kShift};
          const VoxelKey lo{std::max(q.min.x - o.x, 0), std::max(q.min.y - o.y, 0), std::max(q.min.z - o.z, 0)};
          const VoxelKey hi{std::min(q.max.x - o.x, kEdge - 1) + 1, std::min(q.max.y - o.y, kEdge - 1) + 1,
                            std::min(q.max.z - o.z, kEdge - 1) + 1};
          if (count(b, lo, hi) > 0) return true;
        }
    return false;
  }

  // The map's labels may have changed inside these boxes.
  void invalidate(std::span<const KeyBox> changed) {
    detail::erase_meeting(blocks_, changed, [](std::uint64_t id) {
      const VoxelKey b = detail::unpack_block(id);
      const VoxelKey o{b.x << kShift, b.y << kShift, b.z << kShift};
      return KeyBox{o + VoxelKey{-1, -1, -1}, o + VoxelKey{kEdge, kEdge, kEdge}};  // the labels its count read
    });
  }
  void invalidate(const KeyBox& changed) { invalidate(std::span<const KeyBox>(&changed, 1)); }
  void clear() { blocks_.clear(); }

  [[nodiscard]] std::size_t blocks() const { return blocks_.size(); }
  [[nodiscard]] std::size_t bytes() const {
    std::size_t n = detail::hashed_bytes(blocks_, sizeof(std::uint64_t) + sizeof(Block)) + cells_.capacity();
    for (const auto& [id, b] : blocks_) n += b.sums.capacity() * sizeof(std::uint16_t);
    return n;
  }

 private:
  static constexpr std::int32_t kSide = kEdge + 1;  // summed table: 17^3 entries, 0 on the low faces
  static constexpr std::int32_t kCells = kEdge + 2;  // the block and one voxel around it

  // sums[(z * kSide + y) * kSide + x]: frontier voxels with local
  // coordinates < (x, y, z); empty when the block has none.
  struct Block {
    std::vector<std::uint16_t> sums;
  };

  static std::size_t at(std::int32_t x, std::int32_t y, std::int32_t z) {
    return (static_cast<std::size_t>(z) * kSide + static_cast<std::size_t>(y)) * kSide + static_cast<std::size_t>(x);
  }
  // Frontier voxels with lo <= local < hi (inclusion-exclusion; modulo 2^16,
  // exact since a block holds at most 4,096).
  static std::uint32_t count(const Block& b, VoxelKey lo, VoxelKey hi) {
    const auto& s = b.sums;
    const std::uint32_t v = s[at(hi.x, hi.y, hi.z)] - s[at(lo.x, hi.y, hi.z)] - s[at(hi.x, lo.y, hi.z)] - s[at(hi.x, hi.y, lo.z)] +
                            s[at(lo.x, lo.y, hi.z)] + s[at(lo.x, hi.y, lo.z)] + s[at(hi.x, lo.y, lo.z)] - s[at(lo.x, lo.y, lo.z)];
    return v & 0xFFFFu;
  }

  template <OccupancyMap M>
  const Block& block(const M& map, VoxelKey b) {
    const auto [it, fresh] = blocks_.try_emplace(detail::pack_block(b));
    if (fresh) fill(map, b, it->second);
    return it->second;
  }

  template <OccupancyMap M>
  void fill(const M& map, VoxelKey b, Block& out) {
    const VoxelKey o{b.x << kShift, b.y << kShift, b.z << kShift};
    cells_.resize(static_cast<std::size_t>(kCells) * kCells * kCells);
    gather_cells(map, {o + VoxelKey{-1, -1, -1}, o + VoxelKey{kEdge, kEdge, kEdge}}, cells_.data());
    auto label = [&](std::int32_t x, std::int32_t y, std::int32_t z) {  // local coordinates, -1..16
      return static_cast<Label>(cells_[(static_cast<std::size_t>(z + 1) * kCells + (y + 1)) * kCells + (x + 1)] & 3u);
    };
    std::vector<std::uint16_t> s(static_cast<std::size_t>(kSide) * kSide * kSide, 0);
    bool any = false;
    for (std::int32_t z = 0; z < kEdge; ++z)
      for (std::int32_t y = 0; y < kEdge; ++y)
        for (std::int32_t x = 0; x < kEdge; ++x) {
          bool frontier = false;
          if (label(x, y, z) == Label::kFree && volume_->contains(o + VoxelKey{x, y, z}))
            for (const auto& d : kFaceSteps)
              if (label(x + d.x, y + d.y, z + d.z) == Label::kUnknown && volume_->contains(o + VoxelKey{x, y, z} + d)) {
                frontier = true;
                break;
              }
          any = any || frontier;
          s[at(x + 1, y + 1, z + 1)] = static_cast<std::uint16_t>(frontier + s[at(x, y + 1, z + 1)] + s[at(x + 1, y, z + 1)] +
                                                                  s[at(x + 1, y + 1, z)] - s[at(x, y, z + 1)] - s[at(x, y + 1, z)] -
                                                                  s[at(x + 1, y, z)] + s[at(x, y, z)]);
        }
    if (any) out.sums = std::move(s);
  }

  std::unordered_map<std::uint64_t, Block> blocks_;
  std::vector<std::uint8_t> cells_;  // scratch: one block and its shell
  std::optional<KeyBox> volume_;  // the volume the counts are of
};

}  // namespace excov
