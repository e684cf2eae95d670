// The run loop: a world without walls around it keeps the scripted random
// walk inside its box, and the safety step limit scales with the flight
// volume. (Whole explorations by every planner, of the two rooms and of
// that world, are the planner harness: test_planners_in_sim.cpp.)
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <tuple>
#include <memory>

#include "config.hpp"
#include "depth_camera.hpp"
#include "excov/planner/goal_selection.hpp"
#include "excov/planner/lattice.hpp"
#include "pilot.hpp"
#include "pilot_run.hpp"
#include "support/pillars_world.hpp"
#include "support/reference_lattice.hpp"
#include "support/reference_config.hpp"

using excov::VoxelKey;
using excov::sim::WorldGrid;

namespace {

excov::test::ReferenceLattice& fx() { return excov::test::reference_lattice(); }
using excov::test::bound_cache;

}  // namespace

TEST(Explore, TheRandomWalkNeverLeavesTheBoxOfAWorldWithoutWalls) {
  const WorldGrid w = excov::test::pillars_world();
  excov::sim::RunOptions o;
  o.steps = 200;
  o.bound_cache = bound_cache(w.name);
  const excov::sim::TruthLattice truth(w, fx().lattice);
  const auto walk = excov::sim::run_random_walk(truth, fx().config, o);
  for (const auto& s : walk.steps) EXPECT_TRUE(w.inside(s.position)) << s.position.x << "," << s.position.y << "," << s.position.z;
  EXPECT_EQ(walk.observed_outside_bound, 0u);
  EXPECT_EQ(walk.collisions, 0u);
  // Flight time, worked out in floating point from the flown states: a move
  // takes its length over the configured speed, a turn in place its angle
  // (between the two camera axes) over the yaw rate. The lattice's integer
  // costs round each up to the next millisecond, so the run's figure lies
  // between the float sum and it plus 1 ms a move.
  double reference_s = 0;
  std::size_t turns = 0;
  for (std::size_t i = 1; i < walk.steps.size(); ++i) {
    const auto& a = walk.steps[i - 1];
    const auto& b = walk.steps[i];
    const double dx = b.position.x - a.position.x, dy = b.position.y - a.position.y, dz = b.position.z - a.position.z;
    if (dx != 0 || dy != 0 || dz != 0) {
      EXPECT_EQ(a.yaw, b.yaw) << "a move that also turns";
      reference_s += std::sqrt(dx * dx + dy * dy + dz * dz) * fx().config.voxel_size / fx().config.motion.speed;
    } else {
      const auto fa = excov::sim::lattice_camera_pose(fx().config, a.position, static_cast<std::size_t>(a.yaw)).R_wc.col(2);
      const auto fb = excov::sim::lattice_camera_pose(fx().config, b.position, static_cast<std::size_t>(b.yaw)).R_wc.col(2);
      reference_s += std::acos(std::clamp(fa.dot(fb), -1.0, 1.0)) * 180 / M_PI / fx().config.motion.yaw_rate_deg;
      ++turns;
    }
    EXPECT_GE(b.flight_s, a.flight_s);
  }
  const double moves = static_cast<double>(walk.steps.size() - 1);
  ASSERT_GT(turns, 0u) << "the walk should turn in place somewhere";
  EXPECT_GE(walk.flight_s, reference_s - 1e-9);
  EXPECT_LE(walk.flight_s, reference_s + 0.001 * moves + 1e-9);
  EXPECT_EQ(walk.flight_s, walk.steps.back().flight_s);
  EXPECT_EQ(walk.steps.front().flight_s, 0);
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
