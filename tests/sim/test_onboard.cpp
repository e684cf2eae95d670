// OnboardExplorer (onboard_explorer.hpp), the loop a flight computer runs,
// driven like a robot: depth images of the simulator's camera in, the
// MAV's body pose in, setpoints out. Fed the simulator's exact poses it
// flies the simulator's own run move for move (the same integrator, map,
// planner and order of calls); fed poses that miss the setpoints by less
// than the tolerance it flies the same; a MAV pushed off its path is
// re-anchored and the planner replans from where it is.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "beam_integrator.hpp"
#include "depth_camera.hpp"
#include "excov/planner/onboard_explorer.hpp"
#include "excov/planner/planner_registry.hpp"
#include "pilot.hpp"
#include "pilot_run.hpp"
#include "support/reference_lattice.hpp"
#include "two_rooms_world.hpp"

using excov::LatticeState;
using excov::sim::WorldGrid;

namespace {

excov::test::ReferenceLattice& fx() { return excov::test::reference_lattice(); }

constexpr std::size_t kSteps = 160;

excov::PlannerSettings settings(const excov::sim::TruthLattice& truth) {
  excov::PlannerSettings ps;
  ps.volume = truth.volume();
  ps.seed = 1;
  return ps;
}

excov::OnboardOptions options(const excov::sim::TruthLattice& truth, const std::string& planner) {
  const auto& c = fx().config;
  excov::OnboardOptions o;
  o.planner = planner;
  o.settings = settings(truth);
  o.camera = excov::sim::depth_intrinsics(c);
  o.beam = excov::sim::beam_model(c);
  o.limits = excov::sim::map_limits(c);
  return o;
}

// The simulator's run: its states, in order.
std::vector<LatticeState> simulated(const excov::sim::TruthLattice& truth, const std::string& planner) {
  excov::sim::PlannerPilot pilot(planner, excov::find_planner(planner)->make(fx().lattice, settings(truth)), truth.volume());
  excov::sim::RunOptions o;
  o.steps = kSteps;
  o.depth_step = 2;
  o.bound = false;
  o.threads = 1;
  const auto rep = excov::sim::run_pilot(truth, fx().config, o, pilot);
  std::vector<LatticeState> out;
  for (const auto& s : rep.steps) out.push_back({s.position, excov::YawBin(static_cast<std::uint16_t>(s.yaw))});
  return out;
}

struct Flown {
  std::vector<LatticeState> states;
  std::size_t reanchored = 0, waited = 0, collisions = 0;
};

// The robot: renders from where the MAV is, hands the image and the pose to
// the explorer, flies to the setpoint (`offset` metres and radians off it,
// as a MAV tracking setpoints would be); `push` moves it by a lattice
// step at that step instead.
Flown onboard(const excov::sim::TruthLattice& truth, const std::string& planner, double offset, std::size_t push = 0) {
  const auto& c = fx().config;
  const excov::sim::DepthCamera camera(c, {}, 2);
  const excov::sim::Clearance clearance(truth.truth());
  auto made = excov::OnboardExplorer::create(fx().lattice.tables(), options(truth, planner));
  EXPECT_TRUE(made.ok()) << made.error().message;
  auto& ex = *made.value();
  Flown f;
  LatticeState s{truth.truth().start, excov::YawBin(0)};
  excov::TimedState at = ex.setpoint_of(s);
  for (std::size_t step = 0; step <= kSteps; ++step) {
    f.states.push_back(s);
    const auto pose = excov::sim::lattice_camera_pose(c, s.position, s.yaw.value());
    const auto img = camera.render(clearance, pose, 1, static_cast<std::uint32_t>(step));
    EXPECT_TRUE(ex.add_frame(excov::sim::depth_frame(img), excov::sim::depth_pose(pose)).ok());
    if (step == kSteps) break;
    const double o = step % 2 ? offset : -offset;
    auto plan = ex.plan({at.x + o, at.y - o, at.z + o / 2, at.yaw + o});
    EXPECT_TRUE(plan.ok()) << plan.error().message;
    if (plan->status == excov::OnboardStatus::kDone) break;
    EXPECT_EQ(plan->status, excov::OnboardStatus::kFlying) << "step " << step;
    EXPECT_EQ(plan->at.state, s) << "step " << step;
    f.reanchored += plan->reanchored;
    // Asked again from the same pose before it moved: the same setpoint, no replan.
    const auto again = ex.plan({at.x + o, at.y - o, at.z + o / 2, at.yaw + o});
    EXPECT_EQ(again->status, excov::OnboardStatus::kWaiting);
    EXPECT_EQ(again->setpoint->state, plan->setpoint->state);
    f.waited += again->status == excov::OnboardStatus::kWaiting;
    // The timed path: from here, each state one move of the lattice after
    // the last, the times the moves' costs summed.
    EXPECT_EQ(plan->path.front().state, s);
    EXPECT_DOUBLE_EQ(plan->path.front().t_s, 0);
    for (std::size_t k = 1; k < plan->path.size(); ++k) EXPECT_GT(plan->path[k].t_s, plan->path[k - 1].t_s);
    LatticeState next = plan->setpoint->state;
    if (push && step == push) {  // pushed a lattice step sideways, where the body fits
      for (const excov::VoxelKey d : {excov::VoxelKey{0, 2, 0}, excov::VoxelKey{0, -2, 0}, excov::VoxelKey{2, 0, 0}})
        if (!truth.truth().occupied(next.position + d)) {
          next.position = next.position + d;
          break;
        }
    }
    s = next;
    at = ex.setpoint_of(s);
  }
  return f;
}

}  // namespace

