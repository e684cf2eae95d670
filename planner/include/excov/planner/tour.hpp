// The tour: an order over goals that visits every one of them, shortest in
// flight time. An open asymmetric travelling-salesman path: from a fixed
// start through every other node once, ending anywhere (the MAV does not
// come back). Costs are asymmetric (turns and climbs differ by direction)
// and some pairs may have no path at all.
//
//   TourProblem p;                          // size, row-major cost, start
//   auto t = solve_tour(p);                 // t.nodes: start first, every node once
//   auto u = solve_tour(q, {}, t.nodes);    // q: goals changed; warm start from the old order
//
// Up to TourOptions::exact_max_nodes nodes the optimum (Held-Karp dynamic
// programming); above, an iterated local search: cheapest insertion (from
// the warm order when there is one), the orienteering heuristic's cost
// moves (2-opt, or-opt; orienteering.hpp), and double-bridge perturbations
// (segments swapped, none reversed: the asymmetric costs stay whole),
// keeping the best. Deterministic for a problem, options and warm order
// (time_limit_ms aside).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace excov {

struct TourProblem {
  static constexpr double kNoEdge = std::numeric_limits<double>::infinity();
  std::uint32_t size = 0;
  std::vector<double> cost;  // size*size, row-major, >= 0 or kNoEdge; the diagonal is not read
  std::uint32_t start = 0;
  [[nodiscard]] double at(std::uint32_t i, std::uint32_t j) const { return cost[std::size_t{i} * size + j]; }
};

struct TourOptions {
  std::uint64_t seed = 1;
  std::uint32_t iterations = 200;      // perturbation rounds of the local search
  double time_limit_ms = 0;            // 0: none; else the rounds stop at it
  std::uint32_t exact_max_nodes = 12;  // solve exactly up to this many nodes (at most kExactMaxNodes)
};

struct TourRoute {
  std::vector<std::uint32_t> nodes;  // start first, then every other node once; empty: no tour (see solve_tour)
  double cost = 0;                   // tour_cost(p, nodes)
  bool optimal = false;              // proven: the exact solver's answer
};

// The most nodes exact_tour takes (its table has 2^(n-1) (n-1) entries).
inline constexpr std::uint32_t kExactMaxNodes = 16;

// Empty when p is well formed, else what is wrong (size 0, a cost matrix of
// another size, a negative or NaN cost, start out of range).
[[nodiscard]] std::string tour_problem_error(const TourProblem& p);
// The edge costs of `nodes` in order, summed left to right; kNoEdge when an
// edge is missing.
[[nodiscard]] double tour_cost(const TourProblem& p, const std::vector<std::uint32_t>& nodes);
// Empty when `nodes` is a tour of p: starts at p.start, every node exactly
// once, every edge present; else what is wrong.
[[nodiscard]] std::string tour_error(const TourProblem& p, const std::vector<std::uint32_t>& nodes);

// A tour of p, or the empty route when p is invalid or no order visits every
// node over existing edges. `warm`: a previous order (node ids of p; ids out
// of range or repeated are dropped, missing nodes inserted where cheapest),
// the local search's start instead of a fresh construction.
[[nodiscard]] TourRoute solve_tour(const TourProblem& p, const TourOptions& o = {}, const std::vector<std::uint32_t>& warm = {});

// The optimum by Held-Karp dynamic programming, ties broken towards the
// smaller node id at each step; p.size <= kExactMaxNodes (else the empty
// route). The empty route too when no tour exists.
[[nodiscard]] TourRoute exact_tour(const TourProblem& p);

}  // namespace excov
