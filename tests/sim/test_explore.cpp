// A world without walls around it keeps every pilot inside its box, and
// the planner's run ends by itself with zero collisions inside the upper
// bound. (Whole explorations of the two rooms by every planner, through the
// door, with coverage beating frontier, are the experiment_table test:
// tests/tools/table_test.sh.)
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <map>
#include <tuple>
#include <memory>

#include "config.hpp"
#include "excov/planner/goal_selection.hpp"
#include "excov/planner/lattice.hpp"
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
  EXPECT_LT(rep.steps.size(), 1501u) << rep.stop_reason;  // it stopped by itself
  EXPECT_EQ(rep.stop_reason.rfind("step limit", 0), std::string::npos) << rep.stop_reason;
  std::filesystem::remove(bound_cache(w.name));
}

// Without --steps a run's limit scales with the world: kAutoStepsPerPosition
// moves per lattice position the MAV can reach in the flight volume (at the
// start's height for a level-flight table), counted here voxel by voxel.
TEST(Explore, TheSafetyStepLimitScalesWithTheFlightVolumeAndSaysSo) {
  const auto& lat = fx().lattice;
  const auto m = static_cast<int>(lat.tables().metadata().lattice_spacing_voxels);
  bool climbs = false;
  for (const auto& p : lat.tables().view().primitives()) climbs |= p.dz != 0;
  ASSERT_FALSE(climbs);  // the reference table flies level
  for (const auto& [nx, ny, start] : {std::tuple{32, 24, VoxelKey{5, 5, 10}}, std::tuple{64, 40, VoxelKey{7, 4, 10}}}) {
    WorldGrid w(100000, {0, 0, 0}, nx, ny, 14);
    w.start = start;
    const excov::sim::TruthLattice truth(w, lat);
    std::size_t positions = 0;
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) positions += (x - start.x) % m == 0 && (y - start.y) % m == 0;
    EXPECT_EQ(excov::sim::auto_step_limit(truth), excov::sim::kAutoStepsPerPosition * positions) << nx << " x " << ny;
  }
  // A run that meets it says which limit it was and how to raise it.
  WorldGrid w(100000, {0, 0, 0}, 12, 12, 14);
  w.fill({0, 0, 0}, {11, 11, 0});
  w.start = {6, 6, 10};
  w.name = "small";
  excov::sim::RunOptions o;
  o.steps = 0;
  o.bound = false;
  const excov::sim::TruthLattice truth(w, lat);
  const auto walk = excov::sim::run_random_walk(truth, fx().config, o);  // never stops by itself
  EXPECT_EQ(walk.step_limit, excov::sim::auto_step_limit(truth));
  EXPECT_TRUE(walk.step_limit_auto);
  EXPECT_EQ(walk.steps.size(), walk.step_limit + 1);
  EXPECT_EQ(walk.stop_reason, "step limit: " + std::to_string(walk.step_limit) +
                                  " moves (the safety limit, 4 per lattice position of the flight volume); --steps N raises it");
  EXPECT_NE(excov::sim::to_json(walk).find("\"step_limit\":{\"moves\":" + std::to_string(walk.step_limit) +
                                           ",\"rule\":\"4 per lattice position of the flight volume\"}"),
            std::string::npos);
}
