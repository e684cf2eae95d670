// The oracle (oracle.hpp), the known-map reference, flown through the
// simulator like any pilot:
//  - on the two rooms it observes exactly the faces its plan claims, and
//    those are every observable face (the upper bound, computed apart):
//    the set cover covers them all and the check of faces seen on the way
//    keeps them all; no collision; it stops by itself, having flown its
//    tour; its flight time is the tour's cost by the lattice distances
//    (each leg a cheapest path, so the two are the same integers);
//  - on a world without walls the plan does not depend on the threads,
//    and with min_new_faces its views cover less, a subset of the bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <unordered_set>

#include "coverage_metric.hpp"
#include "observable_bound.hpp"
#include "oracle.hpp"
#include "pilot_run.hpp"
#include "support/pillars_world.hpp"
#include "support/reference_lattice.hpp"
#include "two_rooms_world.hpp"

using excov::sim::WorldGrid;

namespace {
excov::test::ReferenceLattice& fx() { return excov::test::reference_lattice(); }
using excov::test::bound_cache;
}  // namespace

TEST(Oracle, ObservesExactlyTheFacesItsPlanClaimsAndThoseAreEveryObservableFace) {
  const WorldGrid w = excov::sim::make_two_rooms();
  const excov::sim::TruthLattice truth(w, fx().lattice);
  const excov::sim::CoverageMetric metric(w, fx().config);
  excov::sim::OraclePlan plan = excov::sim::plan_oracle(truth, fx().config, metric);
  const auto claimed = plan.claimed;
  const std::size_t views = plan.views.size();
  const double tour_ms = plan.tour_ms;
  ASSERT_GT(views, 0u);
  EXPECT_TRUE(std::is_sorted(claimed.begin(), claimed.end()));
  excov::sim::OraclePilot pilot(truth, std::move(plan));
  excov::sim::RunOptions o;
  o.steps = 0;
  o.depth_step = 2;
  o.bound_cache = bound_cache(w.name);
  const auto rep = excov::sim::run_pilot(truth, fx().config, o, pilot);
  std::printf("oracle on the two rooms: %zu views, %zu states, %.1f m, %.3f s of flight, %zu of %zu observable faces\n", views,
              rep.steps.size(), rep.path_m, rep.flight_s, rep.observed_faces, rep.observable_faces);
  EXPECT_EQ(rep.collisions, 0u);
  EXPECT_EQ(rep.stop_reason, "oracle: flew its tour of " + std::to_string(views) + " views");
  EXPECT_EQ(rep.observed_face_keys, claimed) << "the flight saw other faces than the plan claimed";
  EXPECT_EQ(rep.observed_outside_bound, 0u);
  EXPECT_EQ(rep.observed_faces, rep.observable_faces) << "the claimed faces are not every observable face";
  EXPECT_EQ(rep.flight_s * 1000, tour_ms);
  EXPECT_EQ(rep.replans, views - (pilot.plan().views.front() == excov::LatticeState{w.start, excov::YawBin(0)}));
}

TEST(Oracle, ThePlanDoesNotDependOnTheThreadsAndFewerFacesAreASubset) {
  const WorldGrid w = excov::test::pillars_world();
  const excov::sim::TruthLattice truth(w, fx().lattice);
  const excov::sim::CoverageMetric metric(w, fx().config);
  excov::sim::OracleOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const auto a = excov::sim::plan_oracle(truth, fx().config, metric, one);
  const auto b = excov::sim::plan_oracle(truth, fx().config, metric, two);
  EXPECT_EQ(a.views, b.views);
  EXPECT_EQ(a.claimed, b.claimed);
  EXPECT_EQ(a.tour_ms, b.tour_ms);
  excov::sim::OracleOptions few = two;
  few.min_new_faces = 200;
  const auto c = excov::sim::plan_oracle(truth, fx().config, metric, few);
  EXPECT_LT(c.claimed.size(), a.claimed.size());
  EXPECT_TRUE(std::includes(a.claimed.begin(), a.claimed.end(), c.claimed.begin(), c.claimed.end()));
  // a's claimed faces are every observable face of the world.
  const auto bound = excov::sim::observable_bound(truth, fx().config, metric, 2, bound_cache(w.name));
  EXPECT_EQ(a.claimed.size(), bound.faces.size());
  for (auto k : a.claimed) EXPECT_TRUE(bound.faces.count(k));
}
