// Naive references for the lattice on the tiny table: a random map, and
// every state's cost from a source by relaxing every edge of every state
// until nothing changes. Shared by the search and goal-selection tests.
#pragma once

#include <cstdint>
#include <map>
#include <random>

#include "excov/runtime/voxel_map.hpp"
#include "support/tiny_lattice.hpp"

namespace excov::test {

// A random map over `box`: free with probability p_free, else occupied or unknown.
inline VoxelMap random_map(std::uint32_t seed, const KeyBox& box, double p_free, double p_occupied) {
  VoxelMap m(tiny_lattice().tables.voxel_size_um());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  for (int z = box.min.z; z <= box.max.z; ++z)
    for (int y = box.min.y; y <= box.max.y; ++y)
      for (int x = box.min.x; x <= box.max.x; ++x) {
        const double r = u(rng);
        if (r < p_free) m.set_label({x, y, z}, Label::kFree);
        else if (r < p_free + p_occupied) m.set_label({x, y, z}, Label::kOccupied);
      }
  return m;
}

// The naive reference: costs of every state of `volume` from `source`, by
// relaxing every edge of every state until nothing changes. An edge is
// usable when its end is in the volume and every swath voxel is free.
inline std::map<LatticeState, std::uint64_t> fixed_point(const VoxelMap& m, const KeyBox& volume, LatticeState source) {
  const auto& tv = tiny_lattice().tables.view();
  std::map<LatticeState, std::uint64_t> cost{{source, 0}};
  for (bool changed = true; changed;) {
    changed = false;
    const auto snapshot = cost;
    for (const auto& [s, c] : snapshot) {
      for (std::uint32_t p = tv.primitive_begin(s.yaw.value()); p < tv.yaws()[s.yaw.value()].primitive_end; ++p) {
        const auto& r = tv.primitives()[p];
        const LatticeState t{{s.position.x + r.dx, s.position.y + r.dy, s.position.z + r.dz}, YawBin(r.end_yaw)};
        if (!volume.contains(t.position)) continue;
        bool ok = true;
        for (const auto& v : tv.swath_of(p)) ok = ok && m.label({s.position.x + v.dx, s.position.y + v.dy, s.position.z + v.dz}) == Label::kFree;
        if (!ok) continue;
        const auto it = cost.find(t);
        if (it == cost.end() || c + r.cost_ms < it->second) {
          cost[t] = c + r.cost_ms;
          changed = true;
        }
      }
    }
  }
  return cost;
}

}  // namespace excov::test
