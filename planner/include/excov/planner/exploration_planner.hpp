// The exploration loop's planner (the paper's Section II-B/C): pick a goal
// by U1 (or the nearest candidate, for classic frontier exploration), fly
// the cheapest lattice path to it through known free space or the coverage
// path (coverage_path.hpp), and replan
//  - when the goal is reached,
//  - when a remaining step's swath is no longer known free,
//  - when the goal's I(s) has dropped below a fraction of its value at
//    selection (the map learned what was to be seen there).
// It stops when no reachable candidate has I(s) above the threshold (and,
// for the coverage path, when neither a far goal nor a finishing goal is
// left: PlannerOptions), and says why (StopReason::kNothingToExplore). States
// it has looked from are no candidates again, so an exploration of a finite
// space always ends. It keeps the planner contract (planner.hpp) and reads
// only the map the MAV builds, never any ground truth. Standard library
// only: it runs on the flight computer.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "excov/planner/coverage_path.hpp"
#include "excov/planner/goal_selection.hpp"
#include "excov/planner/planner.hpp"
#include "excov/planner/tour_goals.hpp"

namespace excov {

// How to fly to the goal: the shortest path (the paper's "gain" variant and
// classic frontier exploration) or the coverage path (the paper's algorithm).
enum class PathRule { kShortest, kCoverage };

struct PlannerOptions {
  GoalOptions goal;
  PathRule path = PathRule::kShortest;
  CoverageOptions coverage;           // for PathRule::kCoverage
  double replan_gain_fraction = 0.5;  // replan when I(goal) < this * I(goal) at selection
  KeyBox volume = kKeyRange;          // the flight volume: states outside are unreachable
  bool trace = false;                 // record each replan in detail in trace() (for pictures)
  // Finishing (PathRule::kCoverage only; our extension of the paper, which
  // stops when exploration is done): once no candidate has I(s) > min_gain,
  // fly coverage paths to coverage goals (select_coverage_goal) until no
  // sampled reachable state sees at least `finish_min_faces` unobserved
  // good faces. finish_samples = 0 turns it off (the paper's rule).
  std::uint32_t finish_samples = 200;
  std::uint32_t finish_min_faces = 50;
  // Far goals (PathRule::kCoverage only; our extension of the paper): once
  // no frontier candidate has I(s) > min_gain, and before finishing, every
  // reachable state is a candidate, by the same U1 over the same search
  // order, when it sees more than far_min_gain unknown voxels. They are the
  // states that see unknown space from afar: through a doorway or a gap the
  // body does not pass, or a hole in a scan, next to which no reachable
  // state stands. Off: the paper's candidates only.
  bool far_goals = true;
  std::uint32_t far_min_gain = 50;
  // Keep I(s) between replans (gain_cache.hpp), dropping the values a scan
  // may have changed. Exact when every change of the map is a scan passed to
  // observe() (or a region passed to map_changed()); the choices are the
  // same as without it, only faster.
  bool cache_gains = true;
  // Skip candidates whose upper bound on I(s) (gain_bound.hpp: unknown
  // voxels per 4^3 cell) cannot beat the best U1 so far. Exact under the
  // same contract as cache_gains; the choices are the same as without it.
  // Needs a bounded `volume` (it counts that volume's cells); with the
  // unbounded default it is not used.
  bool bound_gains = true;
  // I(s) reads the labels in place from a dense copy of the flight volume's
  // (gain_labels.hpp) instead of gathering each frustum's box from the map:
  // the same answers, under the same contract.
  bool dense_labels = true;
  // The same for edge usability (edge_cache.hpp), which the searches check
  // swath voxel by swath voxel: the largest part of a late replan.
  bool cache_edges = true;
  // The same for the frontier voxels near each position (frontier_index.hpp),
  // the candidate test of goal selection.
  bool cache_frontier = true;
  // The goal by a tour over everything left (tour_goals.hpp; the `tour`
  // planner, ours) instead of U1, far goals and finishing one at a time;
  // PathRule::kCoverage flies the coverage path to its first goal. Its
  // coverage samples, threshold and far goals are tour_goals'.
  bool tour = false;
  TourGoalOptions tour_goals;
};

class ExplorationPlanner : public PlannerCore {
 public:
  ExplorationPlanner(const Lattice& lattice, PlannerOptions options) : PlannerCore(lattice, options.volume), options_(options) {}

