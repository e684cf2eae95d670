// What flies the MAV in a simulated run. After every executed state the run
// loop (pilot_run.hpp) asks the pilot for the next move, as an index into
// the lattice's primitives (the table's PrimitiveId and the truth lattice's
// index are the same move: both come from one config's make_primitives), or
// for nothing, which ends the run. Pilots see the map the run builds from
// the depth images; only the scripted test pilot also sees the truth.
#pragma once

#include <cstddef>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "excov/runtime/exploration_planner.hpp"
#include "excov/runtime/lattice.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "truth_lattice.hpp"
#include "world_grid.hpp"

namespace excov::sim {

class Pilot {
 public:
  virtual ~Pilot() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  // The next move from `state`, or nothing: stop (stop_reason() says why).
  virtual std::optional<std::size_t> next(const VoxelMap& map, LatticeState state) = 0;
  [[nodiscard]] virtual std::string stop_reason() const = 0;
  [[nodiscard]] virtual std::size_t replans() const { return 0; }
  [[nodiscard]] virtual std::vector<double> plan_ms() const { return {}; }
};

// The scripted test pilot: a uniformly chosen move that is collision-free in
// the truth and ends inside the flight volume, straight moves twice as
// likely as turns.
class RandomWalkPilot final : public Pilot {
 public:
  RandomWalkPilot(const WorldGrid& truth, const TruthLattice& lattice, KeyBox volume, std::uint32_t seed)
      : truth_(truth), lattice_(lattice), volume_(volume), rng_(seed) {}
  [[nodiscard]] std::string name() const override { return "random-walk"; }
  std::optional<std::size_t> next(const VoxelMap& map, LatticeState state) override;
  [[nodiscard]] std::string stop_reason() const override { return reason_; }

 private:
  const WorldGrid& truth_;
  const TruthLattice& lattice_;
  KeyBox volume_;
  std::mt19937 rng_;
  std::string reason_;
};

// The planners: ExplorationPlanner on the runtime's lattice over the run's
// map. "frontier" flies to the nearest candidate goal, "gain" to the best U1.
class PlannerPilot final : public Pilot {
 public:
  // Throws std::invalid_argument when the table's primitives are not the
  // truth lattice's (a table of another config).
  PlannerPilot(std::string name, const Lattice& lattice, const TruthLattice& truth_lattice, PlannerOptions options);
  [[nodiscard]] std::string name() const override { return name_; }
  std::optional<std::size_t> next(const VoxelMap& map, LatticeState state) override;
  [[nodiscard]] std::string stop_reason() const override { return planner_.stop_reason(); }
  [[nodiscard]] std::size_t replans() const override { return planner_.replans(); }
  [[nodiscard]] std::vector<double> plan_ms() const override { return planner_.plan_ms(); }

 private:
  std::string name_;
  ExplorationPlanner planner_;
};

}  // namespace excov::sim
