// The map interface the queries read through: a compile-time concept, so an
// adapter costs nothing at run time. docs/runtime.md has an example adapter.
//
// A map provides
//   voxel_size_um()            the voxel edge, micrometres (must equal the table's)
//   key_range()                the keys it can address (queries refuse states
//                              whose frustum leaves it)
//   label(key)                 unknown / free / occupied
//   observed_faces(key)        six bits, bit d for face direction d (world frame)
//   mark_faces_observed(k, m)  OR the face bits `m` into voxel k
// and optionally, for speed,
//   gather(box, out)           one byte per key of `box` (x fastest, then y,
//                              then z): label in bits 0-1, observed faces in
//                              bits 2-7. Queries gather the frustum's box
//                              once instead of looking up every voxel.
#pragma once

#include <algorithm>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <vector>

#include "excov/format/records.hpp"
#include "excov/runtime/voxel_key.hpp"

namespace excov {

enum class Label : std::uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

// Face bit d (d = format::FaceDir: -x, +x, -y, +y, -z, +z) in world directions.
constexpr std::uint8_t face_bit(format::FaceDir d) { return static_cast<std::uint8_t>(1u << static_cast<unsigned>(d)); }
inline constexpr std::uint8_t kAllFaces = 0x3F;
// The step to the face neighbour across face d, in FaceDir order.
inline constexpr VoxelKey kFaceSteps[6] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};

template <class M>
concept OccupancyMap = requires(const M& m, M& w, VoxelKey k, std::uint8_t faces) {
  { m.voxel_size_um() } -> std::convertible_to<std::uint32_t>;
  { m.key_range() } -> std::convertible_to<KeyBox>;
  { m.label(k) } -> std::same_as<Label>;
  { m.observed_faces(k) } -> std::convertible_to<std::uint8_t>;
  w.mark_faces_observed(k, faces);
};

template <class M>
concept GatheringMap = OccupancyMap<M> && requires(const M& m, const KeyBox& b, std::uint8_t* out) { m.gather(b, out); };

// A GatheringMap that applies GainView's rule as it copies: with a flight
// volume, gather(box, out, volume) writes the bytes of gather(box, out)
// with every unknown voxel outside `volume` free (free_unknown_outside).
// VoxelMap copies a never-written block outside the volume as free at
// once, instead of a pass over what it has just copied.
template <class M>
concept VolumeGatheringMap = GatheringMap<M> && requires(const M& m, const KeyBox& b, std::uint8_t* out) { m.gather(b, out, b); };

// Where a map's labels changed since it was last asked: boxes covering every
// voxel whose label changed, and, a subset of them, boxes covering every
// voxel that was free and no longer is. Outside the second kind every free
// voxel is still free, so an edge whose swath was free stays usable there
// (edge_cache.hpp); exploration mostly turns unknown into free or occupied.
struct LabelChanges {
  std::vector<KeyBox> changed;
  std::vector<KeyBox> left_free;  // within `changed`: where a free voxel stopped being free (VoxelMap lists 4^3 cells)
  // Within `changed`: the voxels that stopped being occupied or became
  // unknown, each once, in key order (x, then y, then z). Only there can a
  // count of unknown voxels that occupied ones hide, such as I(s), rise;
  // elsewhere a change (unknown to known, free to occupied) only lowers it.
  std::vector<VoxelKey> opened;
  // Within `changed`: where a voxel became free (from unknown or occupied;
  // VoxelMap lists 4^3 cells). Only there can a swath that was not all free
  // become all free; elsewhere an unusable move stays unusable.
  std::vector<KeyBox> freed;
};

// A map that says where its labels changed (VoxelMap does), and forgets it
// when asked; it fills all four lists of LabelChanges (an empty `opened`
// tells the I(s) cache to keep its entries there as bounds, an empty
// `freed` the edge cache to keep its unusable moves). Caches of
// values computed from labels use it (gain_cache.hpp); others fall back to
// a bound on what a scan can reach.
template <class M>
concept LabelChangeTrackingMap = OccupancyMap<M> && requires(M& w) {
  { w.take_label_changes() } -> std::convertible_to<LabelChanges>;
};

// A map that hands out a cursor: label() that keeps what it looked up last,
// for runs of nearby keys (VoxelMap::Cursor). The swath checks use it.
template <class M>
concept CursorMap = OccupancyMap<M> && requires(const M& m, VoxelKey k) {
  { m.cursor().label(k) } -> std::same_as<Label>;
};

// Packed per-voxel byte of a gathered box.
constexpr std::uint8_t pack_cell(Label l, std::uint8_t observed_faces) {
  return static_cast<std::uint8_t>(static_cast<unsigned>(l) | ((observed_faces & kAllFaces) << 2));
}

// GainView's rule on a gathered box: within `part` (a box inside the
// gathered one, whose lowest key is `origin`, rows of `sx` bytes, planes of
// `sx * sy`), each unknown cell outside `volume` becomes free. Rows outside
// the volume's y and z ranges entirely, the others outside its x range.
inline void free_unknown_outside(const KeyBox& part, const KeyBox& volume, std::uint8_t* out, VoxelKey origin, std::int64_t sx,
                                 std::int64_t sy) {
  // Eight bytes at a time: a byte whose label bits are both clear (unknown,
  // 0) gets label 1 (free).
  static_assert(static_cast<unsigned>(Label::kUnknown) == 0 && static_cast<unsigned>(Label::kFree) == 1);
  const auto free_unknown = [](std::uint8_t* c, std::uint8_t* end) {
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
  const std::int32_t run = part.max.x - part.min.x + 1;
  // The x range [in0, in1) of a row inside the volume (empty when none).
  const std::int32_t in0 = std::clamp(volume.min.x - part.min.x, 0, run);
  const std::int32_t in1 = std::clamp(volume.max.x - part.min.x + 1, in0, run);
  for (std::int32_t z = part.min.z; z <= part.max.z; ++z)
    for (std::int32_t y = part.min.y; y <= part.max.y; ++y) {
      std::uint8_t* row = out + ((z - origin.z) * sy + (y - origin.y)) * sx + (part.min.x - origin.x);
      if (z < volume.min.z || z > volume.max.z || y < volume.min.y || y > volume.max.y) {
        free_unknown(row, row + run);
      } else {
        free_unknown(row, row + in0);
        free_unknown(row + in1, row + run);
      }
    }
}

// A dense copy of `box` (one pack_cell byte per key, x fastest, the box's
// volume in bytes at `out`): through gather() when the map has it, else key
// by key, with the same bytes.
template <OccupancyMap M>
void gather_cells(const M& map, const KeyBox& box, std::uint8_t* out) {
  if constexpr (GatheringMap<M>) {
    map.gather(box, out);
  } else {
    for (std::int32_t z = box.min.z; z <= box.max.z; ++z)
      for (std::int32_t y = box.min.y; y <= box.max.y; ++y)
        for (std::int32_t x = box.min.x; x <= box.max.x; ++x) {
          const VoxelKey k{x, y, z};
          *out++ = pack_cell(map.label(k), map.observed_faces(k));
        }
  }
}

}  // namespace excov