  // The next move from `state` with the map as it is now, or nothing: the
  // exploration is over (stop() says why).
  template <OccupancyMap M>
  std::optional<PrimitiveId> next(const M& map, LatticeState state) {
    if (!accepts(state, options_.volume)) return std::nullopt;
    const FreeSpace<M> space{map,
                             options_.volume,
                             lattice_,
                             body_needs_exemption(map, lattice_, state.position),
                             state.position,
                             options_.cache_edges ? &caches_.edges : nullptr,
                             &caches_.index};
    looked_.insert(state);  // the caller has just scanned from here
    if (!needs_replan(space, state)) return fly(state);
    const auto t0 = std::chrono::steady_clock::now();
    GoalOptions go = options_.goal;
    go.looked_from = &looked_;
    if (options_.cache_gains) go.gains = &caches_.gains;
    if (options_.bound_gains && caches_.bounds.counting()) go.bound = &caches_.bounds;
    if (options_.dense_labels && caches_.labels.dense()) go.labels = &caches_.labels;
    if (options_.bound_gains && caches_.far_bounds && caches_.far_bounds->counting() && caches_.far_bounds->leaves_out_sealed())
      go.far_bound = &*caches_.far_bounds;
    if (options_.cache_frontier) go.frontier = &caches_.frontier;
    const bool tracing = options_.trace;
    if (tracing) {
      trace_ = {};
      trace_.replan = replans_ + 1;
      trace_.from = state;
      go.trace = &trace_.candidates;
    }
    ReplanTiming timing;
    GoalChoice g;
    finishing_ = false;
    bool far = false;
    if (options_.tour) {
      TourChoice tc = select_tour_goal(space, state, go, options_.tour_goals, options_.coverage.seed + 0x70E + replans_, tour_memory_,
                                       search_, far_search_, queries_);
      g = tc.choice;
      finishing_ = g.goal && tc.kind == TourGoalKind::kCover;
      timing.tour_ms = tc.order_ms;
      timing.tour_goals = tc.goals.size();
      if (tracing) trace_.tour = std::move(tc.goals);
    } else {
      g = select_goal(space, state, go, search_, queries_);
    }
    add_selection_work(timing, g);
    if (!options_.tour && !g.goal && options_.path == PathRule::kCoverage && options_.far_goals) {
      const auto t1 = std::chrono::steady_clock::now();
      GoalOptions fo = go;
      fo.frontier_candidates = false;
      fo.min_gain = far_min_gain();
      if (fo.far_bound) fo.bound = fo.far_bound;
      // U1 found no goal, so its search ran whole (GoalChoice::search_complete): visit what it settled.
      g = g.search_complete ? select_goal_among(space, state, fo, search_, queries_) : select_goal(space, state, fo, search_, queries_);
      far = g.goal.has_value();
      add_selection_work(timing, g);
      timing.far_ms = detail::ms_since(t1);
    }
    if (!options_.tour && !g.goal && options_.path == PathRule::kCoverage && options_.finish_samples) {
      const auto t1 = std::chrono::steady_clock::now();
      // U1 (and the far goals') found no goal, so its search ran whole
      // (GoalChoice::search_complete): sample from it.
      g = select_coverage_goal_among(space, go, options_.finish_samples, options_.finish_min_faces,
                                     options_.coverage.seed + 0x5EED + replans_, search_, queries_);
      finishing_ = g.goal.has_value();
      timing.finish_ms = detail::ms_since(t1);
    }
    timing.goal_ms = detail::ms_since(t0);
    timing.solver = "shortest";
    ++replans_;
    last_ = g;
    path_.clear();
    step_ = 0;
    if (!g.goal) {
      goal_.reset();
      timing.total_ms = detail::ms_since(t0);
      timings_.push_back(timing);
      std::string why = "no reachable candidate goal has I(s) > " + std::to_string(options_.goal.min_gain);
      if (options_.tour) {
        if (options_.tour_goals.far_goals)
          why += ", no reachable state has I(s) > " + std::to_string(std::max(options_.goal.min_gain, options_.tour_goals.far_min_gain));
        why += ", and no sampled reachable state sees " + std::to_string(options_.tour_goals.min_faces) +
               " unobserved good faces: the tour is empty";
      } else {
        if (options_.path == PathRule::kCoverage && options_.far_goals)
          why += ", no reachable state has I(s) > " + std::to_string(far_min_gain());
        if (options_.path == PathRule::kCoverage && options_.finish_samples)
          why += ", and no sampled reachable state sees " + std::to_string(options_.finish_min_faces) + " unobserved good faces";
      }
      stop_with(StopReason::kNothingToExplore, std::move(why));
      return std::nullopt;
    }
    goal_ = g.goal;
    goal_gain_ = g.gain;
    if (options_.path == PathRule::kCoverage) {
      CoverageOptions co = options_.coverage;
      co.seed += replans_;  // a fresh sample each replan, the same on every replay
      CoveragePlan plan = plan_coverage_path(space, state, *g.goal, g.cost_ms, co, coverage_scratch_);
      path_ = plan.path;
      timing.sampling_ms = plan.sampling_ms;
      timing.weights_ms = plan.weights_ms;
      timing.costs_ms = plan.costs_ms;
      timing.solve_ms = plan.solve_ms;
      timing.solver = plan.solver;
      if (tracing) trace_.coverage = std::move(plan);
    } else {
      path_ = search_.path(*g.goal);
    }
    if (far) timing.solver += " (far)";
    if (finishing_) timing.solver += " (finishing)";
    timing.total_ms = detail::ms_since(t0);
    timings_.push_back(timing);
    if (tracing) {
      trace_.goal = g.goal;
      trace_.goal_cost_ms = g.cost_ms;
      trace_.shortest = search_.path(*g.goal);
      trace_.flown = path_;
    }
    if (path_.empty()) {  // cannot happen: the current state is never a candidate
      stop_with(StopReason::kInternal, "internal: empty path to the goal");
      return std::nullopt;
    }
    return fly(state);
  }

