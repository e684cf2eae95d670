// A procedural maze of corridors and halls, 35 x 35 x 3 m: a 7 x 7 grid of
// 5 m cells whose walls are opened along a depth-first spanning tree (every
// cell reachable), then one in six of the remaining inner walls opened too
// (so there are loops), and two halls of 2 x 2 cells with every inner wall
// and the middle post removed (a pillar stands there instead). An opening
// spans the middle 3 m of its wall, floor to ceiling; a few cells hold a
// 1 m crate. Deterministic per seed (std::mt19937, integer geometry).
#pragma once

#include <cstdint>

#include "world_grid.hpp"

namespace excov::sim {

struct MazeParams {
  std::uint32_t cells = 7;  // along x and y
  double cell_m = 5, height_m = 3;
  std::uint32_t voxel_size_um = 100000;
  std::uint32_t seed = 1;
  double max_bytes = kDefaultMaxWorldBytes;  // WorldGrid's size check
};

// Start: the middle of the south-west cell at 1 m, a corner of the maze.
WorldGrid make_maze(const MazeParams& p);

}  // namespace excov::sim
