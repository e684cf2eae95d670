// The planners fly the simulator: every run ends by itself with zero
// collisions, inside the flight volume and the upper bound, and where it
// stops the planner's own termination rule holds (no reachable candidate
// goal with I(s) > 0 on the final map). A world without walls around it
// keeps every pilot inside its box.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <map>
#include <memory>

#include "config.hpp"
#include "excov/runtime/goal_selection.hpp"
#include "excov/runtime/lattice.hpp"
#include "pilot.hpp"
#include "pilot_run.hpp"
#include "support/built_tables.hpp"
#include "support/reference_config.hpp"

using excov::VoxelKey;
using excov::sim::WorldGrid;

namespace {

struct Fixture {
  const excov::test::BuiltTables& built = excov::test::reference_tables();
  const excov::gen::Config& config = built.config;
  excov::Lattice lattice{built.tables};
};
Fixture& fx() {
  static Fixture f;
  return f;
}

// Two rooms joined by a door, 10 x 4 x 2 m at 0.1 m: the east room reaches
// 7 m beyond the door, farther than the camera's 4 m, so it cannot be
// explored from the west room.
WorldGrid two_rooms() {
  WorldGrid w(100000, {0, 0, 0}, 100, 40, 20);
  w.fill({0, 0, 0}, {99, 39, 0});    // floor
  w.fill({0, 0, 19}, {99, 39, 19});  // ceiling
  w.fill({0, 0, 0}, {0, 39, 19});
  w.fill({99, 0, 0}, {99, 39, 19});
  w.fill({0, 0, 0}, {99, 0, 19});
  w.fill({0, 39, 0}, {99, 39, 19});
  w.fill({30, 0, 0}, {30, 39, 19});          // the dividing wall
  // Its door, 1.2 m wide: the 0.6 m body on a 0.2 m lattice needs the map to
  // know 0.7 m of it free, and the sensor model blurs the frame by a voxel
  // (a 0.9 m door stays shut to this MAV: measured, docs/sim.md).
  w.fill({30, 14, 1}, {30, 25, 16}, false);
  w.fill({12, 10, 1}, {14, 12, 18});         // a pillar in the west room
  w.start = {15, 25, 10};
  w.name = "two-rooms";
  return w;
}

// One bound cache per test binary: the runs of one world share its bound.
std::string bound_cache(const std::string& world) {
  return (std::filesystem::temp_directory_path() / ("excov-test-explore-" + std::to_string(::getpid()) + "-" + world + ".bound")).string();
}

excov::sim::RunReport explore(const WorldGrid& w, const std::string& planner, std::size_t max_steps, excov::PlannerOptions po = {}) {
  const excov::sim::TruthLattice truth(w, fx().lattice);
  po.volume = truth.volume();
  po.goal.rule = planner == "frontier" ? excov::GoalRule::kNearest : excov::GoalRule::kUtility;
  po.path = planner == "coverage" ? excov::PathRule::kCoverage : excov::PathRule::kShortest;
  excov::sim::PlannerPilot pilot(planner, fx().lattice, po);
  excov::sim::RunOptions o;
  o.steps = max_steps;
  o.bound = true;
  o.bound_cache = bound_cache(w.name);
  return excov::sim::run_pilot(truth, fx().config, o, pilot);
}

}  // namespace

TEST(Explore, PlannersExploreTwoRoomsAndStopByThemselves) {
  const WorldGrid w = two_rooms();
  std::map<std::string, std::size_t> observed;
  for (const char* planner : {"frontier", "gain", "coverage"}) {
    const auto rep = explore(w, planner, 1500);
    observed[planner] = rep.observed_faces;
    double plan = 0;
    for (const auto& t : rep.timings) plan += t.total_ms;
    std::printf("%s: %zu states, %.1f m, %zu replans (%.0f ms planning), faces %.1f %% of exposed (%zu of %zu observable), "
                "known free %.1f %%: %s\n",
                planner, rep.steps.size(), rep.path_m, rep.replans, plan, rep.observed_percent,
                rep.observed_faces - rep.observed_outside_bound, rep.observable_faces, rep.known_free_percent, rep.stop_reason.c_str());
    EXPECT_EQ(rep.collisions, 0u) << planner;
    EXPECT_EQ(rep.observed_outside_bound, 0u) << planner;
    EXPECT_NE(rep.stop_reason, "step limit") << planner;
    EXPECT_EQ(rep.stop_reason.rfind("no reachable candidate goal", 0), 0u) << planner << ": " << rep.stop_reason;
    EXPECT_GT(rep.replans, 1u);
    // It went through the door: states on both sides of the dividing wall.
    bool west = false, east = false;
    for (const auto& s : rep.steps) {
      west = west || s.position.x < 30;
      east = east || s.position.x > 30;
      EXPECT_TRUE(w.inside(s.position));
    }
    EXPECT_TRUE(west && east) << planner;
    // Beyond 4 m past the door only a visit sees it: the east end was reached.
    bool far_east = false;
    for (const auto& s : rep.steps) far_east = far_east || s.position.x > 60;
    EXPECT_TRUE(far_east) << planner;
  }
  // The paper's claim, on this world: the coverage path sees more.
  EXPECT_GT(observed["coverage"], observed["frontier"]);
  std::filesystem::remove(bound_cache(w.name));
}

TEST(Explore, NoWallsAroundTheWorldNoFlightOutOfItsBox) {
  // Free-standing pillars on a floor, nothing around them: the box of the
  // world is the flight volume, for the random walk, the planner and the bound.
  WorldGrid w(100000, {0, 0, 0}, 32, 24, 14);
  w.fill({0, 0, 0}, {31, 23, 0});
  for (int x = 10; x < 32; x += 12)
    for (int y = 8; y < 24; y += 12) w.fill({x, y, 1}, {x + 2, y + 2, 13});
  w.start = {5, 5, 10};
  w.name = "pillars";
  excov::sim::RunOptions o;
  o.steps = 200;
  o.bound_cache = bound_cache(w.name);
  const excov::sim::TruthLattice truth(w, fx().lattice);
  const auto walk = excov::sim::run_random_walk(truth, fx().config, o);
  for (const auto& s : walk.steps) EXPECT_TRUE(w.inside(s.position)) << s.position.x << "," << s.position.y << "," << s.position.z;
  EXPECT_EQ(walk.observed_outside_bound, 0u);
  EXPECT_EQ(walk.collisions, 0u);
  // The frontier planner: the flight volume is what is tested here, and its
  // replans are the cheapest (docs/benchmarks.md: 54 ms against gain's 0.7 s).
  const auto rep = explore(w, "frontier", 1500);
  std::printf("pillars: %zu states, %zu replans: %s\n", rep.steps.size(), rep.replans, rep.stop_reason.c_str());
  for (const auto& s : rep.steps) EXPECT_TRUE(w.inside(s.position));
  EXPECT_EQ(rep.observed_outside_bound, 0u);
  EXPECT_EQ(rep.collisions, 0u);
  EXPECT_NE(rep.stop_reason, "step limit");
  std::filesystem::remove(bound_cache(w.name));
}
