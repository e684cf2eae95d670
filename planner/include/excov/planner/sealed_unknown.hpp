// Unknown voxels no state can see: those of a pocket of unknown space (its
// voxels face-connected) with no free voxel next to it (sharing a face),
// like the inside of a closed piece of furniture, with the floor under it,
// or of a thick wall seen from every side.
//
// Why they are never visible. I(s) counts an unknown V_psi voxel u unless a
// voxel whose closed cube meets the segment from the camera centre to u's
// centre is occupied (the table's occlusion lists are exactly those). The
// closed cubes holding one point form a face-connected block (1, 2, 4 or 8
// of them), and where the segment passes from one cube to the next both
// hold the point of passage; so the cubes meeting a segment are
// face-connected, back to the camera's own. When the camera's voxels are
// free, a face-connected chain of them from there to u leaves the free
// voxels at one, and every cube after that up to u is unknown, so u's
// pocket shares a face with a free voxel.
// The flight volume is a box: from a camera whose voxels lie inside it, the
// segment to a voxel inside it stays inside, and so do the cubes it meets.
// So only voxels of the volume count: a pocket is sealed when no voxel of
// the volume around it is free, whatever lies beyond the volume's sides
// (GainView reads unknown there as free, but no such line of sight passes
// there). A sealed pocket is hidden from every state whose camera voxels
// are free and inside the volume, and GainBound may leave it out of its
// count for those states (reachable ones, when the body holds the camera).
//
// Found from scratch, one pass over the flight volume (each unknown voxel
// once, its six neighbours read from a dense copy): linear in the volume, so
// asked only where it pays (the far goals, late in an exploration, when
// most of the bound's slack is in such pockets). Standard library only.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "excov/runtime/occupancy_map.hpp"
#include "excov/runtime/tables.hpp"
#include "excov/runtime/voxel_key.hpp"

namespace excov {

class SealedUnknown {
 public:
  // Larger flight volumes (voxels) are not searched: nothing is sealed. The
  // search copies the volume, a byte a voxel, so this bounds its scratch.
  static constexpr std::int64_t kMaxVoxels = std::int64_t{1} << 25;

  explicit SealedUnknown(const KeyBox& volume) : volume_(volume) {
    const std::int64_t nx = std::int64_t{volume.max.x} - volume.min.x + 1, ny = std::int64_t{volume.max.y} - volume.min.y + 1,
                       nz = std::int64_t{volume.max.z} - volume.min.z + 1;
    if (nx < 1 || ny < 1 || nz < 1 || nx > kMaxVoxels || ny > kMaxVoxels || nz > kMaxVoxels || nx * ny > kMaxVoxels ||
        nx * ny * nz > kMaxVoxels)
      return;
    n_ = {static_cast<std::int32_t>(nx), static_cast<std::int32_t>(ny), static_cast<std::int32_t>(nz)};
    bits_.assign(static_cast<std::size_t>((nx * ny * nz + 63) / 64), 0);
  }

  // Whether the volume is small enough to be searched.
  [[nodiscard]] bool searching() const { return !bits_.empty(); }

  // Finds every sealed voxel of `map` (read as the planners' GainView of the
  // same volume reads it) and appends to `changed` a box around each run of
  // voxels whose answer changed since the last call.
  template <OccupancyMap M>
  void find(const M& map, std::vector<KeyBox>& changed) {
    if (!searching()) return;
    // The volume and one voxel around it, so that every neighbour is in the copy.
    const std::int32_t gx = n_.x + 2, gy = n_.y + 2, gz = n_.z + 2;
    const KeyBox grown{volume_.min + VoxelKey{-1, -1, -1}, volume_.max + VoxelKey{1, 1, 1}};
    cells_.resize(static_cast<std::size_t>(gx) * gy * gz);
    gather_cells(map, grown, cells_.data());
    constexpr std::uint8_t kSeen = 0x80;  // above pack_cell's bits: visited by a search
    const auto at = [&](std::int32_t x, std::int32_t y, std::int32_t z) {
      return (static_cast<std::size_t>(z) * gy + static_cast<std::size_t>(y)) * gx + static_cast<std::size_t>(x);
    };
    const auto unknown = [&](std::size_t i) { return static_cast<Label>(cells_[i] & 3u) == Label::kUnknown; };
    std::vector<std::uint64_t> fresh(bits_.size(), 0);
    const std::int64_t offsets[6] = {-1, 1, -std::int64_t{gx}, gx, -std::int64_t{gx} * gy, std::int64_t{gx} * gy};
    for (std::int32_t z = 1; z <= n_.z; ++z)
      for (std::int32_t y = 1; y <= n_.y; ++y)
        for (std::int32_t x = 1; x <= n_.x; ++x) {
          const std::size_t seed = at(x, y, z);
          if ((cells_[seed] & kSeen) || !unknown(seed)) continue;
          // The pocket: unknown voxels of the volume face-connected to the
          // seed; open when a voxel of the volume sharing a face with it is free.
          pocket_.clear();
          pocket_.push_back(seed);
          cells_[seed] |= kSeen;
          bool open = false;
          for (std::size_t q = 0; q < pocket_.size(); ++q) {
            const std::size_t i = pocket_[q];
            for (const std::int64_t o : offsets) {
              const std::size_t j = static_cast<std::size_t>(static_cast<std::int64_t>(i) + o);
              if (cells_[j] & kSeen) continue;
              const Label l = static_cast<Label>(cells_[j] & 3u);
              if (l == Label::kOccupied) continue;
              const std::int32_t jx = static_cast<std::int32_t>(j % gx), jy = static_cast<std::int32_t>(j / gx % gy),
                                 jz = static_cast<std::int32_t>(j / gx / gy);
              if (jx == 0 || jy == 0 || jz == 0 || jx == gx - 1 || jy == gy - 1 || jz == gz - 1) continue;  // beyond the volume
              if (l == Label::kFree) {
                open = true;
                continue;
              }
              cells_[j] |= kSeen;
              pocket_.push_back(j);
            }
          }
          if (open) continue;
          for (const std::size_t i : pocket_) {
            const std::size_t v = volume_index(static_cast<std::int32_t>(i % gx) - 1, static_cast<std::int32_t>(i / gx % gy) - 1,
                                               static_cast<std::int32_t>(i / gx / gy) - 1);
            fresh[v >> 6] |= std::uint64_t{1} << (v & 63);
          }
        }
    // What changed, as runs of x within a row (a word spans at most two rows).
    for (std::size_t w = 0; w < bits_.size(); ++w) {
      std::uint64_t d = bits_[w] ^ fresh[w];
      while (d) {
        const std::size_t v = (w << 6) + static_cast<std::size_t>(__builtin_ctzll(d));
        d &= d - 1;
        const VoxelKey key = key_of(v);
        if (!changed.empty() && changed.back().max.y == key.y && changed.back().max.z == key.z &&
            changed.back().max.x + 1 == key.x)
          ++changed.back().max.x;
        else
          changed.push_back({key, key});
      }
    }
    bits_.swap(fresh);
  }

