// The CBC MIP (planner/cbc/) against an exhaustive search written here (the
// same definition as test_orienteering.cpp's: every start -> end path, every
// subset in every order, cost summed left to right <= budget * (1 + 1e-9)):
// equal and proven optimal on tiny instances; never worse than its warm
// start; its time limit kept, roughly; its errors.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>

#include "excov/planner/cbc_orienteering.hpp"
#include "excov/planner/orienteering.hpp"

using excov::CbcOptions;
using excov::OrienteeringProblem;
using excov::OrienteeringRoute;

namespace {

constexpr double kInf = OrienteeringProblem::kNoEdge;

std::int64_t exhaustive(const OrienteeringProblem& p) {
  std::vector<char> used(p.size, 0);
  used[p.start] = used[p.end] = 1;
  std::int64_t best = -1;
  auto c = [&](std::uint32_t i, std::uint32_t j) { return p.cost[std::size_t{i} * p.size + j]; };
  auto fits = [&](double cost) { return cost <= p.budget * (1 + 1e-9); };
  auto extend = [&](auto&& self, std::uint32_t last, double cost, std::uint64_t score) -> void {
    if (c(last, p.end) != kInf && fits(cost + c(last, p.end)))
      best = std::max<std::int64_t>(best, static_cast<std::int64_t>(score + p.score[p.end]));
    for (std::uint32_t v = 0; v < p.size; ++v) {
      if (used[v] || c(last, v) == kInf || !fits(cost + c(last, v))) continue;
      used[v] = 1;
      self(self, v, cost + c(last, v), score + p.score[v]);
      used[v] = 0;
    }
  };
  extend(extend, p.start, 0.0, p.score[p.start]);
  return best;
}

// Random instances: integer coordinates, Euclidean costs stretched by up to
// 2x (asymmetric), a third of the edges missing when `missing`.
OrienteeringProblem random_problem(std::mt19937_64& rng, std::uint32_t n, bool missing) {
  OrienteeringProblem p;
  p.size = n;
  p.start = static_cast<std::uint32_t>(rng() % n);
  p.end = (p.start + 1 + static_cast<std::uint32_t>(rng() % (n - 1))) % n;
  p.score.resize(n);
  for (auto& s : p.score) s = rng() % 4 == 0 ? 0 : 1 + rng() % 20;
  std::vector<double> x(n), y(n);
  for (std::uint32_t i = 0; i < n; ++i) x[i] = static_cast<double>(rng() % 101), y[i] = static_cast<double>(rng() % 101);
  p.cost.resize(std::size_t{n} * n);
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = 0; j < n; ++j) {
      const double e = std::sqrt((x[i] - x[j]) * (x[i] - x[j]) + (y[i] - y[j]) * (y[i] - y[j]));
      const double stretch = 1 + static_cast<double>(rng() >> 44) * 0x1.0p-20;
      p.cost[std::size_t{i} * n + j] = i == j ? 0 : (missing && rng() % 3 == 0) ? kInf : e * stretch;
    }
  const double direct = p.at(p.start, p.end) == kInf ? 100 : p.at(p.start, p.end);
  p.budget = direct * (0.9 + 3 * static_cast<double>(rng() >> 44) * 0x1.0p-20);
  return p;
}

}  // namespace

TEST(CbcOrienteering, EqualsExhaustiveOptimumAndProvesIt) {
  std::mt19937_64 rng(2015);
  int no_route = 0;
  for (int t = 0; t < 60; ++t) {
    const auto p = random_problem(rng, 3 + static_cast<std::uint32_t>(rng() % 6), t % 2 == 1);
    SCOPED_TRACE("instance " + std::to_string(t) + ":\n" + excov::write_orienteering(p));
    const std::int64_t best = exhaustive(p);
    const auto r = excov::solve_orienteering_cbc(p, {.time_limit_s = 20});
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_TRUE(r->proven_optimal) << r->status;
    if (best < 0) {
      ++no_route;
      EXPECT_TRUE(r->route.nodes.empty());
      continue;
    }
    ASSERT_EQ(excov::route_error(p, r->route), "") << r->status;
    EXPECT_EQ(static_cast<std::int64_t>(r->route.score), best);
    EXPECT_EQ(r->best_bound, static_cast<double>(best));
  }
  std::printf("  60 instances, %d without any route\n", no_route);
}

