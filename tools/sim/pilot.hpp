// What flies the MAV in a simulated run. After every executed state the run
// loop (pilot_run.hpp) asks the pilot for the next move, a primitive of the
// table's lattice, or for nothing, which ends the run. Pilots see the map
// the run builds from the depth images; only the scripted test pilot also
// sees the truth.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "excov/planner/lattice.hpp"
#include "excov/planner/planner.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "plan_pictures.hpp"
#include "truth_lattice.hpp"
#include "world_grid.hpp"

namespace excov::sim {

class Pilot {
 public:
  virtual ~Pilot() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  // The next move from `state`, or nothing: stop (stop_reason() says why).
  // The map is the MAV's own, just updated with the scan from `state`; a
  // pilot may record its bookkeeping there (the observed faces S).
  virtual std::optional<PrimitiveId> next(VoxelMap& map, LatticeState state) = 0;
  [[nodiscard]] virtual std::string stop_reason() const = 0;
  [[nodiscard]] virtual std::size_t replans() const { return 0; }
  // Per replan, where the planning time went.
  [[nodiscard]] virtual std::vector<ReplanTiming> timings() const { return {}; }
  // The planner's working memory at the end of the run, bytes (0: none).
  [[nodiscard]] virtual std::size_t scratch_bytes() const { return 0; }
  // Over the run: I(s) evaluated, I(s) taken from the planner's cache, and
  // candidates whose bound on I(s) ruled them out unevaluated.
  [[nodiscard]] virtual std::size_t gain_queries() const { return 0; }
  [[nodiscard]] virtual std::size_t gain_lookups() const { return 0; }
  [[nodiscard]] virtual std::size_t gain_skipped() const { return 0; }
};

// The scripted test pilot: a uniformly chosen move that is collision-free in
// the truth and ends inside the flight volume, straight moves twice as
// likely as turns.
class RandomWalkPilot final : public Pilot {
 public:
  RandomWalkPilot(const TruthLattice& truth, std::uint32_t seed) : truth_(truth), rng_(seed) {}
  [[nodiscard]] std::string name() const override { return "random-walk"; }
  std::optional<PrimitiveId> next(VoxelMap& map, LatticeState state) override;
  [[nodiscard]] std::string stop_reason() const override { return reason_; }

 private:
  const TruthLattice& truth_;
  std::mt19937 rng_;
  std::string reason_;
};

// A planner of the registry (planner_registry.hpp) on the run's map. After
// each scan the pilot records the observed faces in the map (the history
// S), as the MAV's own software does, then asks for the next move.
class PlannerPilot final : public Pilot {
 public:
  PlannerPilot(std::string name, std::unique_ptr<Planner> planner, KeyBox volume)
      : name_(std::move(name)), planner_(std::move(planner)), volume_(volume) {}
  [[nodiscard]] std::string name() const override { return name_; }
  std::optional<PrimitiveId> next(VoxelMap& map, LatticeState state) override;
  [[nodiscard]] std::string stop_reason() const override { return planner_->stop().text; }
  [[nodiscard]] const Planner& planner() const { return *planner_; }
  // When the planner keeps a trace (PlannerSettings::trace): the replan to
  // draw, and the map as it was then (at the MAV's height over the flight
  // volume). `picture_replan` picks it (1 = the first); 0 picks the most
  // telling one: the coverage path visiting the most sampled states, else
  // the longest path to a goal.
  void set_picture_replan(std::size_t n) { picture_replan_ = n; }
  [[nodiscard]] const std::optional<MapSlice>& traced_map() const { return traced_map_; }
  [[nodiscard]] const ReplanTrace& traced() const { return traced_; }
  [[nodiscard]] std::size_t replans() const override { return planner_->replans(); }
  [[nodiscard]] std::vector<ReplanTiming> timings() const override { return planner_->timings(); }
  [[nodiscard]] std::size_t scratch_bytes() const override { return planner_->scratch_bytes(); }
  [[nodiscard]] std::size_t gain_queries() const override { return planner_->gain_work().queries; }
  [[nodiscard]] std::size_t gain_lookups() const override { return planner_->gain_work().lookups; }
  [[nodiscard]] std::size_t gain_skipped() const override { return planner_->gain_work().skipped; }

 private:
  std::string name_;
  std::unique_ptr<Planner> planner_;
  KeyBox volume_;
  std::optional<MapSlice> traced_map_;
  ReplanTrace traced_;
  std::size_t picture_replan_ = 0;
};

}  // namespace excov::sim
