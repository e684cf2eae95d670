// The orienteering heuristic against an exhaustive search written here
// (every start -> end path, every subset in every order), on random small
// instances: Euclidean, asymmetric, non-metric, with missing edges, with
// integer costs like the planner's. Then the checks, determinism, the two
// file formats (round trip, corrupt files) and the Tsiligirides sets
// against their best-known scores (../shared/data/orienteering, skipped
// when absent).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include <unistd.h>

#include "excov/planner/orienteering.hpp"

using excov::OrienteeringOptions;
using excov::OrienteeringProblem;
using excov::OrienteeringRoute;

namespace {

constexpr double kInf = OrienteeringProblem::kNoEdge;

// ---- the reference -----------------------------------------------------------

// Best score over every path start -> ... -> end that visits each node at
// most once, with cost (summed left to right) <= budget * (1 + 1e-9), the
// tolerance orienteering.hpp documents. -1 when there is no such path.
struct Exhaustive {
  const OrienteeringProblem& p;
  std::vector<char> used;
  std::int64_t best = -1;
  std::uint64_t paths = 0;

  explicit Exhaustive(const OrienteeringProblem& problem) : p(problem), used(problem.size, 0) {
    used[p.start] = 1;
    used[p.end] = 1;
    extend(p.start, 0.0, p.score[p.start]);
  }
  double c(std::uint32_t i, std::uint32_t j) const { return p.cost[std::size_t{i} * p.size + j]; }
  bool fits(double cost) const { return cost <= p.budget * (1 + 1e-9); }
  void extend(std::uint32_t last, double cost, std::uint64_t score) {
    if (c(last, p.end) != kInf && fits(cost + c(last, p.end))) {
      ++paths;
      best = std::max<std::int64_t>(best, static_cast<std::int64_t>(score + p.score[p.end]));
    }
    for (std::uint32_t v = 0; v < p.size; ++v) {
      if (used[v] || c(last, v) == kInf || !fits(cost + c(last, v))) continue;  // costs >= 0: a longer prefix only grows
      used[v] = 1;
      extend(v, cost + c(last, v), score + p.score[v]);
      used[v] = 0;
    }
  }
};

// ---- random instances ----------------------------------------------------------

// Metric (the triangle inequality holds): Euclidean, asymmetric shortest
// paths, and the planner's kind (integer shortest-path costs, no edge into
// the start or out of the end). Not metric: random costs, missing edges.
enum class Kind { kEuclidean, kAsymmetric, kIntegerShortestPaths, kNonMetric, kMissingEdges };

struct Gen {
  std::mt19937_64 rng;  // the engine's sequence is fixed by the standard; the distributions are not, so none is used
  explicit Gen(std::uint64_t seed) : rng(seed) {}
  // 20-bit fractions and integer coordinates: every product and sum below
  // is exact or rounded once, so a fused multiply-add (aarch64) makes the
  // same instances as x86-64.
  double unit() { return static_cast<double>(rng() >> 44) * 0x1.0p-20; }
  std::uint32_t below(std::uint32_t n) { return static_cast<std::uint32_t>(rng() % n); }

  OrienteeringProblem make(Kind kind, std::uint32_t n) {
    OrienteeringProblem p;
    p.size = n;
    p.cost.assign(std::size_t{n} * n, 0);
    p.score.resize(n);
    for (auto& s : p.score) s = below(4) == 0 ? 0 : 1 + below(20);  // some zero-score nodes
    p.start = below(n);
    p.end = (p.start + 1 + below(n - 1)) % n;
    if (below(2)) p.score[p.start] = p.score[p.end] = 0;
    std::vector<double> x(n), y(n);
    for (std::uint32_t i = 0; i < n; ++i) x[i] = below(101), y[i] = below(101);
    auto& c = p.cost;
    for (std::uint32_t i = 0; i < n; ++i)
      for (std::uint32_t j = 0; j < n; ++j) {
        const double e = std::sqrt((x[i] - x[j]) * (x[i] - x[j]) + (y[i] - y[j]) * (y[i] - y[j]));
        double& v = c[std::size_t{i} * n + j];
        switch (kind) {
          case Kind::kEuclidean: v = e; break;
          case Kind::kAsymmetric: v = e * (1 + unit()); break;  // uphill and downhill
          case Kind::kNonMetric: v = 1 + 99 * unit(); break;
          case Kind::kMissingEdges: v = below(3) == 0 ? kInf : e * (1 + 0.5 * unit()); break;
          case Kind::kIntegerShortestPaths: v = std::floor(e * (1 + unit())) + 1; break;
        }
        if (i == j) v = 0;
      }
    if (kind == Kind::kAsymmetric || kind == Kind::kIntegerShortestPaths)  // shortest-path costs (Floyd-Warshall)
      for (std::uint32_t k = 0; k < n; ++k)
        for (std::uint32_t i = 0; i < n; ++i)
          for (std::uint32_t j = 0; j < n; ++j)
            c[std::size_t{i} * n + j] = std::min(c[std::size_t{i} * n + j], c[std::size_t{i} * n + k] + c[std::size_t{k} * n + j]);
    if (kind == Kind::kIntegerShortestPaths)  // as the planner builds them
      for (std::uint32_t i = 0; i < n; ++i) {
        if (i != p.start) c[std::size_t{i} * n + p.start] = kInf;
        if (i != p.end) c[std::size_t{p.end} * n + i] = kInf;
      }
    // Budget: from "only the direct edge, barely" to "most nodes fit".
    const double direct = p.at(p.start, p.end) == kInf ? 100 : p.at(p.start, p.end);
    p.budget = direct * (0.9 + 3 * unit());
    if (kind == Kind::kIntegerShortestPaths) p.budget = std::floor(p.budget);
    return p;
  }
};

const char* name(Kind k) {
  switch (k) {
    case Kind::kEuclidean: return "euclidean";
    case Kind::kAsymmetric: return "asymmetric";
    case Kind::kNonMetric: return "non-metric";
    case Kind::kMissingEdges: return "missing-edges";
    case Kind::kIntegerShortestPaths: return "integer-shortest-paths";
  }
  return "?";
}

}  // namespace

