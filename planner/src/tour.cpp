// The tour (tour.hpp): checks, Held-Karp, and the iterated local search on
// the orienteering heuristic's cost moves. Standard library only.
#include "excov/planner/tour.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "excov/planner/detail/split_mix.hpp"
#include "excov/planner/orienteering.hpp"

namespace excov {

std::string tour_problem_error(const TourProblem& p) {
  if (p.size == 0) return "size is 0 (the start is a node)";
  if (p.cost.size() != std::size_t{p.size} * p.size)
    return "cost has " + std::to_string(p.cost.size()) + " entries, expected size*size = " + std::to_string(std::size_t{p.size} * p.size);
  if (p.start >= p.size) return "start " + std::to_string(p.start) + " is not a node (size " + std::to_string(p.size) + ")";
  for (std::uint32_t i = 0; i < p.size; ++i)
    for (std::uint32_t j = 0; j < p.size; ++j)
      if (i != j && (std::isnan(p.at(i, j)) || p.at(i, j) < 0))
        return "cost[" + std::to_string(i) + "][" + std::to_string(j) + "] is negative or NaN";
  return "";
}

double tour_cost(const TourProblem& p, const std::vector<std::uint32_t>& nodes) {
  double c = 0;
  for (std::size_t i = 1; i < nodes.size(); ++i) c += p.at(nodes[i - 1], nodes[i]);
  return c;
}

std::string tour_error(const TourProblem& p, const std::vector<std::uint32_t>& nodes) {
  if (nodes.size() != p.size) return std::to_string(nodes.size()) + " nodes, expected " + std::to_string(p.size);
  if (nodes.empty() || nodes[0] != p.start) return "does not start at node " + std::to_string(p.start);
  std::vector<char> seen(p.size, 0);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const auto v = nodes[i];
    if (v >= p.size) return "node " + std::to_string(v) + " does not exist";
    if (seen[v]++) return "node " + std::to_string(v) + " visited twice";
    if (i && p.at(nodes[i - 1], v) == TourProblem::kNoEdge)
      return "no edge " + std::to_string(nodes[i - 1]) + " -> " + std::to_string(v);
  }
  return "";
}

TourRoute exact_tour(const TourProblem& p) {
  if (!tour_problem_error(p).empty() || p.size > kExactMaxNodes) return {};
  if (p.size == 1) return {{p.start}, 0, true};
  // The other nodes as 0..m-1; dp[mask][j]: cheapest path from the start
  // through exactly the nodes of mask, ending at j (in mask).
  std::vector<std::uint32_t> other;
  for (std::uint32_t v = 0; v < p.size; ++v)
    if (v != p.start) other.push_back(v);
  const std::size_t m = other.size(), full = (std::size_t{1} << m) - 1;
  constexpr double kInf = TourProblem::kNoEdge;
  std::vector<double> dp((full + 1) * m, kInf);
  std::vector<std::uint8_t> from((full + 1) * m, 0xff);
  for (std::size_t j = 0; j < m; ++j) dp[(std::size_t{1} << j) * m + j] = p.at(p.start, other[j]);
  for (std::size_t mask = 1; mask <= full; ++mask)
    for (std::size_t j = 0; j < m; ++j) {
      const double here = dp[mask * m + j];
      if (!(mask >> j & 1) || here == kInf) continue;
      for (std::size_t k = 0; k < m; ++k) {
        if (mask >> k & 1) continue;
        const double c = p.at(other[j], other[k]);
        if (c == kInf) continue;
        const std::size_t to = (mask | std::size_t{1} << k) * m + k;
        if (here + c < dp[to]) dp[to] = here + c, from[to] = static_cast<std::uint8_t>(j);
      }
    }
  std::size_t end = m;
  for (std::size_t j = 0; j < m; ++j)
    if (dp[full * m + j] != kInf && (end == m || dp[full * m + j] < dp[full * m + end])) end = j;
  if (end == m) return {};
  std::vector<std::uint32_t> rev;
  for (std::size_t mask = full, j = end;;) {
    rev.push_back(other[j]);
    const std::size_t before = mask & ~(std::size_t{1} << j);
    if (before == 0) break;
    j = from[mask * m + j];
    mask = before;
  }
  rev.push_back(p.start);
  std::reverse(rev.begin(), rev.end());
  return {rev, tour_cost(p, rev), true};
}

