// A state of the lattice: the voxel holding the MAV position (a lattice
// point) and a yaw bin of the table.
#pragma once

#include "excov/format/strong_id.hpp"
#include "excov/runtime/voxel_key.hpp"

namespace excov {

struct LatticeState {
  VoxelKey position;
  YawBin yaw;
  constexpr auto operator<=>(const LatticeState&) const = default;
};

}  // namespace excov