// ---- the heuristic against the exhaustive optimum ------------------------------

TEST(Orienteering, HeuristicEqualsExhaustiveOptimumOnSmallInstances) {
  const Kind kinds[] = {Kind::kEuclidean, Kind::kAsymmetric, Kind::kIntegerShortestPaths, Kind::kNonMetric, Kind::kMissingEdges};
  // Measured: where the heuristic stays below the optimum, all on instances
  // that break the triangle inequality, whose best routes need a chain of
  // two or more nodes (bridges included) inserted at once; the heuristic
  // inserts single nodes, and pairs on such instances (orienteering.hpp).
  // {kind, instance} -> {heuristic, optimum}.
  const std::map<std::pair<std::string, int>, std::pair<std::int64_t, std::int64_t>> below_optimum = {
      {{"non-metric", 80}, {34, 39}},
      {{"non-metric", 99}, {7, 30}},  // 2 -> 6 -> 3 -> 4 -> 5: a bridge and two nodes at once
      {{"non-metric", 264}, {30, 35}},
      {{"missing-edges", 133}, {25, 35}},
      {{"missing-edges", 184}, {53, 71}},
      {{"missing-edges", 196}, {17, 19}},
      {{"missing-edges", 293}, {57, 60}},
  };

  std::map<std::string, int> instances, no_route, below;
  std::uint64_t paths = 0;
  for (const Kind kind : kinds) {
    Gen g(0x0E1 + static_cast<int>(kind));
    for (int t = 0; t < 300; ++t) {
      const std::uint32_t n = 3 + g.below(6);  // 3..8 nodes
      const auto p = g.make(kind, n);
      ASSERT_EQ(excov::problem_error(p), "");
      const Exhaustive ref(p);
      paths += ref.paths;
      const OrienteeringRoute r = excov::solve_orienteering(p);
      SCOPED_TRACE(std::string(name(kind)) + " instance " + std::to_string(t) + ":\n" + excov::write_orienteering(p));
      ++instances[name(kind)];
      if (ref.best < 0) {
        ++no_route[name(kind)];
        EXPECT_TRUE(r.nodes.empty()) << "no path fits the budget, yet a route came back";
        EXPECT_EQ(r.score, 0u);
        continue;
      }
      ASSERT_EQ(excov::route_error(p, r), "");
      const auto score = static_cast<std::int64_t>(r.score);
      EXPECT_LE(score, ref.best);
      if (const auto it = below_optimum.find({name(kind), t}); it != below_optimum.end()) {
        EXPECT_EQ(std::make_pair(score, ref.best), it->second) << "a measured exception changed: update the list";
        ++below[name(kind)];
      } else {
        EXPECT_EQ(score, ref.best);
      }
    }
  }
  for (const auto& [k, c] : instances)
    std::printf("  %-24s %d instances, %d without any route, %d below the optimum\n", k.c_str(), c, no_route[k], below[k]);
  std::printf("  %llu feasible paths enumerated\n", static_cast<unsigned long long>(paths));
}

