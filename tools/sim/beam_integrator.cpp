#include "beam_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace excov::sim {

std::size_t BeamIntegrator::integrate(VoxelMap& map, const DepthImage& img, const CameraPose& pose) {
  const double s = map.voxel_size_um() / 1e6;
  const Eigen::Vector3d o = pose.centre / s;
  const double sig = model_.sigma / s, range = model_.max_range / s;
  // Dense marks over the cube the beams can reach: 1 free, 2 occupied.
  const int R = static_cast<int>(std::ceil(range + sig)) + 2;
  const VoxelKey c{static_cast<int>(std::floor(o.x())), static_cast<int>(std::floor(o.y())), static_cast<int>(std::floor(o.z()))};
  const int n = 2 * R + 1;
  marks_.assign(static_cast<std::size_t>(n) * n * n, 0);
  auto mark = [&](int x, int y, int z, std::uint8_t m) {
    auto& cell = marks_[(static_cast<std::size_t>(z - c.z + R) * n + (y - c.y + R)) * n + (x - c.x + R)];
    if (m > cell) cell = m;
  };
  const auto& rays = camera_.pixel_rays();
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * img.width + u;
      const double z = img.depth[i] / s;  // 0: no return
      const double t_end = z > 0 ? z + sig : range;
      const Eigen::Vector3d d = pose.R_wc * Eigen::Vector3d(rays[i].x(), rays[i].y(), 1.0);
      int p[3], step[3];
      double t_next[3];
      for (int a = 0; a < 3; ++a) {
        p[a] = static_cast<int>(std::floor(o[a]));
        step[a] = d[a] > 0 ? 1 : -1;
        t_next[a] = d[a] != 0 ? (p[a] + (d[a] > 0 ? 1 : 0) - o[a]) / d[a] : INFINITY;
      }
      double t_in = 0;
      for (;;) {
        const double t_out = std::min({t_next[0], t_next[1], t_next[2]});
        // The voxel p spans depths [t_in, t_out] along this beam.
        if (z > 0 && t_out > z - sig) {
          if (t_in < z + sig) mark(p[0], p[1], p[2], 2);
        } else {
          mark(p[0], p[1], p[2], 1);
        }
        if (t_out >= t_end) break;
        t_in = t_out;
        for (int a = 0; a < 3; ++a)  // through an edge or corner: step all tied axes (as the depth camera does)
          if (t_next[a] == t_out) {
            p[a] += step[a];
            t_next[a] = (p[a] + (step[a] > 0 ? 1 : 0) - o[a]) / d[a];  // from the plane: exact ties
          }
      }
    }
  std::size_t updated = 0;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const std::uint8_t m = marks_[(static_cast<std::size_t>(z) * n + y) * n + x];
        if (!m) continue;
        map.integrate({c.x + x - R, c.y + y - R, c.z + z - R}, m == 2 ? model_.l_occ : model_.l_free);
        ++updated;
      }
  return updated;
}

}  // namespace excov::sim