namespace {
const std::string kData = std::string(EXCOV_SOURCE_DIR) + "/../shared/data/orienteering/";
}

TEST(CbcOrienteering, NeverWorseThanTheWarmStartAndKeepsTheTimeLimit) {
  // Instances CBC does not solve in the limit: Tsiligirides set 3 at budgets
  // 30 and 60 (docs/benchmarks.md), or, without the shared data, random 40-node ones.
  std::vector<OrienteeringProblem> problems;
  for (const char* f : {"tsiligirides_problem_3_budget_030.txt", "tsiligirides_problem_3_budget_060.txt"})
    if (auto p = excov::read_orienteering(kData + f); p.ok()) problems.push_back(std::move(p.value()));
  if (problems.empty()) {
    std::printf("  %s absent: random instances instead\n", kData.c_str());
    std::mt19937_64 rng(7);
    for (int i = 0; i < 2; ++i) {
      auto p = random_problem(rng, 40, false);
      p.budget = 250;
      problems.push_back(std::move(p));
    }
  }
  for (const auto& p : problems) {
    // A weaker warm start than the heuristic's: its greedy start and first local search only.
    const OrienteeringRoute warm = excov::solve_orienteering(p, {.iterations = 0});
    ASSERT_EQ(excov::route_error(p, warm), "");
    const double limit = 0.5;
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = excov::solve_orienteering_cbc(p, {.time_limit_s = limit, .warm_start = &warm});
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_EQ(excov::route_error(p, r->route), "") << r->status;
    EXPECT_GE(r->route.score, warm.score) << r->status;
    EXPECT_GE(r->best_bound, static_cast<double>(r->route.score));
    // Roughly: CBC looks at the clock between nodes and cut rounds (measured
    // overshoot ~0.1 s); 2 s leaves room for a loaded machine.
    EXPECT_LT(s, limit + 2) << r->status;
    std::printf("  warm %llu -> cbc %llu (bound %.0f, %s) in %.2f s\n", static_cast<unsigned long long>(warm.score),
                static_cast<unsigned long long>(r->route.score), r->best_bound, r->status.c_str(), s);
  }
}

TEST(CbcOrienteering, NoRouteAndErrors) {
  OrienteeringProblem p;
  p.size = 3;
  p.start = 0;
  p.end = 1;
  p.score = {0, 0, 4};
  p.cost = {0, 5, 1, 5, 0, 5, 1, 1, 0};
  p.budget = 4.5;  // 0 -> 1 costs 5, 0 -> 2 -> 1 costs 2: the only route visits 2
  auto r = excov::solve_orienteering_cbc(p, {});
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->proven_optimal);
  EXPECT_EQ(r->route.nodes, (std::vector<std::uint32_t>{0, 2, 1}));
  p.budget = 1.5;  // nothing fits
  r = excov::solve_orienteering_cbc(p, {});
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->route.nodes.empty());
  EXPECT_TRUE(r->proven_optimal);
  EXPECT_EQ(r->status, "no route fits the budget");

  p.budget = 4.5;
  auto bad = p;
  bad.start = 7;
  EXPECT_EQ(excov::solve_orienteering_cbc(bad, {}).error().code, excov::ErrorCode::kBadArgument);
  const OrienteeringRoute wrong{{0, 1}, 0, 5};  // over the budget
  const auto w = excov::solve_orienteering_cbc(p, {.warm_start = &wrong});
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.error().message.rfind("warm start: ", 0), 0u) << w.error().message;
  EXPECT_FALSE(excov::solve_orienteering_cbc(p, {.time_limit_s = 0}).ok());
}
