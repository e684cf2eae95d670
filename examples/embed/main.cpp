// A minimal on-board consumer: map a table, build a map with one wall, ask
// the three queries, then ask the exploration planner for a first move
// along its coverage path.
// Builds against the runtime alone (no CGAL, OpenCV, Boost): see
// tests/tools/embed_test.sh.
//   embed TABLE.excov
#include <cstdio>

#include "excov/planner/exploration_planner.hpp"
#include "excov/runtime/queries.hpp"
#include "excov/runtime/voxel_map.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s TABLE.excov\n", argv[0]);
    return 2;
  }
  auto tables = excov::Tables::open(argv[1]);
  if (!tables) {
    std::fprintf(stderr, "%s\n", tables.error().message.c_str());
    return 4;
  }
  excov::VoxelMap map(tables->voxel_size_um());
  excov::QueryScratch scratch(*tables);
  const excov::LatticeState s{{0, 0, 0}, excov::YawBin(0)};

  // Empty map: everything in the frustum is unknown and unoccluded.
  const auto empty = excov::information_gain(map, *tables, s, scratch);
  // A wall 5 voxels ahead (yaw 0 looks along +x).
  for (int z = -20; z <= 20; ++z)
    for (int y = -40; y <= 40; ++y) map.set_label({5, y, z}, excov::Label::kOccupied);
  const auto wall_gain = excov::information_gain(map, *tables, s, scratch);
  const auto cover = excov::coverage_gain(map, *tables, s, scratch);
  const auto marked = excov::mark_observed(map, *tables, s, scratch);
  const auto again = excov::coverage_gain(map, *tables, s, scratch);
  if (!empty || !wall_gain || !cover || !marked || !again) {
    std::fprintf(stderr, "query failed\n");
    return 1;
  }
  // The space in front of the wall is known free, the rest unknown: the
  // planner picks a goal by U1 and returns the first move of the coverage
  // path towards it (the paper's algorithm, all on board).
  for (int z = -4; z <= 4; ++z)
    for (int y = -8; y <= 8; ++y)
      for (int x = -4; x <= 4; ++x) map.set_label({x, y, z}, excov::Label::kFree);
  const excov::Lattice lattice(*tables);
  excov::PlannerOptions options;
  options.path = excov::PathRule::kCoverage;
  excov::ExplorationPlanner planner(lattice, options);
  const auto move = planner.next(map, s);
  std::printf("I_empty=%u I_wall=%u C=%u marked=%u C_after=%u planned=%d\n", empty.value(), wall_gain.value(), cover.value(),
              marked.value(), again.value(), move ? 1 : 0);
  return 0;
}
