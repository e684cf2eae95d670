// The exploration loop's planner (the paper's Section II-B): pick a goal by
// U1 (or the nearest candidate, for classic frontier exploration), fly the
// cheapest lattice path to it through known free space, and replan
//  - when the goal is reached,
//  - when a remaining step's swath is no longer known free,
//  - when the goal's I(s) has dropped below a fraction of its value at
//    selection (the map learned what was to be seen there).
// It stops when no reachable candidate has I(s) above the threshold, and
// says why. States it has looked from are no candidates again, so an
// exploration of a finite space always ends. It reads only the map the MAV builds, never any ground truth.
// Standard library only: it runs on the flight computer.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_set>
#include <vector>

#include "excov/runtime/goal_selection.hpp"

namespace excov {

struct PlannerOptions {
  GoalOptions goal;
  double replan_gain_fraction = 0.5;  // replan when I(goal) < this * I(goal) at selection
  KeyBox volume = kKeyRange;          // the flight volume: states outside are unreachable
};

class ExplorationPlanner {
 public:
  ExplorationPlanner(const Lattice& lattice, PlannerOptions options)
      : lattice_(lattice), options_(options), queries_(lattice.tables()) {}

  // The next move from `state` with the map as it is now, or nothing: the
  // exploration is over (stop_reason() says why).
  template <OccupancyMap M>
  std::optional<PrimitiveId> next(const M& map, LatticeState state) {
    const FreeSpace<M> space{map, options_.volume, lattice_, true, state.position};
    looked_.insert(state);  // the caller has just scanned from here
    if (!needs_replan(space, state)) return path_[step_++];
    const auto t0 = std::chrono::steady_clock::now();
    GoalOptions go = options_.goal;
    go.looked_from = &looked_;
    const GoalChoice g = select_goal(space, state, go, search_, queries_);
    plan_ms_.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    ++replans_;
    last_ = g;
    path_.clear();
    step_ = 0;
    if (!g.goal) {
      goal_.reset();
      stop_reason_ = "no reachable candidate goal has I(s) > " + std::to_string(options_.goal.min_gain);
      return std::nullopt;
    }
    goal_ = g.goal;
    goal_gain_ = g.gain;
    path_ = search_.path(*g.goal);
    if (path_.empty()) {  // cannot happen: the current state is never a candidate
      stop_reason_ = "internal: empty path to the goal";
      return std::nullopt;
    }
    return path_[step_++];
  }

  [[nodiscard]] const std::string& stop_reason() const { return stop_reason_; }
  [[nodiscard]] std::size_t replans() const { return replans_; }
  [[nodiscard]] const std::vector<double>& plan_ms() const { return plan_ms_; }
  [[nodiscard]] const std::optional<LatticeState>& goal() const { return goal_; }
  [[nodiscard]] const GoalChoice& last_choice() const { return last_; }

 private:
  template <OccupancyMap M>
  bool needs_replan(const FreeSpace<M>& space, LatticeState state) {
    if (!goal_ || step_ >= path_.size() || state == *goal_) return true;
    LatticeState s = state;
    for (std::size_t i = step_; i < path_.size(); ++i) {
      if (lattice_.primitive(path_[i]).start_yaw != s.yaw.value() || !space.usable(s, path_[i])) return true;
      s = lattice_.apply(s, path_[i]);
    }
    const auto gain = information_gain(space.map, lattice_.tables(), *goal_, queries_);
    return !gain || gain.value() <= options_.goal.min_gain ||
           static_cast<double>(gain.value()) < options_.replan_gain_fraction * static_cast<double>(goal_gain_);
  }

  const Lattice& lattice_;
  PlannerOptions options_;
  SearchScratch search_;
  QueryScratch queries_;
  std::vector<PrimitiveId> path_;
  std::size_t step_ = 0;
  std::optional<LatticeState> goal_;
  std::uint32_t goal_gain_ = 0;
  GoalChoice last_;
  std::size_t replans_ = 0;
  std::vector<double> plan_ms_;
  std::string stop_reason_;
  std::unordered_set<LatticeState> looked_;  // every state next() was called at
};

}  // namespace excov
