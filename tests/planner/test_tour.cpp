// The tour solver (tour.hpp) against an exhaustive search written here
// (every order of the nodes after the start), on random asymmetric
// instances: raw random costs, shortest-path (metric) costs, lattice-like
// integer costs with turns, and with missing edges. Held-Karp must equal
// the exhaustive optimum everywhere; the local search (exact solving off)
// reaches it on the instances the test measures, each exception named;
// a warm start from an old order after goals came and went stays within a
// named tolerance of solving afresh; the checks; determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <random>

#include "excov/planner/tour.hpp"

using excov::TourOptions;
using excov::TourProblem;
using excov::TourRoute;

namespace {

constexpr double kInf = TourProblem::kNoEdge;

// The cheapest order over every permutation of the other nodes (costs
// summed left to right); kInf when every order needs a missing edge.
double exhaustive(const TourProblem& p) {
  std::vector<std::uint32_t> rest;
  for (std::uint32_t v = 0; v < p.size; ++v)
    if (v != p.start) rest.push_back(v);
  double best = kInf;
  do {
    double c = 0;
    std::uint32_t at = p.start;
    for (auto v : rest) c += p.at(at, v), at = v;
    best = std::min(best, c);
  } while (std::next_permutation(rest.begin(), rest.end()));
  return best;
}

enum class Kind { kRandom, kMetric, kLattice, kSparse };
const char* name(Kind k) {
  switch (k) {
    case Kind::kRandom: return "random";
    case Kind::kMetric: return "metric";
    case Kind::kLattice: return "lattice";
    case Kind::kSparse: return "sparse";
  }
  return "";
}

// Integer costs: uniform random (asymmetric, non-metric); their shortest-
// path closure (metric, asymmetric); points on a grid with a move cost per
// metre and a turn and climb cost that differ by direction (the lattice's
// kind); or random with 40 % of the edges missing.
TourProblem instance(Kind kind, std::uint32_t n, std::uint32_t seed) {
  std::mt19937 rng(seed * 7919 + n);
  TourProblem p;
  p.size = n;
  p.start = static_cast<std::uint32_t>(rng() % n);
  p.cost.assign(std::size_t{n} * n, 0);
  auto c = [&](std::uint32_t i, std::uint32_t j) -> double& { return p.cost[std::size_t{i} * n + j]; };
  if (kind == Kind::kLattice) {
    std::vector<std::array<int, 3>> pt(n);
    for (auto& q : pt) q = {static_cast<int>(rng() % 40), static_cast<int>(rng() % 30), static_cast<int>(rng() % 3)};
    for (std::uint32_t i = 0; i < n; ++i)
      for (std::uint32_t j = 0; j < n; ++j) {
        const int dx = pt[j][0] - pt[i][0], dy = pt[j][1] - pt[i][1], dz = pt[j][2] - pt[i][2];
        const double planar = std::abs(dx) + std::abs(dy);  // 8-connected-ish lattice: Manhattan in 0.2 m steps
        c(i, j) = std::round(200 * planar + (dz > 0 ? 900 : 400) * std::abs(dz) + (dx < 0 ? 300 : 0));
      }
  } else {
    for (std::uint32_t i = 0; i < n; ++i)
      for (std::uint32_t j = 0; j < n; ++j) c(i, j) = i == j ? 0 : static_cast<double>(1 + rng() % 1000);
    if (kind == Kind::kSparse)
      for (std::uint32_t i = 0; i < n; ++i)
        for (std::uint32_t j = 0; j < n; ++j)
          if (i != j && rng() % 10 < 4) c(i, j) = kInf;
    if (kind == Kind::kMetric)
      for (std::uint32_t k = 0; k < n; ++k)
        for (std::uint32_t i = 0; i < n; ++i)
          for (std::uint32_t j = 0; j < n; ++j) c(i, j) = std::min(c(i, j), c(i, k) + c(k, j));
  }
  return p;
}

TourOptions heuristic_only() {
  TourOptions o;
  o.exact_max_nodes = 0;
  return o;
}

}  // namespace

