// The planner harness in the simulator: every planner of the registry
// (planner_registry.hpp) explores whole worlds through the depth camera,
// the beam model and the independent metric, the same cases for each:
//  - the two rooms until it stops by itself: no collision, no face
//    observed outside the upper bound, a stop that is the planner's own
//    (not the step limit), and either through the door into the east room
//    (beyond the camera's reach from the west) or, for a planner whose only
//    aim is exploration and which may see the east room through the door,
//    a stop saying nothing is left to explore;
//  - a world without walls around it (pillars on a floor): every state
//    flown inside the flight volume, the box of the world.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

#include "excov/planner/planner_registry.hpp"
#include "pilot.hpp"
#include "pilot_run.hpp"
#include "support/pillars_world.hpp"
#include "support/reference_lattice.hpp"
#include "two_rooms_world.hpp"

using excov::sim::WorldGrid;

namespace {

excov::test::ReferenceLattice& fx() { return excov::test::reference_lattice(); }
using excov::test::bound_cache;

excov::sim::RunReport explore(const WorldGrid& w, const std::string& planner) {
  const excov::sim::TruthLattice truth(w, fx().lattice);
  excov::PlannerSettings ps;
  ps.volume = truth.volume();
  ps.seed = 1;
  const auto* info = excov::find_planner(planner);
  excov::sim::PlannerPilot pilot(planner, info->make(fx().lattice, ps), ps.volume);
  excov::sim::RunOptions o;
  o.steps = 0;  // the safety limit: the planner must stop by itself long before
  o.depth_step = 2;
  o.bound_cache = bound_cache(w.name);
  return excov::sim::run_pilot(truth, fx().config, o, pilot);
}

class PlannersInTheSimulator : public testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(PlannersInTheSimulator, ExploresTheTwoRoomsUntilItStopsByItself) {
  const WorldGrid w = excov::sim::make_two_rooms();
  const auto rep = explore(w, GetParam());
  std::printf("%s on the two rooms: %zu states, %.1f m, %zu of %zu observable faces, %zu replans: %s\n", GetParam().c_str(),
              rep.steps.size(), rep.path_m, rep.observed_faces - rep.observed_outside_bound, rep.observable_faces, rep.replans,
              rep.stop_reason.c_str());
  EXPECT_EQ(rep.collisions, 0u);
  EXPECT_EQ(rep.observed_outside_bound, 0u);
  EXPECT_LT(rep.steps.size(), rep.step_limit + 1) << rep.stop_reason;
  EXPECT_GT(rep.observable_faces, 0u);
  bool east = false;
  for (const auto& s : rep.steps) east = east || (s.position.x + 0.5) * w.voxel_size() > 6.0;
  const bool explores_only = GetParam() == "gain" || GetParam() == "nbv";
  if (!east) {
    EXPECT_TRUE(explores_only) << GetParam() << " never flew through the door";
    const bool nothing_left = rep.stop_reason.rfind("no reachable candidate goal has I(s) > 0", 0) == 0 ||
                              rep.stop_reason.rfind("no branch of the tree", 0) == 0;
    EXPECT_TRUE(nothing_left) << rep.stop_reason;
  }
}

// The tour planner's own bar on the two rooms: at least 98 % of the
// observable faces, and the same run twice for a seed.
TEST(TourInTheSimulator, SeesAtLeast98PercentOfTheTwoRoomsTheSameRunTwice) {
  const WorldGrid w = excov::sim::make_two_rooms();
  const auto a = explore(w, "tour"), b = explore(w, "tour");
  EXPECT_GE(100.0 * static_cast<double>(a.observed_faces - a.observed_outside_bound), 98.0 * static_cast<double>(a.observable_faces))
      << a.observed_faces << " of " << a.observable_faces;
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    ASSERT_EQ(a.steps[i].position, b.steps[i].position) << "step " << i;
    ASSERT_EQ(a.steps[i].yaw, b.steps[i].yaw) << "step " << i;
  }
  EXPECT_EQ(a.observed_face_keys, b.observed_face_keys);
}

TEST_P(PlannersInTheSimulator, NeverLeavesTheBoxOfAWorldWithoutWalls) {
  const WorldGrid w = excov::test::pillars_world();
  const auto rep = explore(w, GetParam());
  for (const auto& s : rep.steps) ASSERT_TRUE(w.inside(s.position)) << s.position.x << "," << s.position.y << "," << s.position.z;
  EXPECT_EQ(rep.observed_outside_bound, 0u);
  EXPECT_EQ(rep.collisions, 0u);
  EXPECT_LT(rep.steps.size(), rep.step_limit + 1) << rep.stop_reason;
}

INSTANTIATE_TEST_SUITE_P(Registry, PlannersInTheSimulator, testing::ValuesIn(excov::planner_names()),
                         [](const testing::TestParamInfo<std::string>& i) { return i.param; });
