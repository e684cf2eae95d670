// The coverage path (the paper's Section II-C, submodular orienteering,
// linearised): from the current state a to the goal b, a path of cost at
// most B = kappa * l_min(a, b) that sees as many good unobserved faces as
// possible.
//  1. The budget region: every state s with l(a, s) + l(s, b) <= B
//     (budget_region.hpp).
//  2. N of its states sampled at random (seeded), as the paper does.
//  3. Weights w_i = C(s_i | S ∪ {s_1..s_{i-1}}), the sequential marginal
//     coverage, on an ObservedOverlay: the map's history S is read, never
//     written.
//  4. An orienteering instance over a, b and the samples with the
//     shortest-path costs between them (asymmetric), solved by our heuristic
//     (orienteering.hpp) and optionally by a second solver (the CBC MIP,
//     outside the flight build) warm-started from the heuristic's route.
//  5. The path stitches the shortest paths between the chosen states: every
//     step a real primitive whose swath is known free now.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "excov/planner/budget_region.hpp"
#include "excov/planner/detail/split_mix.hpp"
#include "excov/planner/observed_overlay.hpp"
#include "excov/planner/orienteering.hpp"
#include "excov/runtime/queries.hpp"

namespace excov {

// A second orienteering solver: gets the instance and the heuristic's route
// (a warm start), returns its best route (empty nodes: none found).
using OrienteeringSolver = std::function<OrienteeringRoute(const OrienteeringProblem&, const OrienteeringRoute& warm)>;

struct CoverageOptions {
  double kappa = 1.5;             // B = kappa * l_min(a, b)
  std::uint32_t samples = 40;     // N
  std::uint64_t seed = 1;         // sampling; the planner adds the replan count
  OrienteeringOptions heuristic;  // our solver's settings
  OrienteeringSolver solver;      // optional second solver (e.g. CBC)
  std::string solver_name = "heuristic";
  // Called with each instance solved, to save and replay it (optional).
  std::function<void(const OrienteeringProblem&)> record;
};

struct CoveragePlan {
  std::vector<PrimitiveId> path;        // a -> b, flown in this order
  std::vector<LatticeState> samples;    // the N sampled states, in sampling order
  std::vector<std::uint32_t> weights;   // w_i of each sample
  std::vector<LatticeState> waypoints;  // the samples the route visits, in order
  std::uint64_t shortest_ms = 0, budget_ms = 0, cost_ms = 0;
  std::uint64_t predicted = 0;          // sum of the visited samples' weights
  std::size_t region_states = 0, region_edges = 0;
  std::string solver;                   // whose route was taken
  double sampling_ms = 0, weights_ms = 0, costs_ms = 0, solve_ms = 0;
};

// Working memory of plan_coverage_path, owned by the caller and reused.
struct CoverageScratch {
  SearchScratch forward, backward;
  BudgetRegion region;
  QueryScratch queries;
  std::vector<std::uint64_t> dist;
  std::vector<std::uint32_t> parent;
  [[nodiscard]] std::size_t bytes() const {
    return forward.bytes() + backward.bytes() + region.bytes() + queries.bytes() + dist.capacity() * 8 + parent.capacity() * 4;
  }
};

namespace detail {
inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace detail

// The coverage path from a to b (b reachable at cost shortest_ms > 0). When
// no sampled state fits the budget, the path is the shortest one.
template <OccupancyMap M>
CoveragePlan plan_coverage_path(const FreeSpace<M>& space, LatticeState a, LatticeState b, std::uint64_t shortest_ms,
                                const CoverageOptions& o, CoverageScratch& sc) {
  CoveragePlan plan;
  plan.shortest_ms = shortest_ms;
  plan.budget_ms = static_cast<std::uint64_t>(o.kappa * static_cast<double>(shortest_ms));
  plan.solver = "shortest";
  auto t0 = std::chrono::steady_clock::now();
  BudgetRegion& region = sc.region;
  region.build(space, a, b, plan.budget_ms, sc.forward, sc.backward);
  plan.region_states = region.size();
  plan.region_edges = region.edge_count();
  if (region.end() == BudgetRegion::kNone) return plan;  // cannot happen: b is reachable within l_min <= B

  // Sampling without replacement (a partial Fisher-Yates over node ids).
  std::vector<std::uint32_t> pool;
  for (std::uint32_t n = 0; n < region.size(); ++n)
    if (n != region.start() && n != region.end()) pool.push_back(n);
  detail::sample_without_replacement(pool, o.samples, o.seed);
  plan.sampling_ms = detail::ms_since(t0);

  // Weights: sequential marginal coverage on an overlay of the map.
  t0 = std::chrono::steady_clock::now();
  ObservedOverlay<M> overlay(space.map);
  const Tables& t = space.lattice.tables();
  for (const std::uint32_t n : pool) {
    const auto w = mark_observed(overlay, t, region.state(n), sc.queries);
    plan.samples.push_back(region.state(n));
    plan.weights.push_back(w ? w.value() : 0);
  }
  plan.weights_ms = detail::ms_since(t0);

  // The instance: node 0 = a, 1 = b, 2 + i = sample i.
  t0 = std::chrono::steady_clock::now();
  std::vector<std::uint32_t> node_of{region.start(), region.end()};
  node_of.insert(node_of.end(), pool.begin(), pool.end());
  OrienteeringProblem p;
  p.size = static_cast<std::uint32_t>(node_of.size());
  p.start = 0;
  p.end = 1;
  p.budget = static_cast<double>(plan.budget_ms);
  p.cost.assign(std::size_t{p.size} * p.size, OrienteeringProblem::kNoEdge);
  p.score.assign(p.size, 0);
  for (std::size_t i = 0; i < pool.size(); ++i) p.score[2 + i] = plan.weights[i];
  for (std::uint32_t i = 0; i < p.size; ++i) {
    if (i == 1) continue;  // nothing leaves b
    region.shortest_from(node_of[i], sc.dist, sc.parent);
    for (std::uint32_t j = 1; j < p.size; ++j)
      if (j != i && sc.dist[node_of[j]] != kUnreachable) p.cost[std::size_t{i} * p.size + j] = static_cast<double>(sc.dist[node_of[j]]);
  }
  // Close the matrix under paths through other nodes (Floyd-Warshall): a leg
  // the pruned searches left out, or over-estimated, lies on no route within
  // the budget (a route reaches u no sooner than l(a, u) and needs l(v, b)
  // after v), so this changes no feasible route; it only makes the instance
  // metric, which our heuristic's insertion moves rely on.
  for (std::uint32_t k = 0; k < p.size; ++k)
    for (std::uint32_t i = 0; i < p.size; ++i) {
      const double ik = p.cost[std::size_t{i} * p.size + k];
      if (i == k || ik == OrienteeringProblem::kNoEdge) continue;
      for (std::uint32_t j = 0; j < p.size; ++j) {
        double& ij = p.cost[std::size_t{i} * p.size + j];
        if (j != i && j != k && ik + p.cost[std::size_t{k} * p.size + j] < ij) ij = ik + p.cost[std::size_t{k} * p.size + j];
      }
    }
  plan.costs_ms = detail::ms_since(t0);

  t0 = std::chrono::steady_clock::now();
  OrienteeringRoute route = solve_orienteering(p, o.heuristic);
  plan.solver = "heuristic";
  if (o.solver && !route.nodes.empty()) {
    OrienteeringRoute other = o.solver(p, route);
    if (!other.nodes.empty() && route_error(p, other).empty() && other.score > route.score) {
      route = std::move(other);
      plan.solver = o.solver_name;
    }
  }
  plan.solve_ms = detail::ms_since(t0);
  if (o.record) o.record(p);
  if (route.nodes.size() < 2) route.nodes = {0, 1};  // the budget holds the shortest path at least

  // Stitch the legs: each is the region's shortest path, whose cost is the
  // instance's on any route within the budget (see the closure above).
  auto stitch = [&](const std::vector<std::uint32_t>& nodes) {
    plan.path.clear(), plan.waypoints.clear();
    plan.cost_ms = plan.predicted = 0;
    for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
      const std::uint32_t u = node_of[nodes[i]], v = node_of[nodes[i + 1]];
      region.shortest_from(u, sc.dist, sc.parent, v);
      if (sc.dist[v] == kUnreachable) return false;
      plan.cost_ms += sc.dist[v];
      const auto leg = region.path(u, v, sc.parent);
      plan.path.insert(plan.path.end(), leg.begin(), leg.end());
      if (nodes[i + 1] >= 2) {
        plan.waypoints.push_back(region.state(v));
        plan.predicted += p.score[nodes[i + 1]];
      }
    }
    return plan.cost_ms <= plan.budget_ms;
  };
  if (!stitch(route.nodes)) {  // cannot happen; never fly a path over the budget
    plan.solver = "shortest";
    stitch({0, 1});
  }
  return plan;
}

}  // namespace excov