// A coverage-planner instance (excov-sim explore --save-instances, the
// office, 250 steps; replan 32 of 35): 42 samples, costs in ms closed under
// shortest paths, few edges between samples and most of them one way (none
// into the start, none out of the end). The optimum 0 8 4 20 2 1 (827, by
// the exhaustive search here; CBC proves the same) trades 28 (score 285)
// for 4 (238) and 8 (185, on the way 0 -> 4 for free) and keeps 16 out:
// 16 lies on the way 0 -> 20 for free, so every refill takes it first, and
// then 4 no longer fits (no edge 4 -> 16; 16 -> 4 -> 20 adds 1812 ms, 1351
// are left). The walk's routes have 2-6 nodes between start and end, and
// perturbations of at most half of them led back to the same 10 local
// optima (seed 1, 5000 rounds): 689 (0 28 20 2 1) for every seed. Since a
// stuck walk may take out up to 5 nodes (orienteering.cpp, kLongRun),
// emptying the route and refilling it without 28, 20 and 2 finds the
// optimum, within 60 rounds for seeds 1-10.
TEST(Orienteering, PlannerInstanceNeedsAPerturbationOfTheWholeRoute) {
  const auto p = excov::parse_orienteering(R"(excov-orienteering 1
size 42
start 0
end 1
budget 5830
scores 0 0 370 85 238 17 0 0 185 11 54 20 0 6 32 117 3 32 0 32 34 280 5 35 36 0 21 0 285 5 8 0 16 7 0 0 8 10 0 0 4 0
costs
inf 3887 1746 3852 1817 3956 4262 2650 815 4479 2607 3495 2298 2948 2956 1794 296 2642 3722 2242 1298 3173 3194 3394 2017 3352 3500 4462 653 3583 3378 2308 1407 3657 2786 2799 3090 3042 2860 3108 2642 3961
inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf
inf 2733 inf 2202 inf 2802 3108 1496 inf 3325 1549 1845 1144 inf 1802 inf inf 1619 2568 inf inf 2019 1448 inf inf 2198 inf 3308 inf 2429 2224 inf inf 2503 1632 1149 inf 1296 1706 2050 896 2807
inf 1600 inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf 1400 inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf
inf 3290 1149 3255 inf 3359 3665 2053 inf 3882 2010 2898 1701 2351 2359 1197 inf 2045 3125 1645 701 2576 2597 2797 inf 2755 inf 3865 inf 2986 2781 2121 810 3060 2189 2202 2493 2445 2263 2511 2045 3364
inf 1860 inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf
inf 1154 inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf 1106 inf inf inf inf inf inf 949 inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf
inf 1658 inf inf inf inf 3166 inf inf 3348 inf inf inf inf inf inf inf inf 1458 inf inf 2452 579 inf inf 1463 inf 3366 inf 1450 2657 inf inf inf 1655 inf inf inf inf inf inf 2865
inf 4292 2151 4257 1002 4361 4667 3055 inf 4884 3012 3900 2703 3353 3361 2199 inf 3047 4127 2647 1703 3578 3599 3799 inf 3757 inf 4867 283 3988 3783 3123 1812 4062 3191 3204 3495 3447 3265 3513 3047 4366
inf 1002 inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf
inf 1701 inf inf inf 3940 2111 488 inf 2703 inf inf 2282 inf 1376 inf inf inf 1501 inf inf 1807 1067 inf inf 1506 inf 2311 inf 1397 2012 inf inf 1202 1010 inf inf 3157 405 501 inf 1810
inf 2053 inf 488 inf inf inf inf inf inf inf inf inf inf inf inf inf inf 1853 inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf
inf 1589 inf inf inf 1658 1964 1040 inf 2181 inf inf inf inf inf inf inf inf 1424 inf inf 875 896 inf inf 1054 inf 2164 inf 1285 1080 inf inf 2674 488 inf inf 875 1877 inf inf 1663
inf 2324 inf inf inf 3295 3144 1954 inf 3326 1911 inf 1637 inf 3287 inf inf inf 2159 inf inf 2430 2533 inf inf 2199 inf 3344 inf 2430 2635 200 inf 2961 1633 inf inf 2512 2164 2412 inf 2843
inf 1640 inf inf inf 2564 2460 1106 inf 2642 inf inf 906 inf inf inf inf inf 1475 inf inf 1746 1685 inf inf 1515 inf 2250 inf 744 1951 inf inf 2113 949 inf inf 1781 1316 inf inf 1749
inf 3277 1171 2650 inf 3346 3652 2040 inf 3869 1997 3016 1688 1746 2346 inf inf 1440 3112 1040 inf 2563 1992 1600 inf 2742 inf 3852 inf 2973 2768 1946 797 3047 2176 1005 2890 1840 2250 2498 1440 3351
inf 3591 1450 3556 2113 3660 3966 2354 1111 4183 2311 3199 2002 2652 2660 1498 inf 2346 3426 1946 1002 2877 2898 3098 inf 3056 3204 4166 949 3287 3082 2012 1111 3361 2490 2503 2794 2746 2564 2812 2346 3665
inf 2202 inf 1210 inf 3126 2612 731 inf 2794 653 inf 1468 inf 1154 inf inf inf 2037 inf inf 1898 1310 inf inf 1667 inf 2812 inf 1898 2103 inf inf 1773 1101 inf inf 2343 976 1154 inf 2311
inf 200 inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf
inf 2438 inf 1610 inf 2507 2813 1096 inf 3030 1053 inf 849 706 1437 inf inf 400 2273 inf inf 1724 1640 inf inf 1903 inf 2978 inf 2134 1929 906 inf 2103 1337 inf inf 1724 1306 1554 inf 2477
inf 3181 448 2554 inf 3250 3556 1944 inf 3773 1901 2197 1592 1650 2250 496 inf 1344 3016 944 inf 2467 1896 2096 inf 2646 inf 3756 inf 2877 2672 1602 701 2951 2080 1501 1792 1744 2154 2402 1344 3255
inf 1898 inf inf inf inf 2308 inf inf 2490 inf inf inf inf inf inf inf inf 1733 inf inf inf 744 inf inf 1363 inf 2508 inf 1594 205 inf inf inf 797 inf inf inf inf inf inf 2007
inf 1706 inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf 1506 inf inf inf inf inf inf 1511 inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf
inf 2402 inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf 2202 inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf
inf 3490 inf inf inf 3559 3865 2941 inf 4082 inf inf 1901 inf inf inf inf inf 3325 inf inf 2776 2797 inf inf 2955 inf 4065 inf 3186 2981 inf inf 3260 2389 inf inf 2776 2463 inf inf 3564
inf 605 inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf 405 inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf
inf 2016 inf inf inf inf 2508 inf inf 2690 inf inf inf inf inf inf inf inf 1851 inf inf 200 944 inf inf 1528 inf 2708 inf 1794 405 inf inf inf 997 inf inf inf inf inf inf 2207
inf 1106 inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf 1154 inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf
inf 4444 2303 4505 inf 4513 4819 3207 inf 5036 3852 4148 2855 3601 3513 2447 inf 3295 4279 2895 1951 3730 3751 4047 inf 3909 inf 5019 inf 4140 3935 3553 2652 4214 3343 3452 3743 3599 3417 4353 3199 4518
inf 1488 inf inf inf inf 2308 inf inf 2490 inf inf inf inf inf inf inf inf 1323 inf inf 1594 1746 inf inf 1363 inf 2508 inf inf 1799 inf inf inf 797 inf inf inf inf inf inf 2007
inf 2103 inf inf inf inf 2513 inf inf 2695 inf inf inf inf inf inf inf inf 1938 inf inf 205 949 inf inf 1568 inf 2713 inf 1799 inf inf inf inf 1002 inf inf inf inf inf inf 2212
inf 2616 inf inf inf 3095 3026 1754 inf 3208 1711 inf 1437 inf 3087 inf inf inf 2451 inf inf 2312 2333 inf inf 2081 inf 3226 inf 2312 2517 inf inf 2761 1515 inf inf 2312 1964 2212 inf 2725
inf 2890 784 2855 inf 2959 3265 1653 inf 3482 1610 2498 1301 1951 1959 797 inf 1645 2725 1245 inf 2176 2197 2397 inf 2355 inf 3465 inf 2586 2381 1311 inf 2660 1789 1802 2093 2045 1863 2111 1645 2964
inf 2093 inf inf inf inf 2503 1407 inf 3095 inf inf inf inf inf inf inf inf 1893 inf inf 2199 1951 inf inf 1898 inf 2703 inf 605 2404 inf inf inf 1402 inf inf inf 797 inf inf 2202
inf 1101 inf inf inf inf 1511 inf inf 1693 inf inf inf inf inf inf inf inf 936 inf inf 797 949 inf inf 566 inf 1711 inf 797 1002 inf inf inf inf inf inf inf inf inf inf 1210
inf 2834 inf inf inf inf 3244 2265 inf 3426 inf inf inf inf inf inf inf inf 2669 inf inf 2530 2682 inf inf 2299 inf 3444 inf 2530 2735 inf inf 2452 1733 inf inf inf 1655 inf inf 2943
inf 2306 inf 858 inf 4955 2716 1503 inf 3308 1015 405 3297 inf 2391 inf inf inf 2106 inf inf 2412 2082 inf inf 2111 inf 2916 inf 2002 2617 inf inf 1807 1615 inf inf 4172 1010 1516 inf 2415
inf 2298 inf inf inf inf 2708 792 inf 3300 inf inf inf inf inf inf inf inf 2098 inf inf 2404 744 inf inf 1693 inf 2908 inf 1994 2609 inf inf 1799 1607 inf inf inf 1002 inf inf 2407
inf 1296 inf inf inf inf 1706 610 inf 2298 inf inf inf inf inf inf inf inf 1096 inf inf 1402 1154 inf inf 1101 inf 1906 inf 992 1607 inf inf 797 605 inf inf inf inf inf inf 1405
inf 1792 inf inf inf 3439 2202 989 inf 2794 501 inf 1781 inf 875 inf inf inf 1592 inf inf 1898 1568 inf inf 1597 inf 2402 inf 896 2103 inf inf 1293 1101 inf inf 2656 496 inf inf 1901
inf 2464 inf inf inf 2533 2839 1192 inf 3056 1245 inf 875 inf 1498 inf inf inf 2299 inf inf 1750 1144 inf inf 1929 inf 3039 inf 2160 1955 inf inf 2199 1363 inf inf 400 1402 1746 inf 2538
inf 1015 inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf inf 1655 inf inf inf inf inf inf inf inf 501 inf inf inf inf inf inf inf inf inf inf inf inf inf inf
)",
                                           "instance-00032.op");
  ASSERT_TRUE(p.ok()) << p.error().message;
  const Exhaustive ref(*p);
  ASSERT_EQ(ref.best, 827);
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const auto r = excov::solve_orienteering(*p, {.seed = seed});
    ASSERT_EQ(excov::route_error(*p, r), "") << "seed " << seed;
    EXPECT_EQ(r.score, 827u) << "seed " << seed;
  }
  EXPECT_EQ(excov::solve_orienteering(*p).nodes, (std::vector<std::uint32_t>{0, 8, 4, 20, 2, 1}));
}

