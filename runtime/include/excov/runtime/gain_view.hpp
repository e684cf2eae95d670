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

#include <algorithm>
#include <cstdint>
#include <cstring>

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

  // The map's gather, then the unknown cells outside the volume turned free
  // (a pass over the part of `box` outside it, none when it lies inside).
  void gather(const KeyBox& box, std::uint8_t* out) const {
    gather_cells(map_, box, out);
    if (volume_.contains(box.min) && volume_.contains(box.max)) return;
    const std::int32_t sx = box.max.x - box.min.x + 1;
    // Per row, the x range [in0, in1) inside the volume (empty when none).
    const std::int32_t in0 = std::clamp(volume_.min.x - box.min.x, 0, sx);
    const std::int32_t in1 = std::clamp(volume_.max.x - box.min.x + 1, in0, sx);
    // Eight bytes at a time (most of such a box is outside): a byte whose
    // label bits are both clear (unknown, 0) gets label 1 (free).
    static_assert(static_cast<unsigned>(Label::kUnknown) == 0 && static_cast<unsigned>(Label::kFree) == 1);
    auto free_unknown = [](std::uint8_t* c, std::uint8_t* end) {
      constexpr std::uint64_t k01 = 0x0101010101010101ull;
      for (; c + 8 <= end; c += 8) {
        std::uint64_t x;
        std::memcpy(&x, c, 8);
        x |= ~(x | (x >> 1)) & k01;
        std::memcpy(c, &x, 8);
      }
      for (; c < end; ++c)
        if ((*c & 3u) == 0) *c = static_cast<std::uint8_t>(*c | 1u);
    };
    std::uint8_t* row = out;
    for (std::int32_t z = box.min.z; z <= box.max.z; ++z)
      for (std::int32_t y = box.min.y; y <= box.max.y; ++y, row += sx) {
        if (z < volume_.min.z || z > volume_.max.z || y < volume_.min.y || y > volume_.max.y) {
          free_unknown(row, row + sx);
        } else {
          free_unknown(row, row + in0);
          free_unknown(row + in1, row + sx);
        }
      }
  }

 private:
  const M& map_;
  KeyBox volume_;
};

}  // namespace excov