  // Sealed at the last find().
  [[nodiscard]] bool sealed(VoxelKey k) const {
    if (!searching() || !volume_.contains(k)) return false;
    const std::size_t v = volume_index(k.x - volume_.min.x, k.y - volume_.min.y, k.z - volume_.min.z);
    return (bits_[v >> 6] >> (v & 63)) & 1u;
  }
  [[nodiscard]] std::size_t count() const {
    std::size_t n = 0;
    for (const std::uint64_t w : bits_) n += static_cast<std::size_t>(__builtin_popcountll(w));
    return n;
  }

  [[nodiscard]] std::size_t bytes() const {
    return bits_.capacity() * sizeof(std::uint64_t) + cells_.capacity() + pocket_.capacity() * sizeof(std::size_t);
  }

 private:
  [[nodiscard]] std::size_t volume_index(std::int32_t x, std::int32_t y, std::int32_t z) const {
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(n_.y) + static_cast<std::size_t>(y)) * static_cast<std::size_t>(n_.x) +
           static_cast<std::size_t>(x);
  }
  [[nodiscard]] VoxelKey key_of(std::size_t v) const {
    const auto nx = static_cast<std::size_t>(n_.x), ny = static_cast<std::size_t>(n_.y);
    return volume_.min + VoxelKey{static_cast<std::int32_t>(v % nx), static_cast<std::int32_t>(v / nx % ny),
                                  static_cast<std::int32_t>(v / nx / ny)};
  }

  KeyBox volume_;
  VoxelKey n_{};                      // the volume's size; 0: not searching
  std::vector<std::uint64_t> bits_;   // sealed, a bit a voxel of the volume, x fastest
  std::vector<std::uint8_t> cells_;   // the gathered volume and its shell, scratch
  std::vector<std::size_t> pocket_;   // one pocket's voxels, scratch
};

// The voxels whose closed cube holds the camera centre at yaw y (one, or
// up to eight when it lies on their faces), as offsets from the MAV's voxel.
inline std::vector<VoxelKey> camera_voxels(const Tables& t, YawBin y) {
  const double s = t.voxel_size_um();
  const YawFrame& f = t.yaw(y);
  // The camera centre in voxels from the MAV voxel's centre, turned to this yaw.
  int cx = f.frustum->record->camera_um[0], cy = f.frustum->record->camera_um[1];
  format::rotate_quarter(cx, cy, f.quarter_turns);
  const double c[3] = {cx / s, cy / s, f.frustum->record->camera_um[2] / s};
  int lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<int>(std::ceil(c[a] - 0.5));
    hi[a] = static_cast<int>(std::floor(c[a] + 0.5));
  }
  std::vector<VoxelKey> out;
  for (int z = lo[2]; z <= hi[2]; ++z)
    for (int yy = lo[1]; yy <= hi[1]; ++yy)
      for (int x = lo[0]; x <= hi[0]; ++x) out.push_back({x, yy, z});
  return out;
}

// Whether the camera's voxels lie in the body at every yaw: then a reachable
// state's camera voxels are known free, which SealedUnknown's rule needs.
inline bool camera_in_body(const Tables& t, std::span<const format::VoxelOffset> body) {
  for (std::size_t y = 0; y < t.yaw_count(); ++y)
    for (const VoxelKey c : camera_voxels(t, YawBin(static_cast<std::uint16_t>(y)))) {
      bool in = false;
      for (const auto& b : body) in = in || (b.dx == c.x && b.dy == c.y && b.dz == c.z);
      if (!in) return false;
    }
  return true;
}

}  // namespace excov
