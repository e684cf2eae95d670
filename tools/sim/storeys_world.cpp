#include "storeys_world.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "office_world.hpp"

namespace excov::sim {

WorldGrid make_two_storey_office(const StoreysParams& p) {
  OfficeParams o;
  o.voxel_size_um = p.voxel_size_um;
  o.max_bytes = p.max_bytes;
  o.seed = p.seed;
  const WorldGrid ground = make_office(o);
  o.seed = p.seed + 1;
  const WorldGrid upper = make_office(o);
  const std::int32_t X = ground.size_x(), Y = ground.size_y(), Z1 = ground.size_z();
  const std::int32_t Z = 2 * Z1 - 1;  // the shared slab once
  const std::string name = "two-storey-seed" + std::to_string(p.seed);
  const double s = p.voxel_size_um / 1e6;
  check_world_box(X, Y, Z, s, p.max_bytes, name);
  WorldGrid w(p.voxel_size_um, {0, 0, 0}, X, Y, Z, p.max_bytes);
  w.name = name;
  for (std::int32_t z = 0; z < Z1; ++z)
    for (std::int32_t y = 0; y < Y; ++y)
      for (std::int32_t x = 0; x < X; ++x) {
        if (ground.occupied({x, y, z})) w.set_occupied({x, y, z});
        if (upper.occupied({x, y, z})) w.set_occupied({x, y, z + Z1 - 1});
      }
  // The atrium: every cell inside its footprint free from above the ground
  // floor's slab to below the roof (the outer walls stay).
  const auto vox = [&](double metres) { return static_cast<std::int32_t>(std::lround(metres / s)); };
  const std::int32_t half = vox(p.atrium_m) / 2, cx = X / 2, cy = Y / 2;
  const std::int32_t t = std::max(1, vox(0.1));
  w.fill({std::max(t, cx - half), std::max(t, cy - half), 1}, {std::min(X - t - 1, cx + half - 1), std::min(Y - t - 1, cy + half - 1), Z - 2},
         false);
  w.start = ground.start;
  return w;
}

}  // namespace excov::sim
