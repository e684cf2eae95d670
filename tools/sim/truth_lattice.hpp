// The state lattice against the ground truth: the runtime's Lattice (the
// table's primitives and swaths, the one lattice of the code base) run over
// the truth instead of the MAV's map. The run loop checks executed moves
// with it, the random-walk pilot flies it and the observable-faces bound
// enumerates its reachable states; a planner flies the same lattice but
// checks moves against its own map, never the truth.
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <vector>

#include "excov/planner/free_space.hpp"
#include "excov/planner/lattice.hpp"
#include "excov/runtime/lattice_state.hpp"
#include "world_grid.hpp"

namespace excov::sim {

// The truth as an OccupancyMap: occupied where the world is, free elsewhere
// (outside the grid too: a move there is kept out by the flight volume, not
// by imagined walls). It has no observed faces: nothing is recorded on it.
struct TruthMap {
  const WorldGrid& world;
  [[nodiscard]] std::uint32_t voxel_size_um() const { return world.voxel_size_um(); }
  [[nodiscard]] KeyBox key_range() const { return kKeyRange; }
  [[nodiscard]] Label label(VoxelKey k) const { return world.occupied(k) ? Label::kOccupied : Label::kFree; }
  [[nodiscard]] std::uint8_t observed_faces(VoxelKey) const { return 0; }
  void mark_faces_observed(VoxelKey, std::uint8_t) {}
};

class TruthLattice {
 public:
  // `volume`: the flight volume (states outside are unreachable); the
  // world's box by default (world_volume).
  TruthLattice(const WorldGrid& truth, const Lattice& lattice, KeyBox volume);
  TruthLattice(const WorldGrid& truth, const Lattice& lattice);

  [[nodiscard]] const Lattice& lattice() const { return lattice_; }
  [[nodiscard]] const WorldGrid& truth() const { return truth_; }
  [[nodiscard]] KeyBox volume() const { return volume_; }
  [[nodiscard]] FreeSpace<TruthMap> space() const { return {map_, volume_, lattice_}; }
  // No voxel of the move's swath, placed at `from`, is occupied in the truth
  // (a collision, when an executed move fails it).
  [[nodiscard]] bool swath_free(VoxelKey from, PrimitiveId p) const;
  // The move is collision-free and ends inside the flight volume.
  [[nodiscard]] bool usable(LatticeState from, PrimitiveId p) const { return space().usable(from, p); }
  // Every state reachable from `start` by usable moves, the start first, in
  // the order a search from it settles them.
  [[nodiscard]] std::vector<LatticeState> reachable(LatticeState start) const;
  // Whether the body can stand at `p` and get away: every turn in place from
  // every yaw is collision-free (so it fits at any heading) and some straight
  // move from yaw 0 is usable too.
  [[nodiscard]] bool can_start_at(VoxelKey p) const;
  // The position nearest to `from` (same height, then by distance, then by
  // key) where the body can start; nothing when no voxel of that height will do.
  [[nodiscard]] std::optional<VoxelKey> nearest_start(VoxelKey from) const;

 private:
  const WorldGrid& truth_;
  const Lattice& lattice_;
  KeyBox volume_;
  TruthMap map_;
};

// The flight volume of a world by default: its box.
inline KeyBox world_volume(const WorldGrid& w) { return {w.min(), w.max()}; }

}  // namespace excov::sim
