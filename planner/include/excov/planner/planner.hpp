// The contract every planner of the library keeps. The exploration loop
// (the simulator's run loop, OnboardExplorer) drives any of them the same
// way: after each scan from a lattice state it calls observe(map, state),
// then next(map, state) for the move to fly, or for nothing: the
// exploration is over, and stop() says why. A planner reads only the map
// the MAV builds, never any ground truth.
//
//   PlannerFor<P, M>  the contract as a concept, for code templated on the
//                     map type (any OccupancyMap)
//   Planner           the same behind a virtual interface over VoxelMap,
//                     the map the simulator and OnboardExplorer keep: what
//                     the registry (planner_registry.hpp) makes by name
//   PlannerCore       what every planner shares, written once: the
//                     lattice, the query scratch, the caches kept exact by
//                     observe() and map_changed(), the states looked from,
//                     the replans' timings and the stop
// Standard library only.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "excov/planner/coverage_path.hpp"
#include "excov/planner/goal_selection.hpp"
#include "excov/planner/lattice.hpp"
#include "excov/planner/planner_caches.hpp"
#include "excov/planner/state_index.hpp"
#include "excov/planner/tour_goals.hpp"
#include "excov/runtime/queries.hpp"
#include "excov/runtime/voxel_map.hpp"

namespace excov {

// Why a planner stopped (Planner::stop()); its text carries the numbers.
enum class StopReason : std::uint8_t {
  kNotStopped,
  kNothingToExplore,  // no reachable goal of any kind the planner looks for is left
  kNoBranch,          // nbv: no branch of its tree has a gain above the threshold
  kBadStart,          // asked from a state outside the flight volume, or at a yaw the table lacks
  kInternal,          // a bug: a chosen goal without a path to it
};
[[nodiscard]] constexpr std::string_view to_string(StopReason r) {
  switch (r) {
    case StopReason::kNotStopped: return "not stopped";
    case StopReason::kNothingToExplore: return "nothing left to explore";
    case StopReason::kNoBranch: return "no branch with a gain";
    case StopReason::kBadStart: return "a state it cannot plan from";
    case StopReason::kInternal: return "internal error";
  }
  return "?";
}
struct Stop {
  StopReason reason = StopReason::kNotStopped;
  std::string text;  // the reason with its thresholds, as the reports print it
};

// Where one replan's time went, milliseconds (coverage parts 0 for the
// shortest path).
struct ReplanTiming {
  double goal_ms = 0, sampling_ms = 0, weights_ms = 0, costs_ms = 0, solve_ms = 0, total_ms = 0;
  // The parts of goal_ms spent choosing a far goal (after U1 over the
  // frontier candidates found none) and a finishing goal (after that).
  double far_ms = 0, finish_ms = 0;
  // The part of goal_ms ordering the tour's goals (the `tour` planner:
  // coarse distances and the tour's update), and how many goals it ordered.
  double tour_ms = 0;
  std::size_t tour_goals = 0;
  std::string solver;  // "shortest", "heuristic", "nbv" or the second solver's name
  // The U1 selection's work: states settled, candidates reached, I(s)
  // evaluated, taken from the cache, and ruled out by the bound; and of
  // those evaluated, how many stopped at their floor (information_gain_above).
  std::size_t settled = 0, candidates = 0, gain_queries = 0, gain_lookups = 0, gain_skipped = 0, gain_floored = 0;
};

// Over all replans: I(s) evaluated, taken from the cache, and candidates
// whose bound ruled them out unevaluated.
struct GainWork {
  std::size_t queries = 0, lookups = 0, skipped = 0;
};

// One replan in detail, for pictures (paper Figs. 2 and 4).
struct ReplanTrace {
  std::size_t replan = 0;                  // 0: nothing recorded
  LatticeState from;
  std::vector<CandidateScore> candidates;  // every candidate goal evaluated
  std::optional<LatticeState> goal;
  std::uint64_t goal_cost_ms = 0;          // l_min(from, goal)
  std::vector<PrimitiveId> shortest;       // the shortest path to the goal
  std::vector<PrimitiveId> flown;          // the path chosen (shortest or coverage)
  CoveragePlan coverage;                   // the coverage path's, when it made one
  std::vector<TourGoal> tour;              // the tour planner's goals, in tour order
};

template <class P, class M>
concept PlannerFor = OccupancyMap<M> && requires(P p, const P cp, M& map, const M& cmap, LatticeState s, const KeyBox& box) {
  p.observe(map, s);
  p.map_changed(box);
  { p.next(cmap, s) } -> std::same_as<std::optional<PrimitiveId>>;
  { cp.stop() } -> std::convertible_to<const Stop&>;
  { cp.replans() } -> std::convertible_to<std::size_t>;
  { cp.timings() } -> std::convertible_to<const std::vector<ReplanTiming>&>;
  { cp.scratch_bytes() } -> std::convertible_to<std::size_t>;
};

// What every planner shares. A planner derives from it and implements next().
class PlannerCore {
 public:
  PlannerCore(const Lattice& lattice, const KeyBox& volume)
      : lattice_(lattice), queries_(lattice.tables()), caches_(lattice, volume), looked_(caches_.index) {}
  PlannerCore(const PlannerCore&) = delete;
  PlannerCore& operator=(const PlannerCore&) = delete;

