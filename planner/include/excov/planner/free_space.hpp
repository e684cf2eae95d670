// Which edges of the lattice a planner may fly over its map: an edge is
// usable only when every voxel of its swath is known free and its end lies
// in the flight volume, except that the voxels of the body at
// `exempt_position` count as free whatever the map says (the MAV stands
// there: its first move is possible before its sensor has seen the space it
// occupies, and a voxel the sensor model blurred into "occupied" next to a
// wall does not trap it). Optionally through the planner's caches: the
// StateIndex the searches number states in, and the EdgeCache that keeps
// usability between replans (PlannerCaches keeps both exact).
#pragma once

#include <cstdint>

#include "excov/planner/edge_cache.hpp"
#include "excov/planner/lattice.hpp"
#include "excov/planner/state_index.hpp"
#include "excov/runtime/occupancy_map.hpp"

namespace excov {

template <OccupancyMap M>
struct FreeSpace {
  const M& map;
  KeyBox volume;
  const Lattice& lattice;
  bool exempt = false;
  VoxelKey exempt_position{};
  // Optional: usability kept between replans; whoever sets it keeps it exact.
  EdgeCache* edges = nullptr;
  // Optional: the ids searches run on (the edge cache's when it is set and
  // this is not); without one a search numbers states in its scratch.
  StateIndex* index = nullptr;

  [[nodiscard]] StateIndex* ids() const { return index ? index : edges ? &edges->index() : nullptr; }
  [[nodiscard]] bool free(VoxelKey k) const { return map.label(k) == Label::kFree || exempted(k); }
  // Unknown, or occupied by a sensor model's blur next to a wall: where the
  // body is, there is nothing.
  [[nodiscard]] bool exempted(VoxelKey k) const {
    if (!exempt) return false;
    for (const auto& b : lattice.body())
      if (exempt_position + VoxelKey{b.dx, b.dy, b.dz} == k) return true;
    return false;
  }
  // Edge p from s: its end in the volume and every swath voxel free.
  [[nodiscard]] bool usable(LatticeState s, PrimitiveId p) const {
    return edges ? edges->usable(*this, s, p) : usable_uncached(s, p);
  }
  // Move k of s's yaw (moves_from(s.yaw).first + k), where `id` is s's id
  // in ids(): the same answer as usable(), without finding s's id.
  [[nodiscard]] bool usable_move(std::uint32_t id, LatticeState s, std::uint32_t k) const {
    if (edges && edges->enabled()) return edges->usable_move(*this, id, s, k);
    return usable_uncached(s, PrimitiveId(lattice.moves_from(s.yaw).first.value() + k));
  }
  // f(p) for each usable move p from s, in id order (one cache lookup for
  // all of them).
  template <class F>
  void for_each_usable(LatticeState s, F&& f) const {
    if (edges) return edges->for_each_usable(*this, s, f);
    const auto [first, last] = lattice.moves_from(s.yaw);
    for (std::uint32_t p = first.value(); p < last.value(); ++p)
      if (usable_uncached(s, PrimitiveId(p))) f(PrimitiveId(p));
  }
  [[nodiscard]] bool usable_uncached(LatticeState s, PrimitiveId p) const {
    const LatticeState t = lattice.apply(s, p);
    if (!volume.contains(t.position)) return false;
    if constexpr (CursorMap<M>) {
      auto c = map.cursor();
      for (const auto& v : lattice.swath(p)) {
        const VoxelKey k = s.position + VoxelKey{v.dx, v.dy, v.dz};
        if (c.label(k) != Label::kFree && !exempted(k)) return false;
      }
    } else {
      for (const auto& v : lattice.swath(p))
        if (!free(s.position + VoxelKey{v.dx, v.dy, v.dz})) return false;
    }
    return true;
  }
};

// Whether the exemption at p changes any answer of a FreeSpace: some voxel
// of the body there is not known free. Usually the MAV stands in known free
// space (it flew there through swaths known free), and then a FreeSpace
// built with `exempt` = this answers the same without the exemption, and
// the edge cache need not bypass the states around p.
template <OccupancyMap M>
bool body_needs_exemption(const M& map, const Lattice& lattice, VoxelKey p) {
  for (const auto& b : lattice.body())
    if (map.label(p + VoxelKey{b.dx, b.dy, b.dz}) != Label::kFree) return true;
  return false;
}

}  // namespace excov