TEST(Orienteering, MissingDirectEdgeStartsFromTheCheapestPath) {
  // 0 -> 1 has no edge; 0 -> 2 -> 1 costs 4, 0 -> 3 -> 1 costs 6 (worked out by hand).
  OrienteeringProblem p;
  p.size = 4;
  p.start = 0;
  p.end = 1;
  p.score = {0, 0, 0, 5};
  p.cost = {0, kInf, 2, 3,  //
            kInf, 0, kInf, kInf, //
            kInf, 2, 0, kInf,  //
            kInf, 3, kInf, 0};
  p.budget = 4;
  auto r = excov::solve_orienteering(p);
  EXPECT_EQ(excov::route_error(p, r), "");
  EXPECT_EQ(r.nodes, (std::vector<std::uint32_t>{0, 2, 1}));
  p.budget = 6;
  r = excov::solve_orienteering(p);
  EXPECT_EQ(r.nodes, (std::vector<std::uint32_t>{0, 3, 1}));
  EXPECT_EQ(r.score, 5u);
  p.budget = 3.9;  // nothing fits: the empty route
  r = excov::solve_orienteering(p);
  EXPECT_TRUE(r.nodes.empty());
  EXPECT_EQ(excov::route_error(p, r), "empty route");
}

TEST(Orienteering, InvalidProblemGivesTheEmptyRoute) {
  OrienteeringProblem p;  // size 0
  EXPECT_TRUE(excov::solve_orienteering(p).nodes.empty());
}