  // Records in the map the faces the scan from `state` has observed (the
  // history S of C(s|S)); call it after integrating each scan. It also
  // tells the caches where the map's labels changed
  // (PlannerCaches::map_observed).
  template <OccupancyMap M>
  void observe(M& map, LatticeState state) {
    (void)mark_observed(map, lattice_.tables(), state, queries_);
    caches_.map_observed(map, state);
  }
  // The map's labels may have changed inside `box` by other means than a
  // scan passed to observe() (a scan from off the lattice, a map merge).
  void map_changed(const KeyBox& box) { caches_.map_changed(box); }

  [[nodiscard]] const Stop& stop() const { return stop_; }
  [[nodiscard]] std::size_t replans() const { return replans_; }
  // Per replan: its total time, where it went, and whose route it flew.
  [[nodiscard]] const std::vector<ReplanTiming>& timings() const { return timings_; }
  // Every state next() was called at (no goal again: a voxel a scan could
  // not resolve must not draw the MAV back forever).
  [[nodiscard]] const StateSet& looked_from() const { return looked_; }
  [[nodiscard]] const Lattice& lattice() const { return lattice_; }

 protected:
  // Memory of what the core keeps (queries, caches, looked-from set), bytes.
  [[nodiscard]] std::size_t core_bytes() const { return queries_.bytes() + caches_.bytes() + looked_.bytes(); }
  void stop_with(StopReason reason, std::string text) { stop_ = {reason, std::move(text)}; }
  // Whether the planner can plan from `s`: at a yaw of the table, inside
  // `volume`. Otherwise it stops with kBadStart saying which.
  bool accepts(LatticeState s, const KeyBox& volume) {
    const auto key = [](VoxelKey k) {
      return "(" + std::to_string(k.x) + ", " + std::to_string(k.y) + ", " + std::to_string(k.z) + ")";
    };
    if (s.yaw.value() >= lattice_.yaw_count()) {
      stop_with(StopReason::kBadStart, "yaw " + std::to_string(s.yaw.value()) + " is not a yaw of the table (it has " +
                                           std::to_string(lattice_.yaw_count()) + ")");
      return false;
    }
    if (!volume.contains(s.position)) {
      stop_with(StopReason::kBadStart, "the state at voxel " + key(s.position) + " is outside the flight volume " + key(volume.min) +
                                           " to " + key(volume.max));
      return false;
    }
    return true;
  }

  const Lattice& lattice_;
  QueryScratch queries_;
  PlannerCaches caches_;
  StateSet looked_;
  std::vector<ReplanTiming> timings_;
  std::size_t replans_ = 0;
  Stop stop_;
};

// A planner behind one interface over VoxelMap (what the registry makes).
class Planner {
 public:
  virtual ~Planner() = default;
  virtual void observe(VoxelMap& map, LatticeState state) = 0;
  virtual void map_changed(const KeyBox& box) = 0;
  virtual std::optional<PrimitiveId> next(const VoxelMap& map, LatticeState state) = 0;
  [[nodiscard]] virtual const Stop& stop() const = 0;
  [[nodiscard]] virtual std::size_t replans() const = 0;
  [[nodiscard]] virtual const std::vector<ReplanTiming>& timings() const = 0;
  // The planner's working memory, bytes: what a flight computer must set aside.
  [[nodiscard]] virtual std::size_t scratch_bytes() const = 0;
  [[nodiscard]] virtual GainWork gain_work() const = 0;
  // The moves planned from where the last replan was made, and its goal
  // (empty, nothing: none). next() flies them in order until it replans.
  [[nodiscard]] virtual const std::vector<PrimitiveId>& path() const = 0;
  [[nodiscard]] virtual std::optional<LatticeState> goal() const = 0;
  // The last replan in detail when the planner records one (options'
  // trace), else nullptr.
  [[nodiscard]] virtual const ReplanTrace* trace() const { return nullptr; }
};

// Any planner P of the library as a Planner.
template <PlannerFor<VoxelMap> P>
class PlannerModel final : public Planner {
 public:
  template <class... Args>
  explicit PlannerModel(Args&&... args) : p_(std::forward<Args>(args)...) {}
  void observe(VoxelMap& map, LatticeState s) override { p_.observe(map, s); }
  void map_changed(const KeyBox& box) override { p_.map_changed(box); }
  std::optional<PrimitiveId> next(const VoxelMap& map, LatticeState s) override { return p_.next(map, s); }
  [[nodiscard]] const Stop& stop() const override { return p_.stop(); }
  [[nodiscard]] std::size_t replans() const override { return p_.replans(); }
  [[nodiscard]] const std::vector<ReplanTiming>& timings() const override { return p_.timings(); }
  [[nodiscard]] std::size_t scratch_bytes() const override { return p_.scratch_bytes(); }
  [[nodiscard]] GainWork gain_work() const override { return p_.gain_work(); }
  [[nodiscard]] const std::vector<PrimitiveId>& path() const override { return p_.path(); }
  [[nodiscard]] std::optional<LatticeState> goal() const override { return p_.goal(); }
  [[nodiscard]] const ReplanTrace* trace() const override { return p_.trace_if_any(); }
  [[nodiscard]] const P& planner() const { return p_; }

 private:
  P p_;
};

}  // namespace excov
