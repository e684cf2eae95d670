// The state lattice's edges, relative to a start state (the lattice is
// translation invariant): turns on the spot to the neighbouring yaw bins,
// and straight moves to lattice points whose direction the camera sees
// (strictly inside the side planes of the start yaw's frustum), so the MAV
// only flies into space it has in view. Offsets are integer voxels; costs are
// integer milliseconds at the configured speed and yaw rate.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "camera_model.hpp"
#include "config.hpp"
#include "excov/format/records.hpp"
#include "yaw_set.hpp"

namespace excov::gen {

struct MotionPrimitive {
  int start_yaw = 0, end_yaw = 0;
  std::array<int, 3> offset{};  // voxels
  format::PrimitiveKind kind = format::PrimitiveKind::kTurn;
  std::uint32_t cost_ms = 0;
  std::uint32_t length_um = 0;
  std::vector<std::array<int, 3>> swath;  // filled by swath_voxels()
};

// Grouped by start yaw; within a yaw: turns (ccw, then cw), then straight
// moves by (dz, dy, dx) of the lattice vector.
std::vector<MotionPrimitive> make_primitives(const Config& c, const CameraModel& cam, const YawSet& yaws);

}  // namespace excov::gen
