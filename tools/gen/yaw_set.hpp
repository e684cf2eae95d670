// The lattice's discrete headings, and which of them share a stored frustum.
// A yaw that is an exact quarter turn of an earlier one reuses its frustum:
// the voxel grid is symmetric under 90-degree rotations about the vertical
// axis through a voxel centre, so offsets rotate as integers (dx,dy) -> (-dy,dx)
// and the image footprints are identical.
#pragma once

#include <vector>

#include "config.hpp"

namespace excov::gen {

struct Yaw {
  double angle_rad = 0;     // counter-clockwise from +x, [0, 2 pi)
  double cos = 1, sin = 0;  // from the heading vector where there is one (more accurate)
  int heading_x = 0, heading_y = 0;  // integer heading, (0,0) for an explicit angle
  int frustum = 0;          // index of the stored frustum
  int quarter_turns = 0;    // this yaw = frustum's canonical yaw + quarter_turns * 90 deg
};

struct YawSet {
  std::vector<Yaw> yaws;
  std::vector<int> canonical;  // yaw index of each stored frustum's own yaw
};

YawSet make_yaw_set(const YawConfig& c);

// Smallest absolute angle between two headings, radians in [0, pi].
double angle_between(double a, double b);

}  // namespace excov::gen