TEST(Orienteering, SameSeedSameRouteAndEverySeedValid) {
  Gen g(99);
  for (const Kind kind : {Kind::kEuclidean, Kind::kAsymmetric, Kind::kMissingEdges}) {
    auto p = g.make(kind, 45);
    p.budget = 300;
    std::vector<std::vector<std::uint32_t>> routes;
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
      const auto a = excov::solve_orienteering(p, {.seed = seed});
      const auto b = excov::solve_orienteering(p, {.seed = seed});
      ASSERT_EQ(excov::route_error(p, a), "") << name(kind) << " seed " << seed;
      EXPECT_EQ(a.nodes, b.nodes) << name(kind) << " seed " << seed;
      EXPECT_EQ(a.cost, b.cost);
      routes.push_back(a.nodes);
    }
    // A time cap still gives a valid route.
    const auto capped = excov::solve_orienteering(p, {.iterations = 1000000, .time_limit_ms = 5});
    EXPECT_EQ(excov::route_error(p, capped), "") << name(kind);
  }
}

// The same routes, bit for bit, on every platform: a fingerprint of the
// routes on random instances of every kind (and of the distances the
// Tsiligirides reader computes), recorded on x86-64 and checked again on
// aarch64 by the cross suite (runtime_on_aarch64_under_qemu). The instances
// are built contraction-proof (Gen); orienteering.cpp is compiled with
// -ffp-contract=off: without it, aarch64 gets another fingerprint here, and
// flies another route on Tsiligirides set 1 at budget 55 (checked under
// qemu). A deliberate change to the heuristic changes the fingerprint:
// record the new one.
TEST(Orienteering, RoutesAreTheSameOnEveryPlatform) {
  std::vector<OrienteeringProblem> problems;
  for (const Kind kind : {Kind::kEuclidean, Kind::kAsymmetric, Kind::kIntegerShortestPaths, Kind::kNonMetric, Kind::kMissingEdges}) {
    Gen g(1000 + static_cast<int>(kind));
    for (int t = 0; t < 4; ++t) problems.push_back(g.make(kind, 25 + g.below(16)));
  }
  // And Tsiligirides-format text with one-decimal coordinates, like the
  // benchmark files: the reader's distances are where contraction bites.
  Gen g(77);
  auto decimal = [&] {
    const auto k = g.below(300);
    return std::to_string(k / 10) + "." + std::to_string(k % 10);
  };
  for (int t = 0; t < 4; ++t) {
    std::string text = std::to_string(20 + 10 * t) + " 1\n";
    for (int i = 0; i < 32; ++i) {  // one draw a statement: the order of operands of + is unspecified
      const std::string x = decimal(), y = decimal();
      const auto score = i < 2 ? 0 : 5 * (1 + g.below(4));
      text += x + " " + y + " " + std::to_string(score) + "\n";
    }
    problems.push_back(excov::parse_orienteering(text, "generated").value());
  }
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a, 64 bits
  auto mix = [&](std::uint64_t v) {
    for (int b = 0; b < 8; ++b) h = (h ^ ((v >> (8 * b)) & 0xff)) * 1099511628211ull;
  };
  for (const auto& p : problems) {
    for (const double c : p.cost) {  // the reader's distances too, bit for bit
      std::uint64_t bits = 0;
      std::memcpy(&bits, &c, sizeof bits);
      mix(bits);
    }
    const auto r = excov::solve_orienteering(p);
    ASSERT_TRUE(r.nodes.empty() || excov::route_error(p, r).empty());
    mix(r.nodes.size());
    for (const auto n : r.nodes) mix(n);
    std::uint64_t bits = 0;
    std::memcpy(&bits, &r.cost, sizeof bits);
    mix(bits);
    mix(r.score);
  }
  std::printf("  fingerprint 0x%016llx\n", static_cast<unsigned long long>(h));
  EXPECT_EQ(h, 0x4ce311bd9077ae17ull);
}