TEST(Tour, HeldKarpEqualsExhaustiveSearch) {
  int none = 0;
  for (Kind kind : {Kind::kRandom, Kind::kMetric, Kind::kLattice, Kind::kSparse})
    for (std::uint32_t n = 1; n <= 9; ++n)
      for (std::uint32_t seed = 1; seed <= 6; ++seed) {
        SCOPED_TRACE(std::string(name(kind)) + " n " + std::to_string(n) + " seed " + std::to_string(seed));
        const auto p = instance(kind, n, seed);
        const double best = exhaustive(p);
        const TourRoute t = excov::exact_tour(p);
        if (best == kInf) {
          EXPECT_TRUE(t.nodes.empty());
          ++none;
          continue;
        }
        ASSERT_EQ(excov::tour_error(p, t.nodes), "");
        EXPECT_TRUE(t.optimal);
        EXPECT_EQ(t.cost, best);
        EXPECT_EQ(t.cost, excov::tour_cost(p, t.nodes));
      }
  EXPECT_GT(none, 0) << "the sparse instances should include some without any tour";
}

TEST(Tour, LocalSearchReachesTheOptimumWhereMeasured) {
  // Where the local search (exact solving off, default options) stays above
  // Held-Karp's optimum, measured: "kind n seed" -> its cost. All four are
  // non-metric (raw random costs, missing edges); on the metric and the
  // lattice-like instances, the planner's kind, it finds every optimum.
  const std::map<std::string, double> above_optimum = {
      {"random 12 8", 1915},   // optimum 1755
      {"random 14 1", 960},    // optimum 913
      {"random 14 4", 1140},   // optimum 1004
      {"sparse 12 6", 2268}};  // optimum 2135
  std::size_t instances = 0;
  double worst = 1;
  for (Kind kind : {Kind::kRandom, Kind::kMetric, Kind::kLattice, Kind::kSparse})
    for (std::uint32_t n = 4; n <= 14; ++n)
      for (std::uint32_t seed = 1; seed <= 8; ++seed) {
        const std::string id = std::string(name(kind)) + " " + std::to_string(n) + " " + std::to_string(seed);
        SCOPED_TRACE(id);
        const auto p = instance(kind, n, seed);
        const TourRoute opt = excov::exact_tour(p), t = excov::solve_tour(p, heuristic_only());
        if (opt.nodes.empty()) {
          EXPECT_TRUE(t.nodes.empty()) << "a tour where Held-Karp proves there is none";
          continue;
        }
        ++instances;
        if (t.nodes.empty()) {
          ADD_FAILURE() << "no tour found; the optimum costs " << opt.cost;
          continue;
        }
        ASSERT_EQ(excov::tour_error(p, t.nodes), "");
        EXPECT_FALSE(t.optimal);
        EXPECT_GE(t.cost, opt.cost);
        worst = std::max(worst, t.cost / std::max(1.0, opt.cost));
        if (const auto it = above_optimum.find(id); it != above_optimum.end())
          EXPECT_EQ(t.cost, it->second) << "the measured exception changed: update the list";
        else
          EXPECT_EQ(t.cost, opt.cost) << "optimum " << opt.cost;
      }
  EXPECT_GT(instances, 300u);
  std::printf("local search: %zu instances, worst cost / optimum %.4f\n", instances, worst);
}

TEST(Tour, WarmStartAfterGoalsCameAndWentStaysCloseToAFreshSolve) {
  // 40 goals; then 5 of them gone and 6 new ones, the old order as the warm
  // start. The warm tour must be a tour of the new goals, and cost at most
  // kWarmTolerance more than a fresh solve (the local search from either
  // start ends in a local optimum; neither is proven).
  constexpr double kWarmTolerance = 0.02;
  double worst = 0;
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const auto full = instance(Kind::kLattice, 46, seed);
    // Old problem: nodes 0..39 (the start among them or not: take node 0).
    auto sub = [&](const std::vector<std::uint32_t>& ids) {
      TourProblem q;
      q.size = static_cast<std::uint32_t>(ids.size());
      q.start = 0;
      q.cost.resize(std::size_t{q.size} * q.size);
      for (std::uint32_t i = 0; i < q.size; ++i)
        for (std::uint32_t j = 0; j < q.size; ++j) q.cost[std::size_t{i} * q.size + j] = full.at(ids[i], ids[j]);
      return q;
    };
    std::vector<std::uint32_t> old_ids(40), new_ids;
    std::iota(old_ids.begin(), old_ids.end(), 0u);
    const TourRoute old_tour = excov::solve_tour(sub(old_ids));
    ASSERT_FALSE(old_tour.nodes.empty());
    for (std::uint32_t v = 0; v < 46; ++v)
      if (v == 0 || (v < 40 && v % 8 != 3) || v >= 40) new_ids.push_back(v);  // 5 gone (3, 11, 19, 27, 35), 6 new
    ASSERT_EQ(new_ids.size(), 41u);
    std::map<std::uint32_t, std::uint32_t> index_of;
    for (std::uint32_t i = 0; i < new_ids.size(); ++i) index_of[new_ids[i]] = i;
    std::vector<std::uint32_t> warm;
    for (auto v : old_tour.nodes)
      if (index_of.count(old_ids[v])) warm.push_back(index_of[old_ids[v]]);
    warm.push_back(9999);  // out of range: dropped
    warm.push_back(warm[1]);  // repeated: dropped
    const TourProblem q = sub(new_ids);
    const TourRoute fresh = excov::solve_tour(q), warmed = excov::solve_tour(q, {}, warm);
    ASSERT_EQ(excov::tour_error(q, warmed.nodes), "");
    ASSERT_EQ(excov::tour_error(q, fresh.nodes), "");
    const double ratio = warmed.cost / fresh.cost - 1;
    worst = std::max(worst, ratio);
    EXPECT_LE(ratio, kWarmTolerance) << "warm " << warmed.cost << ", fresh " << fresh.cost;
  }
  std::printf("warm start: worst %.4f above a fresh solve\n", worst);
}

