// The space the MAV's body has swept is free, and the MAV knows it: it flew
// there. After each scan the exploration loop (the simulator's run loop,
// OnboardExplorer) writes the swath just flown (at the start, the body
// standing there) into the MAV's own map as free, at the
// clamp's floor (VoxelMap::set_label). A rare wrong occupied mark from a
// later image (the sensor model's band behind a return that clipped a convex
// edge, docs/sim.md, "The sensor model") then cannot close a way the MAV has
// already taken: with the reference clamp it takes three occupied images
// with no free mark between them to turn such a voxel occupied.
// The planner still reads only its map; no truth goes into it.
#pragma once

#include <span>

#include "excov/format/records.hpp"
#include "excov/runtime/voxel_key.hpp"
#include "excov/runtime/voxel_map.hpp"

namespace excov {

// Sets the voxels `at + offset` of `swept` free in `map`.
inline void carve_flown(VoxelMap& map, std::span<const format::VoxelOffset> swept, VoxelKey at) {
  for (const auto& v : swept) map.set_label(at + VoxelKey{v.dx, v.dy, v.dz}, Label::kFree);
}

}  // namespace excov
