// A map as planning imagines it: the labels and observed faces of an
// underlying map, plus faces observed only hypothetically. The coverage
// planner computes its sequential marginal weights
//   w_i = C(s_i | S ∪ {s_1, ..., s_{i-1}})
// by mark_observed on an overlay: the faces s_1..s_{i-1} would see go into
// the overlay, and the map's own history S is never touched by planning.
// Satisfies OccupancyMap, and GatheringMap when the underlying map does.
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>

#include "excov/planner/lattice.hpp"  // std::hash<VoxelKey>
#include "excov/runtime/occupancy_map.hpp"

namespace excov {

template <OccupancyMap M>
class ObservedOverlay {
 public:
  explicit ObservedOverlay(const M& base) : base_(&base) {}

  [[nodiscard]] std::uint32_t voxel_size_um() const { return base_->voxel_size_um(); }
  [[nodiscard]] KeyBox key_range() const { return base_->key_range(); }
  [[nodiscard]] Label label(VoxelKey k) const { return base_->label(k); }
  [[nodiscard]] std::uint8_t observed_faces(VoxelKey k) const {
    const auto it = extra_.find(k);
    return static_cast<std::uint8_t>(base_->observed_faces(k) | (it == extra_.end() ? 0u : it->second));
  }
  // Records faces in the overlay only.
  void mark_faces_observed(VoxelKey k, std::uint8_t faces) { extra_[k] |= static_cast<std::uint8_t>(faces & kAllFaces); }

  // The underlying map's box, then the overlay's bits OR-ed in. The overlay
  // holds a few thousand voxels at most (the faces N states see), so one
  // pass over it beats a lookup per voxel of the box.
  void gather(const KeyBox& box, std::uint8_t* out) const
    requires GatheringMap<M>
  {
    base_->gather(box, out);
    const std::size_t nx = static_cast<std::size_t>(box.max.x - box.min.x) + 1;
    const std::size_t ny = static_cast<std::size_t>(box.max.y - box.min.y) + 1;
    for (const auto& [k, faces] : extra_)
      if (box.contains(k))
        out[(static_cast<std::size_t>(k.z - box.min.z) * ny + static_cast<std::size_t>(k.y - box.min.y)) * nx +
            static_cast<std::size_t>(k.x - box.min.x)] |= static_cast<std::uint8_t>(faces << 2);
  }

  // Forget every hypothetical observation (the next plan starts from S).
  void clear() { extra_.clear(); }
  [[nodiscard]] std::size_t voxels() const { return extra_.size(); }

 private:
  const M* base_;
  std::unordered_map<VoxelKey, std::uint8_t> extra_;
};

}  // namespace excov
