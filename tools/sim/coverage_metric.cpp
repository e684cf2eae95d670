#include "coverage_metric.hpp"

#include <algorithm>
#include <cmath>
#include <queue>

namespace excov::sim {

namespace {
const int kStep[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
}

CoverageMetric::CoverageMetric(const WorldGrid& truth, const gen::Config& config)
    : truth_(truth), config_(config), model_(config.camera), range_(gen::depth_range_voxels(config)) {
  // Free space connected to the start.
  const VoxelKey lo = truth.min();
  auto id = [&](VoxelKey k) { return truth.cell_index(k); };
  reachable_.assign(truth.cell_count(), 0);
  std::queue<VoxelKey> q;
  if (truth.inside(truth.start) && !truth.occupied(truth.start)) {
    q.push(truth.start);
    reachable_[id(truth.start)] = 1;
  }
  while (!q.empty()) {
    const VoxelKey k = q.front();
    q.pop();
    ++reachable_count_;
    for (const auto& st : kStep) {
      const VoxelKey m{k.x + st[0], k.y + st[1], k.z + st[2]};
      if (!truth.inside(m) || truth.occupied(m) || reachable_[id(m)]) continue;
      reachable_[id(m)] = 1;
      q.push(m);
    }
  }
  // One pass over the occupied voxels: exposed faces (reachable free
  // neighbour across the face), and the surface voxels (any free neighbour)
  // bucketed per chunk for faces_seen.
  chunks_x_ = (truth.size_x() + kChunk - 1) / kChunk;
  chunks_y_ = (truth.size_y() + kChunk - 1) / kChunk;
  chunks_z_ = (truth.size_z() + kChunk - 1) / kChunk;
  surface_.assign(static_cast<std::size_t>(chunks_x_) * chunks_y_ * chunks_z_, {});
  for (std::int32_t z = lo.z; z <= truth.max().z; ++z)
    for (std::int32_t y = lo.y; y <= truth.max().y; ++y)
      for (std::int32_t x = lo.x; x <= truth.max().x; ++x) {
        if (!truth.occupied({x, y, z})) continue;
        bool surface = false;
        for (int d = 0; d < 6; ++d) {
          const VoxelKey m{x + kStep[d][0], y + kStep[d][1], z + kStep[d][2]};
          surface = surface || !truth.occupied(m);
          if (truth.inside(m) && reachable_[id(m)]) exposed_.insert(key({{x, y, z}, d}));
        }
        if (!surface) continue;
        const std::size_t c = (static_cast<std::size_t>((z - lo.z) / kChunk) * chunks_y_ + (y - lo.y) / kChunk) * chunks_x_ +
                              (x - lo.x) / kChunk;
        surface_[c].push_back({x, y, z});
      }
}

std::vector<Face> CoverageMetric::faces_seen(const CameraPose& pose) const {
  const auto& cam = config_.camera;
  const int W = cam.width, H = cam.height;
  const double s = truth_.voxel_size();
  const Eigen::Vector3d C = camera_centre_voxels(pose, s);  // voxel units
  const Eigen::Matrix3d Rcw = pose.R_wc.transpose();
  const gen::DepthRange& range = range_;
  const double cov = range.coverage;
  const double cos_max = std::cos(config_.theta_max_deg * M_PI / 180.0);
  const gen::CameraModel& model = model_;
  const bool pinhole = cam.distortion.empty();
  auto project = [&](const Eigen::Vector3d& pw, Eigen::Vector2d& uv) {
    const Eigen::Vector3d pc = Rcw * (pw - C);
    if (pc.z() <= 1e-9) return false;
    if (pinhole) uv = {cam.fx * pc.x() / pc.z() + cam.cx, cam.fy * pc.y() / pc.z() + cam.cy};
    else uv = model.project({pc})[0];
    return true;
  };
  // Candidate faces: occupied voxels within the coverage range whose
  // neighbour across the face is free and whose outer side the camera is on.
  struct Cand {
    Face f;
    std::array<Eigen::Vector2d, 4> q;
    double plane;
    int pixels = 0;
    bool good_angle;
    bool beyond_near;  // nearer voxels are drawn (they hide) but never count
  };
  std::vector<Cand> cands;
  const int r = static_cast<int>(std::ceil(cov)) + 1;
  const VoxelKey c0{static_cast<int>(std::floor(C.x())), static_cast<int>(std::floor(C.y())), static_cast<int>(std::floor(C.z()))};
  const VoxelKey lo = truth_.min();
  auto chunk_range = [&](int c, int l, int n) {
    return std::pair{std::clamp((c - r - l) / kChunk, 0, n - 1), std::clamp((c + r - l) / kChunk, 0, n - 1)};
  };
  const auto [cx0, cx1] = chunk_range(c0.x, lo.x, chunks_x_);
  const auto [cy0, cy1] = chunk_range(c0.y, lo.y, chunks_y_);
  const auto [cz0, cz1] = chunk_range(c0.z, lo.z, chunks_z_);
  for (int kz = cz0; kz <= cz1 && !surface_.empty(); ++kz)
    for (int ky = cy0; ky <= cy1; ++ky)
      for (int kx = cx0; kx <= cx1; ++kx)
        for (const VoxelKey& k : surface_[(static_cast<std::size_t>(kz) * chunks_y_ + ky) * chunks_x_ + kx]) {
        const int x = k.x, y = k.y, z = k.z;
        const Eigen::Vector3d centre(x + 0.5, y + 0.5, z + 0.5);
        const Eigen::Vector3d to_cam = C - centre;
        if (!range.in_coverage((centre - C).squaredNorm())) continue;
        const double dist = to_cam.norm();
        const bool beyond_near = range.beyond_near((centre - C).dot(pose.R_wc.col(2)));
        for (int d = 0; d < 6; ++d) {
          const int a = d / 2;
          const bool pos = d & 1;
          const double plane = pos ? (a == 0 ? x : a == 1 ? y : z) + 1 : (a == 0 ? x : a == 1 ? y : z);
          if (!(pos ? C[a] > plane : C[a] < plane)) continue;
          if (truth_.occupied({x + kStep[d][0], y + kStep[d][1], z + kStep[d][2]})) continue;  // interior
          Cand cd{{k, d}, {}, plane, 0, (pos ? 1 : -1) * to_cam[a] > cos_max * dist, beyond_near};
          const int b = (a + 1) % 3, c = (a + 2) % 3, bs[4] = {0, 1, 1, 0}, cs[4] = {0, 0, 1, 1};
          bool ok = true;
          for (int i = 0; i < 4 && ok; ++i) {
            Eigen::Vector3d p;
            p[a] = plane;
            p[b] = (b == 0 ? x : b == 1 ? y : z) + bs[i];
            p[c] = (c == 0 ? x : c == 1 ? y : z) + cs[i];
            ok = project(p, cd.q[i]);
          }
          if (ok) cands.push_back(cd);
        }
      }
  // Per-pixel depth test over all candidate faces.
  std::vector<double> depth(static_cast<std::size_t>(W) * H, INFINITY);
  std::vector<int> owner(static_cast<std::size_t>(W) * H, -1);
  const auto& rays = model.pixel_rays();
  for (std::size_t id = 0; id < cands.size(); ++id) {
    auto& cd = cands[id];
    double u0 = 1e18, u1 = -1e18, v0 = 1e18, v1 = -1e18;
    for (const auto& p : cd.q) {
      u0 = std::min(u0, p.x()); u1 = std::max(u1, p.x()); v0 = std::min(v0, p.y()); v1 = std::max(v1, p.y());
    }
    double area2 = 0;
    for (int i = 0; i < 4; ++i) area2 += cd.q[i].x() * cd.q[(i + 1) % 4].y() - cd.q[(i + 1) % 4].x() * cd.q[i].y();
    const double sg = area2 > 0 ? 1 : -1;
    const int a = cd.f.dir / 2;
    // Pixel centres inside the quad: every edge function >= 0 (orientation
    // sg). For a fixed row each edge function is monotone in px, also in
    // floating point (a difference, then a product by a constant, then a
    // difference: each rounding is monotone), so the inside pixels of a row
    // are one run [lo, hi], found by stepping from the line's crossing and
    // checked with the very predicate.
    const Eigen::Vector3d Ra = pose.R_wc.row(a).transpose();
    for (int py = std::max(0, static_cast<int>(std::floor(v0))); py <= std::min(H - 1, static_cast<int>(std::ceil(v1))); ++py) {
      int lo = std::max(0, static_cast<int>(std::floor(u0))), hi = std::min(W - 1, static_cast<int>(std::ceil(u1)));
      for (int i = 0; i < 4 && lo <= hi; ++i) {
        const auto& p0 = cd.q[i];
        const auto& p1 = cd.q[(i + 1) % 4];
        const double k = (p1.x() - p0.x()) * (py - p0.y()), dy = p1.y() - p0.y();
        auto inside = [&](int px) { return sg * (k - dy * (px - p0.x())) >= 0; };
        if (sg * dy == 0) {
          if (!inside(lo)) hi = lo - 1;  // the whole row is on one side
          continue;
        }
        // The crossing, clamped to the run so the steps below stay short.
        const double cross = p0.x() + k / dy;
        int m = std::isfinite(cross) ? static_cast<int>(std::clamp(std::floor(cross), lo - 1.0, hi + 1.0)) : lo;
        if (sg * dy > 0) {  // inside for px up to the crossing: an upper end
          while (m >= lo && !inside(m)) --m;
          while (m + 1 <= hi && inside(m + 1)) ++m;
          hi = std::min(hi, m);
        } else {            // inside from the crossing on: a lower end
          ++m;
          while (m <= hi && !inside(m)) ++m;
          while (m - 1 >= lo && inside(m - 1)) --m;
          lo = std::max(lo, m);
        }
      }
      if (lo > hi) continue;
      cd.pixels += hi - lo + 1;
      const double num = cd.plane - C[a];
      for (int px = lo; px <= hi; ++px) {
        const std::size_t pi = static_cast<std::size_t>(py) * W + px;
        const double t = num / (Ra.x() * rays[pi].x() + Ra.y() * rays[pi].y() + Ra.z());
        if (t < depth[pi]) {
          depth[pi] = t;
          owner[pi] = static_cast<int>(id);
        }
      }
    }
  }
  std::vector<char> visible(cands.size(), 0);
  for (int o : owner)
    if (o >= 0) visible[static_cast<std::size_t>(o)] = 1;
  std::vector<Face> out;
  for (std::size_t id = 0; id < cands.size(); ++id)
    if (visible[id] && cands[id].good_angle && cands[id].beyond_near && cands[id].pixels >= config_.min_face_pixels)
      out.push_back(cands[id].f);
  return out;
}

std::size_t CoverageMetric::observe(const CameraPose& pose) {
  std::size_t fresh = 0;
  for (const Face& f : faces_seen(pose)) {
    const auto k = key(f);
    if (exposed_.count(k) && observed_.insert(k).second) ++fresh;
  }
  return fresh;
}

}  // namespace excov::sim
