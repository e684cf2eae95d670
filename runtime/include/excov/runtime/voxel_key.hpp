// Integer voxel keys. Voxel (x,y,z) of size s covers [x s, (x+1) s) on each
// axis. Like OctoMap's OcTreeKey, but signed 32-bit per axis and with the
// conversions from metres split into a checked one (NaN, infinities and
// out-of-range coordinates rejected) and an unchecked one for hot loops.
#pragma once

#include <algorithm>
#include <cmath>
#include <compare>
#include <cstdint>
#include <optional>

namespace excov {

struct VoxelKey {
  std::int32_t x = 0, y = 0, z = 0;
  constexpr auto operator<=>(const VoxelKey&) const = default;
};

constexpr VoxelKey operator+(VoxelKey k, VoxelKey d) { return {k.x + d.x, k.y + d.y, k.z + d.z}; }
constexpr VoxelKey operator-(VoxelKey k, VoxelKey d) { return {k.x - d.x, k.y - d.y, k.z - d.z}; }

// Inclusive integer box of keys.
struct KeyBox {
  VoxelKey min, max;
  [[nodiscard]] constexpr bool contains(VoxelKey k) const {
    return k.x >= min.x && k.y >= min.y && k.z >= min.z && k.x <= max.x && k.y <= max.y && k.z <= max.z;
  }
  // The smallest box holding both.
  [[nodiscard]] constexpr KeyBox hull(const KeyBox& o) const {
    return {{std::min(min.x, o.min.x), std::min(min.y, o.min.y), std::min(min.z, o.min.z)},
            {std::max(max.x, o.max.x), std::max(max.y, o.max.y), std::max(max.z, o.max.z)}};
  }
  [[nodiscard]] constexpr KeyBox hull(VoxelKey k) const { return hull(KeyBox{k, k}); }
  constexpr bool operator==(const KeyBox&) const = default;
  // Whether the two boxes share a key.
  [[nodiscard]] constexpr bool meets(const KeyBox& o) const {
    return min.x <= o.max.x && max.x >= o.min.x && min.y <= o.max.y && max.y >= o.min.y && min.z <= o.max.z && max.z >= o.min.z;
  }
};

// Keys every map in excov must accept: |coordinate| < 2^20 voxels (105 km at
// 0.1 m), so that key + any table offset never overflows.
inline constexpr std::int32_t kKeyLimit = 1 << 20;
inline constexpr KeyBox kKeyRange{{-kKeyLimit, -kKeyLimit, -kKeyLimit}, {kKeyLimit - 1, kKeyLimit - 1, kKeyLimit - 1}};

class VoxelGrid {
 public:
  explicit constexpr VoxelGrid(std::uint32_t voxel_size_um) : voxel_um_(voxel_size_um) {}
  [[nodiscard]] constexpr std::uint32_t voxel_size_um() const { return voxel_um_; }
  // Division, not * 1e-6: 100000 / 1e6 is the double nearest 0.1, 100000 * 1e-6 is not.
  [[nodiscard]] double voxel_size() const { return voxel_um_ / 1e6; }

  // The voxel holding the point, or nullopt for non-finite or out-of-range input.
  [[nodiscard]] std::optional<VoxelKey> key(double x, double y, double z) const {
    const double s = voxel_size();
    const double c[3] = {std::floor(x / s), std::floor(y / s), std::floor(z / s)};
    for (double v : c)
      if (!(v >= -kKeyLimit && v < kKeyLimit)) return std::nullopt;  // also false for NaN
    return VoxelKey{static_cast<std::int32_t>(c[0]), static_cast<std::int32_t>(c[1]), static_cast<std::int32_t>(c[2])};
  }
  // Caller guarantees finite, in-range input.
  [[nodiscard]] VoxelKey key_unchecked(double x, double y, double z) const {
    const double s = voxel_size();
    return {static_cast<std::int32_t>(std::floor(x / s)), static_cast<std::int32_t>(std::floor(y / s)),
            static_cast<std::int32_t>(std::floor(z / s))};
  }
  // Centre of a voxel, metres.
  [[nodiscard]] double centre(std::int32_t i) const { return (i + 0.5) * voxel_size(); }

 private:
  std::uint32_t voxel_um_;
};

}  // namespace excov