TEST(Tour, MissingEdgesForceTheOnlyTourOrNone) {
  // A one-way chain 0 -> 3 -> 1 -> 4 -> 2 (every other edge missing), 20
  // nodes long so that the local search, not Held-Karp, answers.
  const std::uint32_t n = 20;
  std::vector<std::uint32_t> chain(n);
  std::iota(chain.begin(), chain.end(), 0u);
  std::mt19937 rng(5);
  std::shuffle(chain.begin() + 1, chain.end(), rng);
  TourProblem p;
  p.size = n;
  p.start = 0;
  p.cost.assign(std::size_t{n} * n, kInf);
  for (std::uint32_t i = 0; i + 1 < n; ++i) p.cost[std::size_t{chain[i]} * n + chain[i + 1]] = 10 + i;
  const TourRoute t = excov::solve_tour(p);
  ASSERT_EQ(excov::tour_error(p, t.nodes), "");
  EXPECT_EQ(t.nodes, chain);
  // Cut the chain: no tour.
  p.cost[std::size_t{chain[7]} * n + chain[8]] = kInf;
  EXPECT_TRUE(excov::solve_tour(p).nodes.empty());
  EXPECT_TRUE(excov::exact_tour(p).nodes.empty());  // n > kExactMaxNodes: refused
}

TEST(Tour, ChecksNameWhatIsWrong) {
  TourProblem p;
  EXPECT_EQ(excov::tour_problem_error(p), "size is 0 (the start is a node)");
  p.size = 2;
  p.cost = {0, 1, 2};
  EXPECT_EQ(excov::tour_problem_error(p), "cost has 3 entries, expected size*size = 4");
  p.cost = {0, 1, -2, 0};
  EXPECT_EQ(excov::tour_problem_error(p), "cost[1][0] is negative or NaN");
  p.cost = {0, 1, 2, 0};
  p.start = 2;
  EXPECT_EQ(excov::tour_problem_error(p), "start 2 is not a node (size 2)");
  EXPECT_TRUE(excov::solve_tour(p).nodes.empty());
  p.start = 1;
  EXPECT_EQ(excov::tour_error(p, {1, 0}), "");
  EXPECT_EQ(excov::tour_error(p, {0, 1}), "does not start at node 1");
  EXPECT_EQ(excov::tour_error(p, {1, 1}), "node 1 visited twice");
  EXPECT_EQ(excov::tour_error(p, {1}), "1 nodes, expected 2");
  EXPECT_EQ(excov::solve_tour(p).nodes, (std::vector<std::uint32_t>{1, 0}));
  EXPECT_EQ(excov::solve_tour(p).cost, 2);
}

TEST(Tour, DeterministicForASeedAndTheTimeLimitHolds) {
  const auto p = instance(Kind::kLattice, 120, 3);
  const TourRoute a = excov::solve_tour(p), b = excov::solve_tour(p);
  EXPECT_EQ(a.nodes, b.nodes);
  ASSERT_EQ(excov::tour_error(p, a.nodes), "");
  TourOptions o;
  o.iterations = 1000000;
  o.time_limit_ms = 200;
  const auto t0 = std::chrono::steady_clock::now();
  const TourRoute c = excov::solve_tour(p, o);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(excov::tour_error(p, c.nodes), "");
  EXPECT_LT(ms, 200 + 1000) << "the limit overshot by more than a second";
}
