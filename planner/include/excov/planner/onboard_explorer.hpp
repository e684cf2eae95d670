// The loop a flight computer runs (ours, beyond the paper): depth frames and
// poses in; the map (VoxelMap, through the runtime's DepthIntegrator) and a
// planner of the registry in between; out the planned lattice path as timed
// states, the next setpoint and the stop.
//
//   add_frame(frame, camera_pose)  integrates a depth image into the map
//   plan(body_pose)                which lattice state the MAV counts as,
//                                  then the planner's observe and next (the
//                                  simulator's loop), and the path from there
//
// Poses and lattice states. The lattice's positions are the anchor voxel
// plus multiples of the lattice spacing on each axis; its yaws are the
// table's. The first plan() anchors the lattice at the voxel holding the
// body's position. A pose counts as the state of nearest position (voxel
// centre, axis by axis) and nearest yaw. The MAV tracks setpoints, so its
// pose is near a state, not on it:
//  - within arrive_m and arrive_deg of the setpoint: it has reached it; the
//    planner goes on from the setpoint;
//  - still within them of the state it is flying from: it has not got there
//    yet; the same setpoint again, the planner is not asked;
//  - anywhere else: it drifted; it is re-anchored at the state it counts
//    as, and the planner replans from there (planners replan when asked
//    from a state their path does not pass through).
// Faces count as observed from the lattice state (the table's frustums),
// not from the camera's true pose: the frames map what the camera saw from
// where it was; the coverage bookkeeping takes the MAV to be at its state.
//
// Threads: one thread calls add_frame and plan, in turn (integration and
// planning on one core). To integrate on a second thread, keep frames in a
// queue and hand them over between plan() calls: the map is not locked.
// Standard library only.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "excov/planner/lattice.hpp"
#include "excov/planner/planner.hpp"
#include "excov/planner/planner_registry.hpp"
#include "excov/runtime/depth_integrator.hpp"
#include "excov/runtime/tables.hpp"
#include "excov/runtime/voxel_map.hpp"

namespace excov {

struct OnboardOptions {
  std::string planner = "coverage";  // a name of the registry (planner_registry.hpp)
  PlannerSettings settings;          // the flight volume, the seed, the planner's options
  DepthIntrinsics camera;            // the depth images' size must be the table's
  // A camera that is not a rectified pinhole: its undistorted ray through
  // each pixel, row-major (DepthIntegrator::from_rays), used instead of
  // camera's pinhole rays; empty: the pinhole rays. camera's size still
  // names the images' size.
  std::vector<PixelRay> rays;
  BeamModel beam;
  DepthValidity validity;
  VoxelMap::LogOddsLimits limits;
  double arrive_m = 0.1;     // a pose this near a state (and arrive_deg in yaw) is at it
  double arrive_deg = 12;
  unsigned integrate_threads = 1;
};

// The MAV's body in the world (REP 103: x forward, z up; metres, radians).
struct BodyPose {
  double x = 0, y = 0, z = 0;
  double yaw = 0;  // about z, counter-clockwise from world +x
};

// A lattice state as a setpoint: its voxel centre, its yaw, and when the
// MAV is due there, seconds from the state the path starts at.
struct TimedState {
  LatticeState state{};
  double x = 0, y = 0, z = 0, yaw = 0;
  double t_s = 0;
};

enum class OnboardStatus : std::uint8_t {
  kFlying,   // a setpoint to fly to
  kWaiting,  // not yet at the setpoint: the same one again
  kDone,     // the planner stopped (Planner::stop says why): hold position
};

struct OnboardPlan {
  OnboardStatus status = OnboardStatus::kDone;
  TimedState at;                       // the state the MAV counts as
  std::vector<TimedState> path;        // from `at` (t 0) along the planned moves
  std::optional<TimedState> setpoint;  // path[1]: the next state
  bool replanned = false;              // the planner made a new plan
  bool reanchored = false;             // the pose was off the path: planned from where it was
  double plan_ms = 0;                  // observe and next
};

class OnboardExplorer {
 public:
  // Refuses an unknown planner, a camera whose size is not the table's
  // image size or whose intrinsics or beam model the integrator refuses, and
  // tolerances that are not positive.
  static Result<std::unique_ptr<OnboardExplorer>> create(const Tables& tables, const OnboardOptions& options);

  // Integrates one frame from the camera's pose (the map's world frame);
  // the voxels updated, or an error and nothing written.
  Result<std::size_t> add_frame(const DepthFrame& frame, const DepthPose& camera_pose);
  // The plan from the body's pose; an error for a pose that is not finite
  // or outside the map's keys.
  Result<OnboardPlan> plan(const BodyPose& pose);

  // Which state a pose counts as (after the first plan(): before it, the
  // lattice is anchored at this pose).
  [[nodiscard]] LatticeState state_of(const BodyPose& pose) const;
  // A state's setpoint (t 0).
  [[nodiscard]] TimedState setpoint_of(LatticeState s) const;

  [[nodiscard]] const VoxelMap& map() const { return map_; }
  [[nodiscard]] const Planner& planner() const { return *planner_; }
  [[nodiscard]] const Lattice& lattice() const { return lattice_; }
  [[nodiscard]] std::size_t frames() const { return frames_; }

 private:
  OnboardExplorer(const Tables& tables, const OnboardOptions& o, DepthIntegrator integrator);
  [[nodiscard]] bool near(const BodyPose& p, LatticeState s) const;
  [[nodiscard]] bool on_the_way(const BodyPose& p, LatticeState from, LatticeState to) const;
  [[nodiscard]] VoxelKey voxel_of(const BodyPose& p) const;
  [[nodiscard]] double yaw_of(YawBin y) const;
  [[nodiscard]] std::vector<TimedState> timed(LatticeState from, const std::vector<PrimitiveId>& moves) const;

  OnboardOptions options_;
  Lattice lattice_;
  DepthIntegrator integrator_;
  VoxelMap map_;
  std::unique_ptr<Planner> planner_;
  std::optional<VoxelKey> anchor_;      // the lattice's origin voxel
  std::optional<LatticeState> from_;    // the state the MAV is flying from
  std::vector<PrimitiveId> remaining_;  // the planned moves from from_ on, the next first
  OnboardPlan last_;
  std::size_t frames_ = 0;
};

}  // namespace excov
