#include "depth_camera.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>

#include "view_frustum.hpp"
#include "yaw_set.hpp"

namespace excov::sim {

CameraPose lattice_camera_pose(const gen::Config& c, VoxelKey position, std::size_t yaw_index) {
  const auto ys = gen::make_yaw_set(c.yaws);
  const gen::CameraPose p = gen::camera_pose(c, ys.yaws.at(yaw_index));  // voxel units, MAV voxel (0,0,0)
  const double s = c.voxel_size;
  return {(p.centre + Eigen::Vector3d(position.x, position.y, position.z)) * s, p.R_wc};
}

Eigen::Vector3d camera_centre_voxels(const CameraPose& pose, double voxel_size) {
  constexpr double q = 1048576.0;  // 2^20
  Eigen::Vector3d c = pose.centre / voxel_size;
  for (int a = 0; a < 3; ++a) c[a] = std::round(c[a] * q) / q;
  return c;
}

DepthCamera::DepthCamera(const gen::Config& c, DepthNoise noise, int pixel_step)
    : model_(c.camera), range_(gen::depth_range_voxels(c)), far_m_(c.camera.depth_far), noise_(noise), step_(pixel_step) {
  if (pixel_step < 1) throw std::invalid_argument("depth camera pixel step " + std::to_string(pixel_step) + ": must be at least 1");
}

double trace_depth_voxels_stepwise(const WorldGrid& w, const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double t_max_all) {
  // The grid is the unit lattice, t stays the depth parameter.
  int p[3], step[3];
  double t_next[3];
  for (int a = 0; a < 3; ++a) {
    p[a] = static_cast<int>(std::floor(o[a]));
    step[a] = dir[a] > 0 ? 1 : -1;
    t_next[a] = dir[a] != 0 ? (p[a] + (dir[a] > 0 ? 1 : 0) - o[a]) / dir[a] : INFINITY;
  }
  double t = 0;
  // The camera's own voxel never blocks its view. Where the ray crosses two
  // or three planes at once (through an edge or a corner) it steps all those
  // axes together: only voxels whose interior the ray enters can block it,
  // so an edge graze is not a hit, whichever way the tie would have gone.
  for (;;) {
    t = std::min({t_next[0], t_next[1], t_next[2]});
    if (t > t_max_all) return 0;
    for (int a = 0; a < 3; ++a)
      if (t_next[a] == t) {
        // Recomputed from the plane, not accumulated: equal crossings stay
        // exactly equal, so ties are seen.
        p[a] += step[a];
        t_next[a] = (p[a] + (step[a] > 0 ? 1 : 0) - o[a]) / dir[a];
      }
    const VoxelKey k{p[0], p[1], p[2]};
    if (!w.inside(k)) {
      // Leaving the grid for good? Only if moving away from it on that axis.
      const VoxelKey lo = w.min(), hi = w.max();
      const int kk[3] = {k.x, k.y, k.z}, l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
      bool gone = false;
      for (int b = 0; b < 3; ++b) gone |= (kk[b] < l[b] && step[b] < 0) || (kk[b] > h[b] && step[b] > 0);
      if (gone) return 0;
      continue;
    }
    if (w.occupied(k)) return t;
  }
}

// Below this clearance stepping is cheaper than a jump's dozen divisions
// (bench_mapping, BM_TraceImage*: in single runs 3 and 6 gained less than 4).
constexpr int kJumpRadius = 4;

// The same traversal, with the same event times (every crossing is the
// division from its plane, as above), so the same answer bit for bit; less
// work per cell:
//  - the cell index moves by strides and each axis counts down the cells
//    left before it leaves the grid (the camera is inside it);
//  - each axis keeps the crossing after next too, so the division is off
//    the chain of dependent steps;
//  - in a cell of clearance r >= kJumpRadius the ray jumps to where it leaves the
//    all-free cube of radius r: the exit time T is the smallest of the cube
//    faces' crossings, and each axis has then crossed exactly the planes
//    whose crossing is <= T (ties step together, as cell by cell). An
//    estimate from o + T d is corrected with those exact crossings, which
//    are monotone in the plane, so the state after the jump is the one the
//    cell-by-cell walk reaches at T.
double trace_depth_voxels(const Clearance& c, const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double t_max_all) {
  const WorldGrid& w = c.grid();
  int p[3];
  for (int a = 0; a < 3; ++a) p[a] = static_cast<int>(std::floor(o[a]));
  if (!w.inside({p[0], p[1], p[2]})) return trace_depth_voxels_stepwise(w, o, dir, t_max_all);
  const VoxelKey lo = w.min(), hi = w.max();
  const int l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
  const std::int64_t stride[3] = {1, w.size_x(), std::int64_t{w.size_x()} * w.size_y()};
  int step[3], off[3], left[3];
  std::int64_t istep[3];
  double tn[3], tn2[3];
  bool moves[3];
  // Crossing of the plane that leaves cell coordinate q along axis a.
  auto cross = [&](int a, int q) { return (q + off[a] - o[a]) / dir[a]; };
  for (int a = 0; a < 3; ++a) {
    step[a] = dir[a] > 0 ? 1 : -1;
    off[a] = dir[a] > 0 ? 1 : 0;
    istep[a] = step[a] * stride[a];
    left[a] = step[a] > 0 ? h[a] - p[a] : p[a] - l[a];
    moves[a] = dir[a] != 0;
    tn[a] = moves[a] ? cross(a, p[a]) : INFINITY;
    tn2[a] = moves[a] ? cross(a, p[a] + step[a]) : INFINITY;
  }
  std::int64_t cell = static_cast<std::int64_t>(w.cell_index({p[0], p[1], p[2]}));
  const std::uint8_t* const radii = c.radii_plus_one();
  for (;;) {
    const int r = radii[cell] - 1;
    double t;
    if (r >= kJumpRadius) {
      t = std::min({moves[0] ? cross(0, p[0] + step[0] * r) : INFINITY, moves[1] ? cross(1, p[1] + step[1] * r) : INFINITY,
                    moves[2] ? cross(2, p[2] + step[2] * r) : INFINITY});
      if (t > t_max_all) return 0;
      for (int a = 0; a < 3; ++a) {
        if (!moves[a]) continue;
        // k = how many planes of this axis the ray has crossed by t, in [0, r + 1].
        const double x = o[a] + t * dir[a];
        const double est = step[a] > 0 ? std::floor(x) - p[a] : std::floor(p[a] - x) + 1;
        int k = static_cast<int>(std::clamp(est, 0.0, static_cast<double>(r + 1)));
        // Then exact: the crossing of plane k is the first one after t.
        double ck = k <= r ? cross(a, p[a] + step[a] * k) : INFINITY;
        if (ck <= t) {
          do ck = ++k <= r ? cross(a, p[a] + step[a] * k) : INFINITY;
          while (ck <= t);
        } else {
          for (double before; k > 0 && (before = cross(a, p[a] + step[a] * (k - 1))) > t; --k) ck = before;
        }
        if (k == 0) continue;
        if (k > left[a]) return 0;  // left the grid, moving away from it: for good
        left[a] -= k;
        p[a] += step[a] * k;
        cell += istep[a] * k;
        tn[a] = k <= r ? ck : cross(a, p[a]);
        tn2[a] = cross(a, p[a] + step[a]);
      }
    } else {
      t = std::min({tn[0], tn[1], tn[2]});
      if (t > t_max_all) return 0;
      for (int a = 0; a < 3; ++a)
        if (tn[a] == t) {
          if (left[a]-- == 0) return 0;
          p[a] += step[a];
          cell += istep[a];
          tn[a] = tn2[a];
          tn2[a] = cross(a, p[a] + step[a]);
        }
    }
    if (radii[cell] == 0) return t;  // occupied
  }
}

DepthImage DepthCamera::render(const WorldGrid& w, const CameraPose& pose, unsigned threads, std::uint32_t frame) const {
  return render(Clearance(w), pose, threads, frame);
}

DepthImage DepthCamera::render(const Clearance& c, const CameraPose& pose, unsigned threads, std::uint32_t frame) const {
  const WorldGrid& w = c.grid();
  DepthImage img;
  img.width = model_.width();
  img.height = model_.height();
  img.depth.assign(static_cast<std::size_t>(img.width) * img.height, 0.f);
  const auto& rays = model_.pixel_rays();
  const double s = w.voxel_size();
  const Eigen::Vector3d origin = camera_centre_voxels(pose, s);
  auto rows = [&](int v0, int v1) {
    std::mt19937 rng(noise_.seed * 2654435761u + frame * 40503u + static_cast<std::uint32_t>(v0));
    std::normal_distribution<double> gauss(0, 1);
    for (int v = (v0 + step_ - 1) / step_ * step_; v < v1; v += step_)
      for (int u = 0; u < img.width; u += step_) {
        const std::size_t i = static_cast<std::size_t>(v) * img.width + u;
        const Eigen::Vector3d d = pose.R_wc * Eigen::Vector3d(rays[i].x(), rays[i].y(), 1.0);
        const double t = trace_depth_voxels(c, origin, d, range_.far);
        if (t == 0) {
          img.depth[i] = kNoReturn;
          continue;
        }
        if (!range_.measures(t)) {  // nearer than the near plane
          img.depth[i] = kTooClose;
          continue;
        }
        double z = t * s;
        if (noise_.enabled) z += gauss(rng) * noise_.sigma(z);
        img.depth[i] = z <= far_m_ ? static_cast<float>(z) : kNoReturn;
      }
  };
  threads = std::max(1u, threads);
  std::vector<std::thread> pool;
  const int per = (img.height + static_cast<int>(threads) - 1) / static_cast<int>(threads);
  for (unsigned t = 1; t < threads; ++t)
    pool.emplace_back(rows, std::min(img.height, static_cast<int>(t) * per), std::min(img.height, static_cast<int>(t + 1) * per));
  rows(0, std::min(img.height, per));
  for (auto& t : pool) t.join();
  return img;
}

}  // namespace excov::sim
