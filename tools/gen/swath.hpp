// Swath of a motion primitive: the exact set of voxels whose closed cube meets
// the MAV body swept along the motion, relative to the start voxel. Computed in
// exact rational arithmetic (CGAL) from the config's decimal values, so e.g. a
// 0.3 m radius is 3/10 m, not the nearest double.
//
// Cylinder: exact for turns (a cylinder turning about its axis sweeps itself)
// and straight moves. Box: exact for straight moves (the box keeps its yaw);
// a turn is covered by the box's circumscribed cylinder, a conservative
// superset (documented in docs/config.md).
#pragma once

#include <array>
#include <vector>

#include "config.hpp"
#include "motion_primitives.hpp"
#include "yaw_set.hpp"

namespace excov::gen {

// Sorted by (dz, dy, dx).
std::vector<std::array<int, 3>> swath_voxels(const Config& c, const Yaw& start_yaw, const MotionPrimitive& p);

}  // namespace excov::gen
