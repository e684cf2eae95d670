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
  std::vector<Eigen::Vector3d> ray_dir;  // ray_point - C, for the float pre-test
  ray_point.reserve(camera.pixel_directions().size());
  ray_dir.reserve(camera.pixel_directions().size());
  for (const auto& d : camera.pixel_directions()) {
    const Eigen::Vector3d q = C + pose.R_wc * d;
    ray_point.emplace_back(q.x(), q.y(), q.z());
    ray_dir.push_back(q - C);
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
      // A face reaching behind the camera (an occluder next to it): a pinhole
      // projects the part in front (clipped at a small depth; straight edges
      // stay straight), a distorted camera scans the whole image (its model
      // is not meant for points far outside the view).
      bool in_front = true;
      for (const auto& p : probe) in_front = in_front && p.z() > 1e-6;
      int x0 = 0, x1 = W - 1, y0 = 0, y1 = H - 1;
      std::vector<Eigen::Vector3d> clipped;
      if (!in_front && camera.config().distortion.empty()) {
        constexpr double kMinDepth = 1e-3;
        for (std::size_t i = 0; i < probe.size(); ++i) {
          const Eigen::Vector3d& p = probe[i];
          const Eigen::Vector3d& q = probe[(i + 1) % probe.size()];
          if (p.z() >= kMinDepth) clipped.push_back(p);
          if ((p.z() >= kMinDepth) != (q.z() >= kMinDepth)) clipped.push_back(p + (q - p) * ((kMinDepth - p.z()) / (q.z() - p.z())));
        }
        if (clipped.empty()) continue;  // wholly behind the camera
      }
      if (in_front || !clipped.empty()) {
        const auto px = camera.project(in_front ? probe : clipped);
        double u0 = 1e18, u1 = -1e18, v0 = 1e18, v1 = -1e18;
        for (const auto& p : px) {
          u0 = std::min(u0, p.x());
          u1 = std::max(u1, p.x());
          v0 = std::min(v0, p.y());
          v1 = std::max(v1, p.y());
        }
        const int margin = camera.config().distortion.empty() ? 1 : 3;
        x0 = std::max(0, static_cast<int>(std::max(-1e9, std::floor(u0))) - margin);
        x1 = std::min(W - 1, static_cast<int>(std::min(1e9, std::ceil(u1))) + margin);
        y0 = std::max(0, static_cast<int>(std::max(-1e9, std::floor(v0))) - margin);
        y1 = std::min(H - 1, static_cast<int>(std::min(1e9, std::ceil(v1))) + margin);
      }
      // The orientation tests below test the ray's whole line; the hit must
      // also be in front of the camera: the ray heads toward the face's plane.
      const double toward = plane - C[a];
      // A float pre-test decides every pixel clearly inside or outside the
      // face; the exact predicate decides the rest. In front of the camera:
      // the face's corners in normalised image coordinates (x/z, y/z) form a
      // convex quad, and a pixel's undistorted ray is inside exactly when its
      // normalised coordinates are; more than 1e-9 (5e-7 px at f = 525) from
      // every edge decides (rounding is ~1e-15). Reaching behind the camera:
      // the ray's hit on the face's plane, more than 1e-9 voxel inside or
      // outside the square.
      std::array<Eigen::Vector3d, 4> edge;  // (nx, ny, c): signed distance nx x + ny y + c, inside > 0
      edge.fill(Eigen::Vector3d::Zero());
      bool edges_ok = in_front;
      if (in_front) {
        std::array<Eigen::Vector2d, 4> qn;
        for (int i = 0; i < 4; ++i) {
          const Eigen::Vector3d pc = R_cw * (q[i] - C);
          qn[i] = {pc.x() / pc.z(), pc.y() / pc.z()};
        }
        double area2 = 0;
        for (int i = 0; i < 4; ++i) area2 += qn[i].x() * qn[(i + 1) % 4].y() - qn[(i + 1) % 4].x() * qn[i].y();
        const double sg = area2 > 0 ? 1 : -1;
        for (int i = 0; i < 4; ++i) {
          const Eigen::Vector2d d = qn[(i + 1) % 4] - qn[i];
          const double len = d.norm();
          edges_ok = edges_ok && len > 1e-12;
          if (len > 0) edge[i] = Eigen::Vector3d(-d.y(), d.x(), d.y() * qn[i].x() - d.x() * qn[i].y()) * (sg / len);
        }
      }
      const auto& rays = camera.pixel_rays();
      const double lo_b = o[b], lo_c = o[cax];
      auto pre_test = [&](std::size_t i) {
        constexpr double m = 1e-9;
        if (edges_ok) {
          int r = 1;
          for (const auto& e : edge) {
            const double dist = e.x() * rays[i].x() + e.y() * rays[i].y() + e.z();
            if (dist < -m) return -1;
            if (dist <= m) r = 0;
          }
          return r;
        }
        const Eigen::Vector3d& d = ray_dir[i];
        if (std::fabs(d[a]) < 1e-9 * d.norm()) return 0;  // grazing the plane: ask the exact test
        const double t = toward / d[a];
        if (t <= 0) return -1;  // the plane is behind the camera along this ray
        const double qb = C[b] + t * d[b] - lo_b, qc = C[cax] + t * d[cax] - lo_c;
        if (qb < -m || qb > 1 + m || qc < -m || qc > 1 + m) return -1;
        if (qb > m && qb < 1 - m && qc > m && qc < 1 - m) return 1;
        return 0;
      };
      FaceFootprint f;
      f.dir = static_cast<std::uint8_t>(dir);
      for (int y = y0; y <= y1; ++y) {
        int run = -1;
        for (int x = x0; x <= x1 + 1; ++x) {
          bool in = false;
          const int decided = x <= x1 ? pre_test(static_cast<std::size_t>(y) * W + x) : 0;  // +1 in, -1 out, 0 ask
          if (decided != 0) {
            in = decided > 0;
          } else if (x <= x1) {
            const P3& r = ray_point[static_cast<std::size_t>(y) * W + x];
            const double heading = (a == 0 ? r.x() : a == 1 ? r.y() : r.z()) - C[a];
            in = toward > 0 ? heading > 0 : heading < 0;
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
      // Faces of a voxel nearer than the near plane hide, but never count.
      f.good = voxels[u].beyond_near && n.dot(to_cam) > cos_max * to_cam.norm() &&
               f.pixels >= static_cast<std::uint32_t>(config.min_face_pixels);
      out[u - begin].push_back(std::move(f));
    }
  }
  return out;
}

}  // namespace excov::gen