// ---- checks ------------------------------------------------------------------------

namespace {
OrienteeringProblem square() {
  // Unit square 0(0,0) 1(1,0) 2(1,1) 3(0,1), symmetric, one missing edge 2 -> 1.
  OrienteeringProblem p;
  p.size = 4;
  p.start = 0;
  p.end = 1;
  p.score = {0, 0, 3, 4};
  const double d = std::sqrt(2.0);
  p.cost = {0, 1, d, 1,  //
            1, 0, 1, d,  //
            d, kInf, 0, 1, //
            1, d, 1, 0};
  p.budget = 3;
  return p;
}
}  // namespace

TEST(Orienteering, ProblemErrorNamesTheField) {
  auto expect = [](OrienteeringProblem p, const std::string& field) {
    const auto e = excov::problem_error(p);
    EXPECT_EQ(e.rfind(field, 0), 0u) << "got: " << e;
  };
  EXPECT_EQ(excov::problem_error(square()), "");
  auto p = square();
  p.size = 1;
  expect(p, "size:");
  p = square();
  p.cost.pop_back();
  expect(p, "cost:");
  p = square();
  p.score.push_back(1);
  expect(p, "score:");
  p = square();
  p.start = 4;
  expect(p, "start:");
  p = square();
  p.end = 7;
  expect(p, "end:");
  p = square();
  p.end = p.start;
  expect(p, "end:");
  p = square();
  p.budget = -1;
  expect(p, "budget:");
  p.budget = std::nan("");
  expect(p, "budget:");
  p = square();
  p.cost[2 * 4 + 3] = -0.5;
  expect(p, "cost[2][3]:");
  p.cost[2 * 4 + 3] = std::nan("");
  expect(p, "cost[2][3]:");
  p = square();
  p.score = {~std::uint64_t{0}, 0, 1, 0};
  expect(p, "score[2]:");
}

TEST(Orienteering, RouteErrorSaysWhatIsWrong) {
  const auto p = square();
  auto route = [&](std::vector<std::uint32_t> n) {
    return OrienteeringRoute{n, excov::route_score(p, n), excov::route_cost(p, n)};
  };
  EXPECT_EQ(excov::route_error(p, route({0, 3, 2, 1})), "no edge 2 -> 1 (position 2)");
  EXPECT_NE(excov::route_error(p, route({0, 2, 3, 1})), "");  // sqrt 2 + 1 + sqrt 2 = 3.83 > 3
  auto p2 = p;
  p2.budget = 2 * std::sqrt(2.0) + 1;
  EXPECT_EQ(excov::route_error(p2, route({0, 2, 3, 1})), "");
  auto contains = [&](const OrienteeringRoute& r, const std::string& what) {
    const auto e = excov::route_error(p2, r);
    EXPECT_NE(e.find(what), std::string::npos) << "got: " << e;
  };
  contains(route({}), "empty route");
  contains(route({0}), "at least start and end");
  contains(route({3, 1}), "first node");
  contains(route({0, 3}), "last node");
  contains(route({0, 3, 3, 1}), "visited twice");
  contains(OrienteeringRoute{{0, 9, 1}, 0, 0}, "expected < size");  // route_score/route_cost need nodes < size
  auto r = route({0, 3, 1});
  r.score += 1;
  contains(r, "score");
  r = route({0, 3, 1});
  r.cost += 1e-6;
  contains(r, "cost");
  auto p3 = p;
  p3.budget = 2.4;  // 0 -> 3 -> 1 costs 1 + sqrt 2 = 2.414
  EXPECT_NE(excov::route_error(p3, route({0, 3, 1})).find("exceeds the budget"), std::string::npos);
}

TEST(Orienteering, BudgetToleranceIsOneInOneBillion) {
  // The documented tolerance, at its edge: a route costing exactly 1 fits a
  // budget of 1 / (1 + 1e-9) and not one of 1 / (1 + 2e-9).
  OrienteeringProblem p;
  p.size = 2;
  p.start = 0;
  p.end = 1;
  p.score = {0, 0};
  p.cost = {0, 1, 1, 0};
  const OrienteeringRoute r{{0, 1}, 0, 1};
  p.budget = 1 / (1 + 1e-9);
  EXPECT_EQ(excov::route_error(p, r), "");
  EXPECT_EQ(excov::solve_orienteering(p).nodes, r.nodes);
  p.budget = 1 / (1 + 2e-9);
  EXPECT_NE(excov::route_error(p, r), "");
  EXPECT_TRUE(excov::solve_orienteering(p).nodes.empty());
}