  // Memory of the planner's working state (searches, queries, caches,
  // coverage scratch), bytes: what a flight computer must set aside.
  [[nodiscard]] std::size_t scratch_bytes() const {
    return core_bytes() + search_.bytes() + far_search_.bytes() + coverage_scratch_.bytes() + path_.capacity() * sizeof(PrimitiveId) +
           tour_memory_.order.capacity() * sizeof(std::uint64_t) + tour_memory_.cover.capacity() * sizeof(LatticeState);
  }
  // The last replan in detail, when options.trace is set (replan 0: none yet).
  [[nodiscard]] const ReplanTrace& trace() const { return trace_; }
  [[nodiscard]] const ReplanTrace* trace_if_any() const { return options_.trace ? &trace_ : nullptr; }
  // The path of the last replan, from the state it was made at.
  [[nodiscard]] const std::vector<PrimitiveId>& path() const { return path_; }
  [[nodiscard]] const std::optional<LatticeState>& goal() const { return goal_; }
  [[nodiscard]] GainWork gain_work() const { return {gain_queries_total(), gain_lookups_total(), gain_skipped_total()}; }
  [[nodiscard]] const GoalChoice& last_choice() const { return last_; }
  // Over all replans' goal selections: I(s) evaluated, taken from the cache,
  // and not needed (the candidate's bound could not win).
  [[nodiscard]] std::size_t gain_queries_total() const { return total(&ReplanTiming::gain_queries); }
  [[nodiscard]] std::size_t gain_lookups_total() const { return total(&ReplanTiming::gain_lookups); }
  [[nodiscard]] std::size_t gain_skipped_total() const { return total(&ReplanTiming::gain_skipped); }

 private:
  // A count of the replans' goal selections, summed over the run.
  [[nodiscard]] std::size_t total(std::size_t ReplanTiming::*count) const {
    std::size_t n = 0;
    for (const ReplanTiming& t : timings_) n += t.*count;
    return n;
  }
  // A far goal must beat both thresholds.
  [[nodiscard]] std::uint32_t far_min_gain() const { return std::max(options_.goal.min_gain, options_.far_min_gain); }
  // A goal selection's work, added to the replan's (U1's, then the far goals').
  static void add_selection_work(ReplanTiming& t, const GoalChoice& g) {
    t.settled += g.states_settled;
    t.candidates += g.candidates_seen;
    t.gain_queries += g.gain_queries;
    t.gain_lookups += g.gain_lookups;
    t.gain_skipped += g.gain_skipped;
    t.gain_floored += g.gain_floored;
  }
  template <OccupancyMap M>
  bool needs_replan(const FreeSpace<M>& space, LatticeState state) {
    // Not where the last move ends (a MAV re-anchored after drifting off
    // the path): the rest of the path starts elsewhere.
    if (!goal_ || step_ >= path_.size() || state == *goal_ || state != expected_) return true;
    LatticeState s = state;
    for (std::size_t i = step_; i < path_.size(); ++i) {
      if (lattice_.primitive(path_[i]).start_yaw != s.yaw.value() || !space.usable(s, path_[i])) return true;
      s = lattice_.apply(s, path_[i]);
    }
    // The goal's value now: I(s), or C(s|S) for a finishing goal.
    const auto gain = finishing_ ? coverage_gain(space.map, lattice_.tables(), *goal_, queries_)
                                 : information_gain(GainView<M>{space.map, space.volume}, lattice_.tables(), *goal_, queries_);
    return !gain || gain.value() <= options_.goal.min_gain ||
           static_cast<double>(gain.value()) < options_.replan_gain_fraction * static_cast<double>(goal_gain_);
  }

  // The path's next move, and where it ends: the state the next call must
  // come from to go on along the path.
  PrimitiveId fly(LatticeState state) {
    const PrimitiveId p = path_[step_++];
    expected_ = lattice_.apply(state, p);
    return p;
  }

  PlannerOptions options_;
  LatticeState expected_{};
  SearchScratch search_;
  SearchScratch far_search_;  // the tour's far goal search (search_ keeps the full search from the MAV)
  TourMemory tour_memory_;
  std::vector<PrimitiveId> path_;
  std::size_t step_ = 0;
  std::optional<LatticeState> goal_;
  std::uint32_t goal_gain_ = 0;
  GoalChoice last_;
  bool finishing_ = false;  // the current goal is a coverage goal (its value is C, not I)
  CoverageScratch coverage_scratch_;
  ReplanTrace trace_;
};

}  // namespace excov
