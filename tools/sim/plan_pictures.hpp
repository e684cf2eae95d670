// Pictures of a run and of the planner at work (PNG, top views at flight
// height, written atomically like every report file):
//   path.png        the flown path on the world's slice (paper Fig. 6)
//   candidates.png  the candidate goals of one replan, by U1, on the map the
//                   MAV had then (Fig. 2)
//   coverage-path.png  that replan's coverage path beside the shortest path,
//                   with the sampled states and the waypoints (Fig. 4)
#pragma once

#include <string>
#include <vector>

#include "excov/planner/exploration_planner.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "world_grid.hpp"

namespace excov::sim {

// The MAV's map at one height over a box, as it was at one moment.
struct MapSlice {
  KeyBox box;  // z of box.min is the height
  std::vector<Label> labels;  // x fastest
  [[nodiscard]] Label at(int x, int y) const {
    return labels[static_cast<std::size_t>(y - box.min.y) * static_cast<std::size_t>(box.max.x - box.min.x + 1) +
                  static_cast<std::size_t>(x - box.min.x)];
  }
  static MapSlice of(const VoxelMap& map, const KeyBox& volume, int z);
};

// `flown`: the positions of the executed states, in order.
void write_path_png(const WorldGrid& truth, const std::vector<VoxelKey>& flown, double path_m, double flight_s,
                    const std::string& path);
void write_candidates_png(const MapSlice& map, const ReplanTrace& trace, const std::string& path);
void write_coverage_path_png(const MapSlice& map, const ReplanTrace& trace, const Lattice& lattice, const std::string& path);

}  // namespace excov::sim
