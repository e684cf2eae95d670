// The map as the planners' I(s) reads it within a flight volume: unknown
// voxels outside the volume read as free, so I(s) counts only unknown space
// the MAV may explore. Occupied voxels outside still hide what is behind
// them, and faces are untouched (C(s|S) through the view equals C(s|S)).
//
// Why: a state near the volume's edge looking out sees unknown air beyond
// it, which no pilot may enter and no frontier leads to. Counted, it draws
// the U1 goals to the volume's edges and keeps far goals alive long after
// the inside is explored (the statue, docs/results.md). Only gain queries
// and their bounds read through the view; swath checks read the map itself
// (an unknown voxel outside the volume still blocks a move).
//
// A read-only OccupancyMap (and GatheringMap) adapter; writing faces through
// it does not compile. Standard library only.
#pragma once

#include <cstdint>

#include "excov/runtime/occupancy_map.hpp"
#include "excov/runtime/voxel_key.hpp"

namespace excov {

template <OccupancyMap M>
class GainView {
 public:
  GainView(const M& map, const KeyBox& volume) : map_(map), volume_(volume) {}

  [[nodiscard]] std::uint32_t voxel_size_um() const { return map_.voxel_size_um(); }
  [[nodiscard]] KeyBox key_range() const { return map_.key_range(); }
  [[nodiscard]] Label label(VoxelKey k) const {
    const Label l = map_.label(k);
    return l == Label::kUnknown && !volume_.contains(k) ? Label::kFree : l;
  }
  [[nodiscard]] std::uint8_t observed_faces(VoxelKey k) const { return map_.observed_faces(k); }
  // Declared for the concept only: the view is for reading.
  template <class Never = void>
  void mark_faces_observed(VoxelKey, std::uint8_t) {
    static_assert(!sizeof(Never*), "GainView is read-only: mark faces on the map itself");
  }

  // The map's gather with the unknown cells outside the volume free: the
  // map does it as it copies when it can (VolumeGatheringMap), else a pass
  // over the part of `box` outside the volume (none when it lies inside).
  void gather(const KeyBox& box, std::uint8_t* out) const {
    if constexpr (VolumeGatheringMap<M>) {
      map_.gather(box, out, volume_);
    } else {
      gather_cells(map_, box, out);
      if (volume_.contains(box.min) && volume_.contains(box.max)) return;
      free_unknown_outside(box, volume_, out, box.min, box.max.x - box.min.x + 1, box.max.y - box.min.y + 1);
    }
  }

 private:
  const M& map_;
  KeyBox volume_;
};

}  // namespace excov
