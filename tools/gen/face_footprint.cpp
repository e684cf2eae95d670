#include "face_footprint.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>

namespace excov::gen {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P3 = K::Point_3;
}  // namespace

std::vector<std::vector<FaceFootprint>> face_footprints(const std::vector<FrustumVoxel>& voxels, std::size_t begin,
                                                        std::size_t end, const CameraPose& pose,
                                                        const CameraModel& camera, const Config& config) {
  const int W = camera.width(), H = camera.height();
  const Eigen::Vector3d& C = pose.centre;
  const P3 c(C.x(), C.y(), C.z());
  // Second point of every pixel's ray: C + R_wc * direction.
  std::vector<P3> ray_point;
  ray_point.reserve(camera.pixel_directions().size());
  for (const auto& d : camera.pixel_directions()) {
    const Eigen::Vector3d q = C + pose.R_wc * d;
    ray_point.emplace_back(q.x(), q.y(), q.z());
  }
  const double cos_max = std::cos(config.theta_max_deg * M_PI / 180.0);
  const Eigen::Matrix3d R_cw = pose.R_wc.transpose();

  std::vector<std::vector<FaceFootprint>> out(end - begin);
  // With distortion the projected edges bend: probe 8 points per edge.
  const int per_edge = camera.config().distortion.empty() ? 1 : 8;
  std::vector<Eigen::Vector3d> probe(static_cast<std::size_t>(4 * per_edge));
  for (std::size_t u = begin; u < end; ++u) {
    const auto& o = voxels[u].offset;
    const Eigen::Vector3d centre(o[0] + 0.5, o[1] + 0.5, o[2] + 0.5);
    const Eigen::Vector3d to_cam = C - centre;
    for (int dir = 0; dir < 6; ++dir) {
      const int a = dir / 2, b = (a + 1) % 3, cax = (a + 2) % 3;
      const bool pos = dir % 2 == 1;
      const double plane = pos ? o[a] + 1 : o[a];
      if (!(pos ? C[a] > plane : C[a] < plane)) continue;  // camera not on the outer side
      // Corners in cyclic order around the face.
      std::array<Eigen::Vector3d, 4> q;
      const double bs[4] = {0, 1, 1, 0}, cs[4] = {0, 0, 1, 1};
      for (int i = 0; i < 4; ++i) {
        q[i][a] = plane;
        q[i][b] = o[b] + bs[i];
        q[i][cax] = o[cax] + cs[i];
      }
      std::array<P3, 4> A;
      for (int i = 0; i < 4; ++i) A[i] = P3(q[i].x(), q[i].y(), q[i].z());
      Eigen::Vector3d fc = centre;
      fc[a] = plane;
      const auto inside_sign = CGAL::orientation(c, P3(fc.x(), fc.y(), fc.z()), A[0], A[1]);
      // Pixel box from the projected corners (and edge points), with a margin
      // for rounding and for distortion bending the edges between probes.
      for (int i = 0; i < 4; ++i)
        for (int k = 0; k < per_edge; ++k) {
          const double t = static_cast<double>(k) / per_edge;
          probe[static_cast<std::size_t>(i * per_edge + k)] = R_cw * (q[i] * (1 - t) + q[(i + 1) % 4] * t - C);
        }
      const auto px = camera.project(probe);
      double u0 = 1e18, u1 = -1e18, v0 = 1e18, v1 = -1e18;
      for (const auto& p : px) {
        u0 = std::min(u0, p.x());
        u1 = std::max(u1, p.x());
        v0 = std::min(v0, p.y());
        v1 = std::max(v1, p.y());
      }
      const int margin = camera.config().distortion.empty() ? 1 : 3;
      const int x0 = std::max(0, static_cast<int>(std::floor(u0)) - margin);
      const int x1 = std::min(W - 1, static_cast<int>(std::ceil(u1)) + margin);
      const int y0 = std::max(0, static_cast<int>(std::floor(v0)) - margin);
      const int y1 = std::min(H - 1, static_cast<int>(std::ceil(v1)) + margin);
      FaceFootprint f;
      f.dir = static_cast<std::uint8_t>(dir);
      for (int y = y0; y <= y1; ++y) {
        int run = -1;
        for (int x = x0; x <= x1 + 1; ++x) {
          bool in = false;
          if (x <= x1) {
            const P3& r = ray_point[static_cast<std::size_t>(y) * W + x];
            in = true;
            for (int i = 0; i < 4 && in; ++i) {
              const auto s = CGAL::orientation(c, r, A[i], A[(i + 1) % 4]);
              in = s == inside_sign || s == CGAL::COPLANAR;
            }
          }
          if (in && run < 0) run = x;
          if (!in && run >= 0) {
            f.spans.push_back({static_cast<std::uint16_t>(y), static_cast<std::uint16_t>(run), static_cast<std::uint16_t>(x)});
            f.pixels += static_cast<std::uint32_t>(x - run);
            run = -1;
          }
        }
      }
      if (f.pixels == 0) continue;
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[a] = pos ? 1 : -1;
      f.good = n.dot(to_cam) > cos_max * to_cam.norm() && f.pixels >= static_cast<std::uint32_t>(config.min_face_pixels);
      out[u - begin].push_back(std::move(f));
    }
  }
  return out;
}

}  // namespace excov::gen