TEST(OnboardExplorer, FedTheSimulatorsPosesItFliesTheSimulatorsRunMoveForMove) {
  const WorldGrid w = excov::sim::make_two_rooms();
  const excov::sim::TruthLattice truth(w, fx().lattice);
  for (const std::string planner : {"coverage", "tour"}) {
    const auto sim = simulated(truth, planner);
    const Flown exact = onboard(truth, planner, 0);
    ASSERT_EQ(exact.states.size(), sim.size()) << planner;
    for (std::size_t i = 0; i < sim.size(); ++i) ASSERT_EQ(exact.states[i], sim[i]) << planner << ", step " << i;
    EXPECT_EQ(exact.reanchored, 0u);
    EXPECT_EQ(exact.waited, sim.size() - 1);
    // Tracking errors under the tolerance (0.1 m, 12 degrees): 4 cm and
    // 2.3 degrees off each setpoint, alternately either side.
    const Flown near = onboard(truth, planner, 0.04);
    ASSERT_EQ(near.states.size(), sim.size()) << planner;
    for (std::size_t i = 0; i < sim.size(); ++i) ASSERT_EQ(near.states[i], sim[i]) << planner << ", step " << i;
    EXPECT_EQ(near.reanchored, 0u);
  }
}

TEST(OnboardExplorer, AMavPushedOffItsPathIsReanchoredAndPlannedFromWhereItIs) {
  const WorldGrid w = excov::sim::make_two_rooms();
  const excov::sim::TruthLattice truth(w, fx().lattice);
  const auto sim = simulated(truth, "coverage");
  const Flown pushed = onboard(truth, "coverage", 0, 40);
  EXPECT_EQ(pushed.reanchored, 1u);
  ASSERT_GT(pushed.states.size(), 42u);
  for (std::size_t i = 0; i <= 40; ++i) ASSERT_EQ(pushed.states[i], sim[i]) << "step " << i;
  EXPECT_NE(pushed.states[41], sim[41]);
  // From the state it was pushed to, each state one lattice move after the
  // last, whose swath is free in the truth.
  for (std::size_t i = 42; i < pushed.states.size(); ++i) {
    bool one_move = false;
    for (std::uint32_t p = 0; p < fx().lattice.tables().view().primitives().size(); ++p) {
      const excov::PrimitiveId id(p);
      if (fx().lattice.primitive(id).start_yaw != pushed.states[i - 1].yaw.value()) continue;
      if (fx().lattice.apply(pushed.states[i - 1], id) == pushed.states[i]) {
        one_move = true;
        EXPECT_TRUE(truth.swath_free(pushed.states[i - 1].position, id)) << "step " << i;
      }
    }
    EXPECT_TRUE(one_move) << "step " << i;
  }
}

