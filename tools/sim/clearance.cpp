#include "clearance.hpp"

#include <algorithm>

namespace excov::sim {

Clearance::Clearance(const WorldGrid& w) : grid_(&w), dist_(w.cell_count(), kMax + 1) {
  const int nx = w.size_x(), ny = w.size_y(), nz = w.size_z();
  const VoxelKey lo = w.min();
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x)
        if (w.occupied({lo.x + x, lo.y + y, lo.z + z})) dist_[w.cell_index({lo.x + x, lo.y + y, lo.z + z})] = 0;
  const std::size_t sx = 1, sy = static_cast<std::size_t>(nx), sz = sy * static_cast<std::size_t>(ny);
  // With unit weights on all 26 neighbours, a forward pass over the 13
  // neighbours that come earlier in raster order and a backward pass over
  // the 13 later ones give the exact chessboard distance.
  auto pass = [&](int dir) {
    const int z0 = dir > 0 ? 0 : nz - 1, y0 = dir > 0 ? 0 : ny - 1, x0 = dir > 0 ? 0 : nx - 1;
    for (int z = z0; z >= 0 && z < nz; z += dir)
      for (int y = y0; y >= 0 && y < ny; y += dir)
        for (int x = x0; x >= 0 && x < nx; x += dir) {
          const std::size_t i = z * sz + y * sy + x * sx;
          int d = dist_[i];
          if (d == 0) continue;
          // The neighbours before (dir > 0) or after (dir < 0) in raster order:
          // dz = -dir with any dy, dx; dz = 0, dy = -dir with any dx; dz = dy = 0, dx = -dir.
          for (int dz = -1; dz <= 0; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                if (dz == 0 && (dy > 0 || (dy == 0 && dx >= 0))) continue;
                const int qx = x + dx * dir, qy = y + dy * dir, qz = z + dz * dir;
                if (qx < 0 || qy < 0 || qz < 0 || qx >= nx || qy >= ny || qz >= nz) continue;
                d = std::min(d, dist_[qz * sz + qy * sy + qx * sx] + 1);
              }
          dist_[i] = static_cast<std::uint8_t>(std::min(d, kMax + 1));
        }
  };
  pass(+1);
  pass(-1);
}

}  // namespace excov::sim