namespace {

// The open path as an orienteering route with a fixed end: a dummy node
// that every node reaches for free and that leads nowhere. Missing edges
// cost more than every existing one together, so the search avoids them
// and a tour that still needs one is no tour.
struct AsRoute {
  OrienteeringProblem op;
  double missing = 0;
};
AsRoute as_route(const TourProblem& p) {
  AsRoute r;
  double sum = 0;
  for (std::uint32_t i = 0; i < p.size; ++i)
    for (std::uint32_t j = 0; j < p.size; ++j)
      if (i != j && p.at(i, j) != TourProblem::kNoEdge) sum += p.at(i, j);
  r.missing = 2 * sum + 1;
  const std::uint32_t n = p.size + 1, end = p.size;
  r.op.size = n;
  r.op.cost.assign(std::size_t{n} * n, r.missing);
  r.op.score.assign(n, 0);
  for (std::uint32_t i = 0; i < p.size; ++i) {
    for (std::uint32_t j = 0; j < p.size; ++j)
      if (i != j && p.at(i, j) != TourProblem::kNoEdge) r.op.cost[std::size_t{i} * n + j] = p.at(i, j);
    r.op.cost[std::size_t{i} * n + end] = 0;
  }
  r.op.start = p.start;
  r.op.end = end;
  r.op.budget = OrienteeringProblem::kNoEdge;
  return r;
}

// Inserts every node of p not on seq (start ... end) where it adds least,
// the cheapest first.
void cheapest_insertion(const OrienteeringProblem& op, std::vector<std::uint32_t>& seq) {
  std::vector<char> on(op.size, 0);
  for (auto v : seq) on[v] = 1;
  for (;;) {
    double best = OrienteeringProblem::kNoEdge;
    std::uint32_t bv = 0;
    std::size_t bk = 0;
    bool any = false;
    for (std::uint32_t v = 0; v < op.size; ++v) {
      if (on[v]) continue;
      for (std::size_t k = 0; k + 1 < seq.size(); ++k) {
        const double d = op.at(seq[k], v) + op.at(v, seq[k + 1]) - op.at(seq[k], seq[k + 1]);
        if (!any || d < best) best = d, bv = v, bk = k, any = true;
      }
    }
    if (!any) return;
    seq.insert(seq.begin() + static_cast<std::ptrdiff_t>(bk) + 1, bv);
    on[bv] = 1;
  }
}

}  // namespace

TourRoute solve_tour(const TourProblem& p, const TourOptions& o, const std::vector<std::uint32_t>& warm) {
  if (!tour_problem_error(p).empty()) return {};
  if (p.size <= std::min(o.exact_max_nodes, kExactMaxNodes)) return exact_tour(p);
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(); };
  auto left = [&] { return o.time_limit_ms > 0 ? std::max(1e-3, o.time_limit_ms - elapsed()) : 0.0; };
  const AsRoute r = as_route(p);
  const std::uint32_t end = p.size;
  std::vector<std::uint32_t> seq{p.start};
  std::vector<char> on(p.size, 0);
  on[p.start] = 1;
  for (auto v : warm)
    if (v < p.size && !on[v]) seq.push_back(v), on[v] = 1;
  seq.push_back(end);
  cheapest_insertion(r.op, seq);
  seq = improve_route_cost(r.op, std::move(seq), left());
  double best_cost = route_cost(r.op, seq);
  std::vector<std::uint32_t> best = seq;
  detail::SplitMix64 rng{o.seed};
  const std::size_t m = p.size - 1;  // the nodes between the start and the dummy end
  for (std::uint32_t it = 0; it < o.iterations && m >= 3; ++it) {
    if (o.time_limit_ms > 0 && elapsed() > o.time_limit_ms) break;
    // Double bridge: start A B C end -> start A C B end (B and C non-empty).
    const std::size_t c1 = rng.below(m - 1), c2 = c1 + 1 + rng.below(m - 1 - c1), c3 = c2 + 1 + rng.below(m - c2);
    std::vector<std::uint32_t> cand;
    cand.reserve(best.size());
    cand.push_back(best[0]);
    const auto at = [&](std::size_t i) { return best.begin() + 1 + static_cast<std::ptrdiff_t>(i); };
    cand.insert(cand.end(), at(0), at(c1));
    cand.insert(cand.end(), at(c2), at(c3));
    cand.insert(cand.end(), at(c1), at(c2));
    cand.insert(cand.end(), at(c3), best.end());
    cand = improve_route_cost(r.op, std::move(cand), left());
    const double c = route_cost(r.op, cand);
    if (c < best_cost - 1e-9 * std::max(1.0, best_cost)) best_cost = c, best = std::move(cand);
  }
  best.pop_back();  // the dummy end
  TourRoute t{best, tour_cost(p, best), false};
  if (t.cost == TourProblem::kNoEdge || best_cost >= r.missing) return {};
  return t;
}

}  // namespace excov
