#include "view_frustum.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace excov::gen {

CameraPose camera_pose(const Config& c, const Yaw& yaw) {
  const double deg = M_PI / 180.0;
  const auto& rpy = c.camera_to_body.rotation_rpy_deg;
  // Optical frame looking along body +x: camera x = -body y, y = -body z, z = body x.
  Eigen::Matrix3d R_bo;
  R_bo << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d R_mount = (Eigen::AngleAxisd(rpy[2] * deg, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(rpy[1] * deg, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(rpy[0] * deg, Eigen::Vector3d::UnitX()))
                                      .toRotationMatrix();
  Eigen::Matrix3d R_wb;
  R_wb << yaw.cos, -yaw.sin, 0, yaw.sin, yaw.cos, 0, 0, 0, 1;
  const Eigen::Vector3d t(c.camera_to_body.translation[0], c.camera_to_body.translation[1],
                          c.camera_to_body.translation[2]);
  CameraPose p;
  p.centre = Eigen::Vector3d(0.5, 0.5, 0.5) + R_wb * (t / c.voxel_size);
  p.R_wc = R_wb * R_mount * R_bo;
  return p;
}

ViewFrustum::ViewFrustum(const Config& c, const CameraModel& cam, const CameraPose& pose)
    : pose_(pose),
      range_(depth_range_voxels(c)),
      pinhole_(c.camera.distortion.empty()),
      fx_(c.camera.fx), fy_(c.camera.fy), left_(c.camera.cx + 0.5), right_(c.camera.width - 0.5 - c.camera.cx),
      top_(c.camera.cy + 0.5), bottom_(c.camera.height - 0.5 - c.camera.cy) {
  std::array<Eigen::Vector3d, 4> d;
  for (int i = 0; i < 4; ++i) d[i] = pose.R_wc * Eigen::Vector3d(cam.corner_rays()[i].x(), cam.corner_rays()[i].y(), 1);
  const Eigen::Vector3d axis = pose.R_wc.col(2);
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector3d n = d[i].cross(d[(i + 1) % 4]);
    if (n.dot(axis) < 0) n = -n;
    side_normals_[i] = n;
  }
  Eigen::Vector3d lo = pose.centre, hi = pose.centre;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d corner = pose.centre + d[i] * range_.far;  // d has unit z: depth far
    lo = lo.cwiseMin(corner);
    hi = hi.cwiseMax(corner);
  }
  for (int a = 0; a < 3; ++a) {
    // Voxel centres at i + 0.5 inside [lo, hi].
    // Voxel centres at i + 0.5 inside [lo, hi], and one more on each side:
    // a cube meeting the volume has its centre within sqrt(3)/2 of it.
    box_min_[a] = static_cast<int>(std::floor(lo[a] - 0.5)) - 2;
    box_max_[a] = static_cast<int>(std::ceil(hi[a] - 0.5)) + 2;
  }
}

bool ViewFrustum::contains(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d r = p - pose_.centre;
  const double z = r.dot(pose_.R_wc.col(2));
  if (!(z > range_.near && z < range_.far)) return false;
  return sees_direction(r);
}

bool ViewFrustum::may_meet_cube(int i, int j, int k) const {
  // The cube lies inside the ball of radius sqrt(3)/2 about its centre: the
  // cube can meet the volume only if that ball reaches inside every one of
  // its five bounding half-spaces (a superset test; 1e-9 covers rounding).
  const double r = std::sqrt(3.0) / 2 + 1e-9;
  const Eigen::Vector3d q = Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5) - pose_.centre;
  if (q.dot(pose_.R_wc.col(2)) > range_.far + r) return false;
  for (const auto& n : side_normals_)
    if (n.dot(q) < -r * n.norm()) return false;
  return true;
}

bool ViewFrustum::holds_camera(int i, int j, int k) const {
  const Eigen::Vector3d& c = pose_.centre;
  return c.x() >= i && c.x() <= i + 1 && c.y() >= j && c.y() <= j + 1 && c.z() >= k && c.z() <= k + 1;
}

bool ViewFrustum::sees_direction(const Eigen::Vector3d& r) const {
  if (pinhole_) {
    // Strictly inside the image rectangle [-0.5, w-0.5] x [-0.5, h-0.5]:
    // fx X / Z + cx > -0.5 etc., multiplied out so that exact inputs give
    // exact decisions (a centre exactly on a side plane is outside).
    const Eigen::Vector3d p = pose_.R_wc.transpose() * r;
    return p.z() > 0 && fx_ * p.x() > -left_ * p.z() && fx_ * p.x() < right_ * p.z() && fy_ * p.y() > -top_ * p.z() &&
           fy_ * p.y() < bottom_ * p.z();
  }
  for (const auto& n : side_normals_)
    if (!(n.dot(r) > 0)) return false;
  return true;
}

std::vector<FrustumVoxel> frustum_voxels(const ViewFrustum& f) {
  std::vector<FrustumVoxel> out;
  const auto lo = f.box_min(), hi = f.box_max();
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i) {
        const Eigen::Vector3d p(i + 0.5, j + 0.5, k + 0.5);
        const double d2 = (p - f.pose().centre).squaredNorm();
        if (f.contains(p)) out.push_back({{i, j, k}, d2, false, true});
        else if (f.may_meet_cube(i, j, k) && !f.holds_camera(i, j, k))
          out.push_back({{i, j, k}, d2, true, f.range().beyond_near(f.depth(p))});
      }
  std::sort(out.begin(), out.end(), [](const FrustumVoxel& a, const FrustumVoxel& b) {
    if (a.distance2 != b.distance2) return a.distance2 < b.distance2;
    if (a.offset[2] != b.offset[2]) return a.offset[2] < b.offset[2];
    if (a.offset[1] != b.offset[1]) return a.offset[1] < b.offset[1];
    return a.offset[0] < b.offset[0];
  });
  return out;
}

}  // namespace excov::gen
