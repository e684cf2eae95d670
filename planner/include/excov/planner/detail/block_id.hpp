// One 64-bit hash key for a block of the map (block coordinates within
// +-2^19, which keys within +-2^20 give for any block edge >= 2 voxels): 20
// bits each, z high. For the per-block lists (state_index.hpp,
// frontier_index.hpp).
#pragma once

#include <cstdint>

#include "excov/runtime/voxel_key.hpp"

namespace excov::detail {

inline std::uint64_t pack_block(VoxelKey b) {
  constexpr std::int32_t kBias = 1 << 19;
  return (std::uint64_t(std::uint32_t(b.z + kBias)) << 40) | (std::uint64_t(std::uint32_t(b.y + kBias)) << 20) |
         std::uint64_t(std::uint32_t(b.x + kBias));
}
inline VoxelKey unpack_block(std::uint64_t id) {
  constexpr std::int32_t kBias = 1 << 19;
  constexpr std::uint64_t m = (1u << 20) - 1;
  return {std::int32_t(id & m) - kBias, std::int32_t((id >> 20) & m) - kBias, std::int32_t((id >> 40) & m) - kBias};
}

}  // namespace excov::detail
