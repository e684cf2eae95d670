#include "excov/planner/planner_registry.hpp"

#include <array>

namespace excov {

namespace {

PlannerOptions exploration_options(const PlannerSettings& s, GoalRule rule, PathRule path) {
  PlannerOptions po = s.exploration;
  po.volume = s.volume;
  po.goal.rule = rule;
  po.path = path;
  po.coverage.seed = s.seed;
  po.trace = s.trace;
  return po;
}

template <GoalRule kRule, PathRule kPath>
std::unique_ptr<Planner> make_exploration(const Lattice& lattice, const PlannerSettings& s) {
  return std::make_unique<PlannerModel<ExplorationPlanner>>(lattice, exploration_options(s, kRule, kPath));
}

std::unique_ptr<Planner> make_tour(const Lattice& lattice, const PlannerSettings& s) {
  PlannerOptions po = exploration_options(s, GoalRule::kUtility, PathRule::kCoverage);
  po.tour = true;
  po.tour_goals.coverage_samples = po.finish_samples ? po.finish_samples : po.tour_goals.coverage_samples;
  po.tour_goals.min_faces = po.finish_min_faces;
  po.tour_goals.far_goals = po.far_goals;
  po.tour_goals.far_min_gain = po.far_min_gain;
  return std::make_unique<PlannerModel<ExplorationPlanner>>(lattice, po);
}

std::unique_ptr<Planner> make_nbv(const Lattice& lattice, const PlannerSettings& s) {
  NbvOptions no;
  no.lambda_per_s = s.exploration.goal.lambda_per_s;
  no.min_gain = s.exploration.goal.min_gain;
  no.seed = s.seed;
  no.volume = s.volume;
  no.caches = s.exploration.cache_gains && s.exploration.cache_edges;  // nbv's are one switch
  return std::make_unique<PlannerModel<NbvPlanner>>(lattice, no);
}

const std::array<PlannerInfo, 5> kPlanners{{
    {"frontier",
     "nearest frontier goal, shortest path: classic frontier exploration (Holz et al. 2010), the paper's baseline",
     {"min_gain", "replan_fraction"},
     false,
     &make_exploration<GoalRule::kNearest, PathRule::kShortest>},
    {"gain",
     "best U1 goal, shortest path: the paper's variant",
     {"lambda", "min_gain", "replan_fraction"},
     false,
     &make_exploration<GoalRule::kUtility, PathRule::kShortest>},
    {"coverage",
     "best U1 goal, coverage path: the paper's algorithm (then far and finishing goals, ours)",
     {"lambda", "min_gain", "replan_fraction", "kappa", "samples", "solver", "time_limit_s", "finish_samples",
      "finish_min_faces", "far_goals", "far_min_gain", "seed"},
     true,
     &make_exploration<GoalRule::kUtility, PathRule::kCoverage>},
    {"nbv",
     "an NBVP-style receding-horizon tree (Bircher et al. 2016; ours, not in the paper)",
     {"lambda", "min_gain", "seed"},
     true,
     &make_nbv},
    {"tour",
     "one tour over everything left (frontier clusters and unseen faces), coverage path to its first goal (ours, not in the paper)",
     {"lambda", "min_gain", "replan_fraction", "kappa", "samples", "solver", "time_limit_s", "finish_samples",
      "finish_min_faces", "far_goals", "far_min_gain", "seed"},
     true,
     &make_tour},
}};

}  // namespace

std::span<const PlannerInfo> planner_registry() { return kPlanners; }

const PlannerInfo* find_planner(std::string_view name) {
  for (const PlannerInfo& p : kPlanners)
    if (p.name == name) return &p;
  return nullptr;
}

std::vector<std::string> planner_names() {
  std::vector<std::string> out;
  for (const PlannerInfo& p : kPlanners) out.emplace_back(p.name);
  return out;
}

}  // namespace excov
