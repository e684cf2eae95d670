// The orienteering problem the coverage planner linearises into (Heng et al.
// 2015, Sec. II-C): nodes with scores, asymmetric travel costs between them,
// a path from `start` to `end` whose cost is within `budget` and whose score
// (the sum of the scores of the nodes it visits, start and end included) is
// as large as possible. NP-hard; solve_orienteering is our heuristic (the one
// that flies), planner/cbc/ has an exact MIP for the ground (not on board).
//
// Units are the caller's (the planner uses milliseconds). Nothing here
// throws on bad input: problem_error / route_error say what is wrong, the
// reader returns an Error naming the file and line. Standard library only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "excov/runtime/result.hpp"

namespace excov {

// Nodes 0..size-1. cost(i, j): travel from i to j (asymmetric in general); a
// value of kNoEdge (= +infinity) means no edge. Costs are >= 0. The diagonal
// is never read.
struct OrienteeringProblem {
  static constexpr double kNoEdge = std::numeric_limits<double>::infinity();
  std::uint32_t size = 0;
  std::vector<double> cost;          // size*size, row-major
  std::vector<std::uint64_t> score;  // per node; start/end usually 0
  std::uint32_t start = 0, end = 1;  // start != end
  double budget = 0;                 // >= 0; +infinity: no limit
  [[nodiscard]] double at(std::uint32_t i, std::uint32_t j) const { return cost[std::size_t{i} * size + j]; }
};

struct OrienteeringRoute {
  std::vector<std::uint32_t> nodes;  // start first, end last, no repeats; empty: no route (see solve_orienteering)
  std::uint64_t score = 0;           // sum of score[n] over nodes
  double cost = 0;                   // route_cost(p, nodes)
};

// The budget test every solver and route_error use: cost <= budget * (1 +
// kBudgetTolerance). A budget is often itself a sum of edge costs (a route
// that just fits, summed in another order, or by a MIP solver) and may
// differ from the route's left-to-right sum in the last bits; 1e-9 relative
// absorbs that and is nothing a planner would notice (1 us in 1000 s). On
// the Tsiligirides sets it changes no result: no route found there comes
// within 1e-6 of its budget (docs/runtime.md).
inline constexpr double kBudgetTolerance = 1e-9;
[[nodiscard]] inline bool within_budget(double cost, double budget) { return cost <= budget * (1 + kBudgetTolerance); }

// Cost of visiting `nodes` in order: the edge costs summed left to right (the
// one summation order, so that every solver and checker gets the same bits);
// kNoEdge when an edge is missing. Nodes must be < p.size.
[[nodiscard]] double route_cost(const OrienteeringProblem& p, const std::vector<std::uint32_t>& nodes);
[[nodiscard]] std::uint64_t route_score(const OrienteeringProblem& p, const std::vector<std::uint32_t>& nodes);

// Empty when r is a valid route of p (start first, end last, no repeats,
// every edge exists, within_budget, score equal to the recomputed one, cost
// equal to route_cost up to 1e-12 relative, i.e. another summation order);
// else what is wrong. The empty route is not a route: "empty route".
[[nodiscard]] std::string route_error(const OrienteeringProblem& p, const OrienteeringRoute& r);

// Checks p: size >= 2, cost.size() == size*size and score.size() == size,
// start/end < size and different, every off-diagonal cost >= 0 or kNoEdge
// (no NaN, no negative), budget >= 0 and not NaN, the total score fits in 64
// bits. The message names the field (e.g. "cost[2][5]: expected >= 0 or
// inf, got -1"). Empty when fine.
[[nodiscard]] std::string problem_error(const OrienteeringProblem& p);

// Cheapest costs from the start to every node (not through the end: routes
// end there) and from every node to the end (not through the start);
// kNoEdge where there is none. A node can be on a route within the budget
// only if from_start + to_end fits it, an edge i -> j only if from_start[i]
// + cost(i, j) + to_end[j] does: both solvers prune with this. parent[k]:
// k's predecessor on a cheapest path from the start (kNoParent at the start
// and where unreachable). p must be valid (problem_error empty).
struct OrienteeringReach {
  static constexpr std::uint32_t kNoParent = ~std::uint32_t{0};
  std::vector<double> from_start, to_end;
  std::vector<std::uint32_t> parent;
  // Whether k (not the start or the end) lies on some start -> end path
  // whose cost fits the budget (with twice the tolerance: the sums here are
  // in another order than a route's).
  [[nodiscard]] bool usable(const OrienteeringProblem& p, std::uint32_t k) const {
    return k != p.start && k != p.end && from_start[k] + to_end[k] <= p.budget * (1 + 2 * kBudgetTolerance);
  }
};
[[nodiscard]] OrienteeringReach orienteering_reach(const OrienteeringProblem& p);

struct OrienteeringOptions {
  std::uint64_t seed = 1;
  std::uint32_t iterations = 200;   // iterated-local-search rounds; deterministic per seed
  // 0: none. A cap on the whole solve, setup included, for every instance
  // size (checked between rounds and inside each step's passes); results
  // then may depend on speed. The route returned is valid either way.
  double time_limit_ms = 0;
};

// Our heuristic: greedy insertion by score per added cost, then iterated
// local search (2-opt and or-opt to cut cost; insert and replace moves to
// raise score; perturbation: remove a random run of nodes, longer once the
// walk is stuck, refill with noisy ratios and without the removed nodes).
// On instances that break the triangle inequality (missing edges, raw
// non-metric costs) it also inserts pairs of nodes, a zero-score bridge
// included, but no longer chains: there it can miss the optimum (measured
// in tests/runtime/test_orienteering.cpp); on metric ones (shortest-path
// costs, as the planner builds them) it found the optimum of every small
// instance tested and of the 35 the planner saved on the office. Ties are
// broken by node index and position, randomness is our own splitmix64, and
// the file is compiled without floating-point contraction: the same problem
// and options give the same route on every platform and standard library
// (time_limit_ms aside).
//
// Always returns a valid route, or the empty route (nodes empty, score 0,
// cost 0) when there is none: when p is invalid (problem_error) or when even
// the cheapest path from start to end exceeds the budget. When the direct
// edge start -> end is missing or too long, the route starts from the
// cheapest path instead.
[[nodiscard]] OrienteeringRoute solve_orienteering(const OrienteeringProblem& p, const OrienteeringOptions& o = {});

// The heuristic's cost moves alone (2-opt and or-opt, runs of 1-3 nodes
// either way round) on a route whose nodes are fixed, until neither
// improves: the same nodes, start first and end last, at most the cost it
// had. For solvers that order a given set of nodes (tour.hpp). A route
// over p.budget is returned as it is (+infinity: no budget).
[[nodiscard]] std::vector<std::uint32_t> improve_route_cost(const OrienteeringProblem& p, std::vector<std::uint32_t> nodes,
                                                            double time_limit_ms = 0);

// File I/O. Two formats, told apart by the first line:
//  - ours, for asymmetric instances (docs/runtime.md, "Orienteering"):
//      excov-orienteering 1
//      size N / start S / end E / budget B     (one keyword and value a line)
//      scores s_0 ... s_{N-1}
//      costs                                   (then N rows of N numbers; "inf": no edge)
//    Blank lines and lines starting with '#' are skipped.
//  - Tsiligirides' (first line "Tmax P", then "x y score" a point; point 0
//    is the start, point 1 the end; Euclidean costs; P must be 1).
// Errors: kIo when the file cannot be read (or is not a regular file),
// kInvalidTable for bad contents, always "FILE:LINE: field 'NAME': expected
// ..., got '...'". An instance of more than `max_nodes` nodes is refused
// before its cost matrix (8 bytes a pair) is built.
inline constexpr std::uint32_t kDefaultMaxOrienteeringNodes = 1u << 14;  // a 2 GiB cost matrix
Result<OrienteeringProblem> read_orienteering(const std::string& path, std::uint32_t max_nodes = kDefaultMaxOrienteeringNodes);
// The same from text already in memory; `name` stands for the file in messages.
Result<OrienteeringProblem> parse_orienteering(std::string_view text, const std::string& name,
                                               std::uint32_t max_nodes = kDefaultMaxOrienteeringNodes);
// Our format; read back it gives the same problem bit for bit (doubles are
// written with 17 significant digits, locale-independent).
[[nodiscard]] std::string write_orienteering(const OrienteeringProblem& p);

}  // namespace excov
