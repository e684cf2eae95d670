// One yaw's view frustum in voxel units. The MAV position is the centre of
// voxel (0,0,0), i.e. the point (0.5, 0.5, 0.5); voxel (i,j,k) is the cube
// [i,i+1] x [j,j+1] x [k,k+1]. World z is up.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "camera_model.hpp"
#include "config.hpp"
#include "depth_range.hpp"
#include "yaw_set.hpp"

namespace excov::gen {

struct CameraPose {
  Eigen::Vector3d centre;  // camera centre, voxel units
  Eigen::Matrix3d R_wc;    // columns: camera x (right), y (down), z (forward) in the world frame
};

// Camera pose for the MAV at voxel (0,0,0) with heading `yaw`.
CameraPose camera_pose(const Config& c, const Yaw& yaw);

class ViewFrustum {
 public:
  ViewFrustum(const Config& c, const CameraModel& cam, const CameraPose& pose);

  [[nodiscard]] const CameraPose& pose() const { return pose_; }
  [[nodiscard]] const DepthRange& range() const { return range_; }
  // Depth of a point along the optical axis, voxel units.
  [[nodiscard]] double depth(const Eigen::Vector3d& p) const { return (p - pose_.centre).dot(pose_.R_wc.col(2)); }
  // Strictly inside all six planes (near/far measured along the optical axis).
  [[nodiscard]] bool contains(const Eigen::Vector3d& p) const;
  // Conservative: false only when voxel (i,j,k)'s cube certainly misses the
  // view volume (the pyramid from the camera centre through the image's
  // corner rays, out to the far plane). Exactness comes later, from the
  // occlusion lists and footprints that decide whether a candidate matters.
  [[nodiscard]] bool may_meet_cube(int i, int j, int k) const;
  // The closed cube of voxel (i,j,k) holds the camera centre.
  [[nodiscard]] bool holds_camera(int i, int j, int k) const;
  // Strictly inside the four side planes: a direction the camera can see.
  [[nodiscard]] bool sees_direction(const Eigen::Vector3d& d) const;
  // Integer voxel box holding every frustum voxel (inclusive).
  [[nodiscard]] std::array<int, 3> box_min() const { return box_min_; }
  [[nodiscard]] std::array<int, 3> box_max() const { return box_max_; }

 private:
  CameraPose pose_;
  std::array<Eigen::Vector3d, 4> side_normals_;  // inward
  DepthRange range_;                             // voxel units
  bool pinhole_;
  double fx_, fy_, left_, right_, top_, bottom_;  // image-space side planes of a pinhole camera
  std::array<int, 3> box_min_, box_max_;
};

struct FrustumVoxel {
  std::array<int, 3> offset;  // voxel offset from the MAV voxel
  double distance2;           // squared distance camera centre -> voxel centre, voxel units
  bool occluder = false;      // not in V_psi: hides what lies behind it, never counted by I(s)
  bool beyond_near = true;    // centre depth > near: its faces may count (DepthRange::beyond_near)
};

// V_psi (voxels whose centre is strictly inside the frustum) and the
// occluder candidates (every other voxel whose cube may meet the view volume,
// except those holding the camera centre: the MAV stands there), sorted by
// increasing distance from the camera centre; ties by (dz, dy, dx).
std::vector<FrustumVoxel> frustum_voxels(const ViewFrustum& f);

}  // namespace excov::gen
