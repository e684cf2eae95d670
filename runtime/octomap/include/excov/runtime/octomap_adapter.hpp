// Queries on an octomap::OcTree through the OccupancyMap interface. Optional
// target excov::octomap (needs Debian's liboctomap-dev); the runtime itself
// does not depend on OctoMap.
//
// Keys: OctoMap's key is floor(coord / resolution) + 32768 per axis, ours is
// floor(coord / voxel size), so they differ by 32768 and cover the same
// voxels when the table's voxel size equals the tree's resolution. Unknown =
// no node; occupied/free by the tree's occupancy threshold. Observed-face
// bits are kept on the side (OctoMap nodes have no room for them).
#pragma once

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <unordered_map>

#include "excov/runtime/occupancy_map.hpp"

namespace excov {

class OctoMapAdapter {
 public:
  static constexpr std::int32_t kOffset = 32768;  // octomap's tree_max_val at depth 16

  explicit OctoMapAdapter(const octomap::OcTree& tree) : tree_(tree) {}

  [[nodiscard]] std::uint32_t voxel_size_um() const {
    return static_cast<std::uint32_t>(std::llround(tree_.getResolution() * 1e6));
  }
  [[nodiscard]] KeyBox key_range() const { return {{-kOffset, -kOffset, -kOffset}, {kOffset - 1, kOffset - 1, kOffset - 1}}; }

  [[nodiscard]] Label label(VoxelKey k) const {
    if (!key_range().contains(k)) return Label::kUnknown;
    const octomap::OcTreeNode* n = tree_.search(to_octomap(k));
    if (!n) return Label::kUnknown;
    return tree_.isNodeOccupied(n) ? Label::kOccupied : Label::kFree;
  }
  [[nodiscard]] std::uint8_t observed_faces(VoxelKey k) const {
    const auto it = faces_.find(pack(k));
    return it == faces_.end() ? 0 : it->second;
  }
  void mark_faces_observed(VoxelKey k, std::uint8_t m) {
    if (m) faces_[pack(k)] |= static_cast<std::uint8_t>(m & kAllFaces);
  }

  // One leaf iteration over the box instead of a tree search per voxel:
  // a pruned leaf fills all the voxels it covers at once.
  void gather(const KeyBox& box, std::uint8_t* out) const {
    const std::int64_t sx = box.max.x - box.min.x + 1, sy = box.max.y - box.min.y + 1, sz = box.max.z - box.min.z + 1;
    std::memset(out, 0, static_cast<std::size_t>(sx * sy * sz));
    const KeyBox clipped{{std::max(box.min.x, -kOffset), std::max(box.min.y, -kOffset), std::max(box.min.z, -kOffset)},
                         {std::min(box.max.x, kOffset - 1), std::min(box.max.y, kOffset - 1), std::min(box.max.z, kOffset - 1)}};
    if (clipped.min.x > clipped.max.x || clipped.min.y > clipped.max.y || clipped.min.z > clipped.max.z) return;
    for (auto it = tree_.begin_leafs_bbx(to_octomap(clipped.min), to_octomap(clipped.max)), end = tree_.end_leafs_bbx();
         it != end; ++it) {
      const std::uint8_t lab = static_cast<std::uint8_t>(tree_.isNodeOccupied(*it) ? Label::kOccupied : Label::kFree);
      // The leaf covers 2^(16 - depth) voxels per axis from its key's aligned corner.
      const int span = 1 << (16 - it.getDepth());
      const octomap::OcTreeKey k = it.getIndexKey();
      const std::int32_t x0 = std::max<std::int32_t>(k[0] - kOffset, clipped.min.x);
      const std::int32_t y0 = std::max<std::int32_t>(k[1] - kOffset, clipped.min.y);
      const std::int32_t z0 = std::max<std::int32_t>(k[2] - kOffset, clipped.min.z);
      const std::int32_t x1 = std::min<std::int32_t>(k[0] - kOffset + span - 1, clipped.max.x);
      const std::int32_t y1 = std::min<std::int32_t>(k[1] - kOffset + span - 1, clipped.max.y);
      const std::int32_t z1 = std::min<std::int32_t>(k[2] - kOffset + span - 1, clipped.max.z);
      for (std::int32_t z = z0; z <= z1; ++z)
        for (std::int32_t y = y0; y <= y1; ++y)
          std::memset(out + ((z - box.min.z) * sy + (y - box.min.y)) * sx + (x0 - box.min.x), lab,
                      static_cast<std::size_t>(x1 - x0 + 1));
    }
    if (faces_.empty()) return;
    for (const auto& [key, m] : faces_) {
      const VoxelKey k = unpack(key);
      if (box.contains(k)) {
        auto& c = out[((k.z - box.min.z) * sy + (k.y - box.min.y)) * sx + (k.x - box.min.x)];
        c = static_cast<std::uint8_t>(c | (m << 2));
      }
    }
  }

  static octomap::OcTreeKey to_octomap(VoxelKey k) {
    return octomap::OcTreeKey(static_cast<octomap::key_type>(k.x + kOffset), static_cast<octomap::key_type>(k.y + kOffset),
                              static_cast<octomap::key_type>(k.z + kOffset));
  }

 private:
  static std::uint64_t pack(VoxelKey k) {
    return (std::uint64_t(std::uint32_t(k.x + kOffset)) << 32) | (std::uint64_t(std::uint32_t(k.y + kOffset)) << 16) |
           std::uint32_t(k.z + kOffset);
  }
  static VoxelKey unpack(std::uint64_t p) {
    return {static_cast<std::int32_t>(p >> 32) - kOffset, static_cast<std::int32_t>((p >> 16) & 0xFFFF) - kOffset,
            static_cast<std::int32_t>(p & 0xFFFF) - kOffset};
  }
  const octomap::OcTree& tree_;
  std::unordered_map<std::uint64_t, std::uint8_t> faces_;
};

static_assert(GatheringMap<OctoMapAdapter>);

}  // namespace excov
