#include "office_world.hpp"

#include <cmath>
#include <random>

namespace excov::sim {

WorldGrid make_office(const OfficeParams& p) {
  const double s = p.voxel_size_um / 1e6;
  auto vox = [&](double metres) { return static_cast<std::int32_t>(std::lround(metres / s)); };
  const std::int32_t X = vox(p.length_m), Y = vox(p.width_m), Z = vox(p.height_m);
  const std::string name = "office-seed" + std::to_string(p.seed);
  check_world_box(X, Y, Z, s, p.max_bytes, name);
  WorldGrid w(p.voxel_size_um, {0, 0, 0}, X, Y, Z, p.max_bytes);
  w.name = name;
  std::mt19937 rng(p.seed);
  auto pick = [&](std::int32_t lo, std::int32_t hi) {  // uniform integer in [lo, hi], platform independent
    return lo + static_cast<std::int32_t>(rng() % static_cast<std::uint32_t>(hi - lo + 1));
  };
  const std::int32_t t = std::max(1, vox(0.1));  // wall thickness
  // Shell: floor, ceiling, outer walls.
  w.fill({0, 0, 0}, {X - 1, Y - 1, 0});
  w.fill({0, 0, Z - 1}, {X - 1, Y - 1, Z - 1});
  w.fill({0, 0, 0}, {t - 1, Y - 1, Z - 1});
  w.fill({X - t, 0, 0}, {X - 1, Y - 1, Z - 1});
  w.fill({0, 0, 0}, {X - 1, t - 1, Z - 1});
  w.fill({0, Y - t, 0}, {X - 1, Y - 1, Z - 1});
  // Corridor along x in the middle, 2 m wide; rooms north and south of it.
  const std::int32_t cw = vox(2.0), c0 = Y / 2 - cw / 2, c1 = c0 + cw;
  const std::int32_t door_w = vox(p.door_width_m), door_h = vox(2.1);
  for (std::int32_t wall_y : {c0 - t, c1}) {
    w.fill({0, wall_y, 0}, {X - 1, wall_y + t - 1, Z - 1});
  }
  // Room partitions every 4-6 m, each room with a door to the corridor.
  for (int side = 0; side < 2; ++side) {
    const std::int32_t y_lo = side == 0 ? t : c1 + t, y_hi = side == 0 ? c0 - t - 1 : Y - t - 1;
    const std::int32_t wall_y = side == 0 ? c0 - t : c1;
    std::int32_t x = t;
    while (x < X - t) {
      std::int32_t room = pick(vox(4.0), vox(6.0));
      if (X - t - (x + room) < vox(3.0)) room = X - t - x;  // no slivers at the end
      const std::int32_t x_end = std::min(X - t, x + room);
      // Door in the corridor wall.
      const std::int32_t d = pick(x + t + 1, std::max(x + t + 1, x_end - door_w - t - 1));
      w.fill({d, wall_y, 1}, {d + door_w - 1, wall_y + t - 1, door_h}, false);
      // Desks (0.75 m high tables on legs are solid blocks here) and a shelf.
      const int desks = pick(1, 3);
      for (int k = 0; k < desks; ++k) {
        const std::int32_t dx = pick(x + vox(0.6), std::max(x + vox(0.6), x_end - vox(1.8)));
        const std::int32_t dy = pick(y_lo + vox(0.5), std::max(y_lo + vox(0.5), y_hi - vox(1.1)));
        w.fill({dx, dy, 1}, {dx + vox(1.2) - 1, dy + vox(0.6) - 1, vox(0.75)});
      }
      const std::int32_t sy = side == 0 ? y_lo : y_hi - vox(0.4) + 1;  // shelf against the outer wall
      const std::int32_t sx = pick(x + vox(0.3), std::max(x + vox(0.3), x_end - vox(1.3)));
      w.fill({sx, sy, 1}, {sx + vox(1.0) - 1, sy + vox(0.4) - 1, vox(1.8)});
      if (x_end < X - t) w.fill({x_end, y_lo, 0}, {x_end + t - 1, y_hi, Z - 1});  // partition
      x = x_end + t;
    }
  }
  // Pillars in the corridor, every ~5 m, off-centre so the corridor stays passable.
  for (std::int32_t px = vox(5.0); px < X - vox(2.0); px += vox(5.0))
    w.fill({px, c0 + vox(0.2), 0}, {px + vox(0.4) - 1, c0 + vox(0.6) - 1, Z - 1});
  w.start = {vox(2.0), (c0 + c1) / 2, vox(1.0)};
  return w;
}

}  // namespace excov::sim
