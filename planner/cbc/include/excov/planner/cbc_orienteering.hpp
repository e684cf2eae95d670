// The orienteering problem as a MIP, solved by COIN-OR CBC: an exact solver
// for the ground (benchmarks, checking the heuristic, excov-sim), never on
// the flight build (CBC is optional and is not cross-compiled; the target
// excov::cbc exists only when pkg-config finds cbc, Debian
// coinor-libcbc-dev).
//
// Formulation (Vansteenwegen, Souffriau, Van Oudheusden 2011, "The
// orienteering problem: a survey", Eq. 1-7, directed): binary x_ij per edge
// (none into the start or out of the end), binary y_k per node visited,
// flow: one edge out of the start, one into the end, in(k) = out(k) = y_k;
// the budget sum c_ij x_ij <= budget * (1 + kBudgetTolerance), the same
// test as route_error; Miller-Tucker-Zemlin subtour elimination with
// continuous u_k in [1, m]; maximise sum score_k y_k. Nodes and edges that no
// route within the budget can use (orienteering_reach) are left out, and
// x_ij + x_ji <= 1 is added (valid, tightens the LP).
#pragma once

#include <cstddef>
#include <string>

#include "excov/planner/orienteering.hpp"
#include "excov/runtime/result.hpp"

namespace excov {

struct CbcOptions {
  double time_limit_s = 3;                       // wall clock, > 0
  const OrienteeringRoute* warm_start = nullptr;  // a valid route of the problem (route_error empty), or none
  bool log = false;                               // CBC's own log on stdout
};

struct CbcResult {
  OrienteeringRoute route;      // the best route found (route_error-valid), never worse than the warm start;
                                // empty when there is none (no route fits the budget, or none found in time)
  bool proven_optimal = false;  // CBC closed the gap: no route scores more
  double best_bound = 0;        // an upper bound on the score (equals route.score when proven optimal)
  std::size_t nodes = 0;        // branch-and-bound nodes
  double ms = 0;                // wall time, model building included
  std::string status;           // "optimal", "time limit", "no route fits the budget", ...
};

// One thread, quiet unless o.log. Errors (kBadArgument): an invalid problem,
// an invalid warm start, a time limit <= 0. A route CBC returns that fails
// route_error (its tolerances are looser than ours) is not returned: the
// warm start is, and `status` says so.
Result<CbcResult> solve_orienteering_cbc(const OrienteeringProblem& p, const CbcOptions& o);

}  // namespace excov
