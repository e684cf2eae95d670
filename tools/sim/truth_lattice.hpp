// The state lattice against the ground truth: the config's motion primitives
// with their swaths, which moves are collision-free in the truth, and which
// lattice states can be reached from the start at all. The pilot flies it and
// the observable-faces bound enumerates it; a planner flies the same moves
// but checks them against its own map, not the truth.
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <vector>

#include "camera_model.hpp"
#include "config.hpp"
#include "excov/runtime/lattice_state.hpp"
#include "motion_primitives.hpp"
#include "world_grid.hpp"

namespace excov::sim {

// A start the body cannot use (names the position and why).
struct StartError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class TruthLattice {
 public:
  TruthLattice(const gen::Config& config, const gen::CameraModel& camera);

  [[nodiscard]] const std::vector<gen::MotionPrimitive>& primitives() const { return prims_; }
  [[nodiscard]] int yaw_count() const { return yaw_count_; }
  // True when no voxel of the move's swath, placed at `from`, is occupied in the truth.
  [[nodiscard]] static bool swath_free(const WorldGrid& truth, VoxelKey from, const gen::MotionPrimitive& p);
  // The moves that start at yaw `yaw` (a contiguous run of primitives()).
  [[nodiscard]] std::pair<std::size_t, std::size_t> moves_of_yaw(YawBin yaw) const { return by_yaw_[yaw.value()]; }
  // Every state reachable from `start` by collision-free moves, in BFS order
  // (the start first). Only positions inside the truth grid are kept.
  [[nodiscard]] std::vector<LatticeState> reachable(const WorldGrid& truth, LatticeState start) const;
  // Whether the body can stand at `p` and get away: every turn in place from
  // every yaw is collision-free (so it fits at any heading) and some straight
  // move from yaw 0 is too.
  [[nodiscard]] bool can_start_at(const WorldGrid& truth, VoxelKey p) const;
  // The position nearest to `from` (same height, then by distance, then by
  // key) where the body can start; nothing when no voxel of that height will do.
  [[nodiscard]] std::optional<VoxelKey> nearest_start(const WorldGrid& truth, VoxelKey from) const;

 private:
  std::vector<gen::MotionPrimitive> prims_;
  std::vector<std::pair<std::size_t, std::size_t>> by_yaw_;
  int yaw_count_ = 0;
};

}  // namespace excov::sim
