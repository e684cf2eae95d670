#include "motion_primitives.hpp"

#include <cmath>
#include <numeric>

#include "view_frustum.hpp"

namespace excov::gen {

std::vector<MotionPrimitive> make_primitives(const Config& c, const CameraModel& cam, const YawSet& ys) {
  std::vector<MotionPrimitive> out;
  const int n = static_cast<int>(ys.yaws.size());
  const int m = c.lattice_voxels();
  const int L = c.motion.max_step;
  const int Lz = c.motion.vertical_moves ? L : 0;
  for (int k = 0; k < n; ++k) {
    const Yaw& y = ys.yaws[static_cast<std::size_t>(k)];
    if (n > 1) {
      for (int step : {+1, -1}) {
        const int e = (k + step + n) % n;
        if (step == -1 && e == (k + 1) % n) break;  // two yaws: one neighbour
        MotionPrimitive p;
        p.start_yaw = k;
        p.end_yaw = e;
        p.kind = format::PrimitiveKind::kTurn;
        const double dpsi = angle_between(y.angle_rad, ys.yaws[static_cast<std::size_t>(e)].angle_rad);
        p.cost_ms = static_cast<std::uint32_t>(std::max(1.0, std::ceil(dpsi * 180.0 / M_PI / c.motion.yaw_rate_deg * 1000.0 - 1e-9)));
        out.push_back(p);
      }
    }
    const ViewFrustum f(c, cam, camera_pose(c, y));
    for (int dz = -Lz; dz <= Lz; ++dz)
      for (int dy = -L; dy <= L; ++dy)
        for (int dx = -L; dx <= L; ++dx) {
          if (dx == 0 && dy == 0) continue;  // no pure vertical moves: the camera cannot see straight up/down
          if (std::gcd(std::gcd(std::abs(dx), std::abs(dy)), std::abs(dz)) != 1) continue;  // multiples are repeats
          const Eigen::Vector3d d(dx, dy, dz);
          if (!f.sees_direction(d)) continue;
          MotionPrimitive p;
          p.start_yaw = p.end_yaw = k;
          p.kind = format::PrimitiveKind::kStraight;
          p.offset = {dx * m, dy * m, dz * m};
          const double len_m = d.norm() * m * c.voxel_size;
          p.length_um = static_cast<std::uint32_t>(std::llround(len_m * 1e6));
          p.cost_ms = static_cast<std::uint32_t>(std::max(1.0, std::ceil(len_m / c.motion.speed * 1000.0 - 1e-9)));
          out.push_back(p);
        }
  }
  return out;
}

}  // namespace excov::gen