// ---- file formats --------------------------------------------------------------

namespace {
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
std::string temp_path(const std::string& stem) {
  static int counter = 0;
  return (std::filesystem::temp_directory_path() / (stem + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".txt"))
      .string();
}
}  // namespace

TEST(OrienteeringFile, WriteThenReadIsExact) {
  Gen g(7);
  for (int t = 0; t < 40; ++t) {
    auto p = g.make(t % 2 ? Kind::kMissingEdges : Kind::kAsymmetric, 2 + g.below(12));
    // Awkward doubles: thirds, the extremes, a denormal, a negative zero.
    p.cost[1] = 1.0 / 3;
    p.cost[p.size] = 1e300;
    if (p.size > 2) p.cost[2] = 4.9e-324, p.cost[2 * p.size] = -0.0;
    p.budget = t % 5 == 0 ? kInf : 0.1 + g.unit() * 1e5;
    p.score[0] = ~std::uint64_t{0} / 4;
    const std::string text = excov::write_orienteering(p);
    const std::string path = temp_path("excov-op");
    {
      std::ofstream(path, std::ios::binary) << text;
    }
    const auto back = excov::read_orienteering(path);
    std::filesystem::remove(path);
    ASSERT_TRUE(back.ok()) << back.error().message << "\n" << text;
    const auto& q = back.value();
    EXPECT_EQ(q.size, p.size);
    EXPECT_EQ(q.start, p.start);
    EXPECT_EQ(q.end, p.end);
    EXPECT_TRUE(same_bits(q.budget, p.budget));
    EXPECT_EQ(q.score, p.score);
    ASSERT_EQ(q.cost.size(), p.cost.size());
    for (std::size_t i = 0; i < p.cost.size(); ++i) EXPECT_TRUE(same_bits(q.cost[i], p.cost[i])) << "cost " << i;
    EXPECT_EQ(excov::write_orienteering(q), text);
  }
}

TEST(OrienteeringFile, ReadsTsiligiridesFormatWithCrlfAndTabs) {
  // Three points on a 3-4-5 triangle (distances worked out by hand).
  const auto p = excov::parse_orienteering("7\t1\r\n0\t0\t0\r\n3\t4\t0\r\n3\t0\t10", "tri.txt");
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->size, 3u);
  EXPECT_EQ(p->budget, 7);
  EXPECT_EQ(p->start, 0u);
  EXPECT_EQ(p->end, 1u);
  EXPECT_EQ(p->score, (std::vector<std::uint64_t>{0, 0, 10}));
  EXPECT_EQ(p->at(0, 1), 5);
  EXPECT_EQ(p->at(1, 0), 5);
  EXPECT_EQ(p->at(0, 2), 3);
  EXPECT_EQ(p->at(2, 1), 4);
  const auto r = excov::solve_orienteering(*p);
  EXPECT_EQ(r.nodes, (std::vector<std::uint32_t>{0, 2, 1}));  // 3 + 4 = 7: exactly the budget
}

TEST(OrienteeringFile, CommentsAndBlankLinesInOurFormat) {
  const auto p = excov::parse_orienteering(
      "# a hand-written instance\nexcov-orienteering 1\n\nsize 2\nstart 1\nend 0\nbudget inf\nscores 3 4\ncosts\n# row 0\n0 inf\n2.5 0\n",
      "hand.txt");
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->start, 1u);
  EXPECT_EQ(p->budget, kInf);
  EXPECT_EQ(p->at(0, 1), kInf);
  EXPECT_EQ(p->at(1, 0), 2.5);
}