TEST(OnboardExplorer, RefusesWhatItCannotUseNamingIt) {
  const WorldGrid w = excov::sim::make_two_rooms();
  const excov::sim::TruthLattice truth(w, fx().lattice);
  auto o = options(truth, "nope");
  auto r = excov::OnboardExplorer::create(fx().lattice.tables(), o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("expected one of frontier, gain, coverage, nbv, tour, got 'nope'"), std::string::npos)
      << r.error().message;
  o = options(truth, "coverage");
  o.camera.width = 320;
  r = excov::OnboardExplorer::create(fx().lattice.tables(), o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, excov::ErrorCode::kMismatch);
  EXPECT_NE(r.error().message.find("the table's images are 640 x 480 pixels, the depth camera's 320 x 480"), std::string::npos)
      << r.error().message;
  o = options(truth, "coverage");
  o.arrive_m = 0;
  EXPECT_FALSE(excov::OnboardExplorer::create(fx().lattice.tables(), o).ok());
  o = options(truth, "coverage");
  auto ok = excov::OnboardExplorer::create(fx().lattice.tables(), o);
  ASSERT_TRUE(ok.ok());
  auto bad = ok.value()->plan({std::nan(""), 0, 1, 0});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("expected finite x, y, z and yaw"), std::string::npos);
  EXPECT_FALSE(ok.value()->plan({1e12, 0, 1, 0}).ok());
  const float d = 1;
  EXPECT_FALSE(ok.value()->add_frame({1, 1, excov::DepthEncoding::kFloat32Metres, &d, 4}, {}).ok());
  EXPECT_EQ(ok.value()->frames(), 0u);
}

TEST(OnboardExplorer, APoseCountsAsTheNearestLatticeStateFromTheAnchor) {
  // Anchored at the first pose's voxel; positions are the anchor plus
  // multiples of the 2-voxel lattice spacing, yaws the table's 16.
  const WorldGrid w = excov::sim::make_two_rooms();
  const excov::sim::TruthLattice truth(w, fx().lattice);
  auto made = excov::OnboardExplorer::create(fx().lattice.tables(), options(truth, "coverage"));
  ASSERT_TRUE(made.ok());
  auto& ex = *made.value();
  const excov::TimedState start = ex.setpoint_of({truth.truth().start, excov::YawBin(0)});
  ASSERT_TRUE(ex.plan({start.x, start.y, start.z, 0}).ok());
  const auto at = [&](double dx, double dy, double dz, double yaw_deg) {
    return ex.state_of({start.x + dx, start.y + dy, start.z + dz, yaw_deg * std::numbers::pi / 180});
  };
  const excov::VoxelKey k = truth.truth().start;
  EXPECT_EQ(at(0.09, 0, 0, 0).position, k);                          // 0.9 voxel: nearer 0 than 2
  EXPECT_EQ(at(0.11, 0, 0, 0).position, (k + excov::VoxelKey{2, 0, 0}));  // 1.1 voxels: nearer 2
  EXPECT_EQ(at(-0.31, 0.29, 0, 0).position, (k + excov::VoxelKey{-4, 2, 0}));
  EXPECT_EQ(at(0, 0, 0, 11).yaw.value(), 0);  // the table's yaws: 0, 26.57 (heading (2, 1)), ...
  EXPECT_EQ(at(0, 0, 0, 14).yaw.value(), 1);
  EXPECT_EQ(at(0, 0, 0, -14).yaw.value(), 15);
  EXPECT_EQ(at(0, 0, 0, 180).yaw.value(), 8);
}