TEST(OrienteeringFile, BadFilesNameFileLineAndField) {
  const std::string good = "excov-orienteering 1\nsize 3\nstart 0\nend 1\nbudget 10\nscores 0 0 5\ncosts\n0 1 2\n1 0 2\n2 2 0\n";
  ASSERT_TRUE(excov::parse_orienteering(good, "f.txt").ok());
  auto replace_line = [&](int line, const std::string& with) {
    std::istringstream in(good);
    std::string out, l;
    for (int i = 1; std::getline(in, l); ++i) out += (i == line ? with : l) + "\n";
    return out;
  };
  struct Case {
    std::string text, expect;  // the message starts with expect
  };
  const std::vector<Case> cases = {
      {replace_line(1, "excov-orienteering 2"), "f.txt:1: field 'version'"},
      {replace_line(2, "sise 3"), "f.txt:2: field 'size'"},
      {replace_line(2, "size 1"), "f.txt:2: field 'size': expected an integer >= 2, got '1'"},
      {replace_line(2, "size -3"), "f.txt:2: field 'size'"},
      {replace_line(3, "start 3"), "f.txt:3: field 'start': expected an integer < size = 3, got '3'"},
      {replace_line(4, "end 0"), "f.txt:4: field 'end'"},
      {replace_line(5, "budget -1"), "f.txt:5: field 'budget': expected a number >= 0 or inf, got '-1'"},
      {replace_line(5, "budget nan"), "f.txt:5: field 'budget'"},
      {replace_line(5, "budget 1,5"), "f.txt:5: field 'budget'"},
      {replace_line(6, "scores 0 0"), "f.txt:6: field 'scores': expected 3 values, got '2 values'"},
      {replace_line(6, "scores 0 0 2.5"), "f.txt:6: field 'scores[2]': expected an integer >= 0, got '2.5'"},
      {replace_line(6, "scores 0 -1 2"), "f.txt:6: field 'scores[1]'"},
      {replace_line(7, "cost"), "f.txt:7: field 'costs'"},
      {replace_line(9, "1 0"), "f.txt:9: field 'costs[1]': expected 3 values, got '2 values'"},
      {replace_line(9, "1 nan 2"), "f.txt:9: field 'costs[1][1]'"},
      {replace_line(9, "1 0 -2"), "f.txt:9: field 'costs[1][2]': expected a number >= 0 or inf, got '-2'"},
      {replace_line(9, "1 0 two"), "f.txt:9: field 'costs[1][2]'"},
      {replace_line(10, ""), "f.txt:9: field 'costs[2]': expected 3 values, got 'end of file'"},
      {good + "0 0 0\n", "f.txt:11: field 'costs': expected 3 rows and nothing after them"},
      {"excov-orienteering 1\nsize 3\n", "f.txt:2: field 'start'"},
      {"", "f.txt:1: field 'header'"},
      {"5 1 2\n0 0 0\n1 1 0\n", "f.txt:1: field 'header'"},
      {"5 2\n0 0 0\n1 1 0\n", "f.txt:1: field 'P': expected 1"},
      {"-5 1\n0 0 0\n1 1 0\n", "f.txt:1: field 'Tmax'"},
      {"5 1\n0 0 0\n1 1\n", "f.txt:3: field 'point 1'"},
      {"5 1\n0 0 0\n\n1 1 x\n", "f.txt:4: field 'point 1 score'"},
      {"5 1\n0 0 0\n1 inf 0\n", "f.txt:3: field 'point 1 y'"},
      {"5 1\n0 0 0\n", "f.txt:2: field 'points': expected at least 2"},
      {"5 1\n0 0 18446744073709551615\n1 1 1\n", "f.txt: score[1]: the total score overflows"},
  };
  for (const auto& c : cases) {
    const auto r = excov::parse_orienteering(c.text, "f.txt");
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_EQ(r.error().code, excov::ErrorCode::kInvalidTable);
    EXPECT_EQ(r.error().message.rfind(c.expect, 0), 0u) << "expected: " << c.expect << "\ngot:      " << r.error().message;
  }
  const auto missing = excov::read_orienteering("/nonexistent/dir/x.txt");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, excov::ErrorCode::kIo);
  EXPECT_EQ(missing.error().message.rfind("/nonexistent/dir/x.txt: cannot open", 0), 0u) << missing.error().message;
}

// ---- the Tsiligirides sets ------------------------------------------------------

namespace {
const std::string kData = std::string(EXCOV_SOURCE_DIR) + "/../shared/data/orienteering/";

std::vector<std::pair<std::string, std::uint64_t>> best_known() {
  std::ifstream in(kData + "best_known.csv");
  std::vector<std::pair<std::string, std::uint64_t>> out;
  std::string line;
  std::getline(in, line);  // file,set,budget,points,best_known_score
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    out.emplace_back(line.substr(0, line.find(',')), std::stoull(line.substr(line.rfind(',') + 1)));
  }
  return out;
}
}  // namespace

TEST(OrienteeringTsiligirides, EveryRouteValidAndScoresAsMeasured) {
  if (!std::filesystem::exists(kData + "best_known.csv"))
    GTEST_SKIP() << kData << " not found: the shared data folder is absent in this checkout";
  const auto known = best_known();
  ASSERT_EQ(known.size(), 49u);
  // Where the heuristic (default options, seed 1) stays below the best known
  // score, measured; everywhere else it reaches it (docs/benchmarks.md).
  const std::map<std::string, std::uint64_t> below_best_known = {};
  double sum = 0, worst = 1;
  for (const auto& [file, best] : known) {
    SCOPED_TRACE(file);
    const auto p = excov::read_orienteering(kData + file);
    ASSERT_TRUE(p.ok()) << p.error().message;
    const auto r = excov::solve_orienteering(*p);
    ASSERT_EQ(excov::route_error(*p, r), "");
    // Above the best known would mean a route longer than the budget slipped through.
    EXPECT_LE(r.score, best);
    if (const auto it = below_best_known.find(file); it != below_best_known.end())
      EXPECT_EQ(r.score, it->second) << "the measured exception changed: update the list and docs/benchmarks.md";
    else
      EXPECT_EQ(r.score, best);
    const double ratio = static_cast<double>(r.score) / static_cast<double>(best);
    sum += ratio;
    worst = std::min(worst, ratio);
  }
  std::printf("  mean %.4f of the best known, worst %.4f\n", sum / static_cast<double>(known.size()), worst);
}
