#include "office_world.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "seeded_pick.hpp"
#include "tool_errors.hpp"

namespace excov::sim {

namespace {
// The larger office (OfficeParams::rooms_x, rooms_y). Along y, bands from
// south to north: row 0, corridor 0, rows 1 and 2, corridor 1, row 3, ...
// (a last row alone gets its corridor north of it), so every row has one
// corridor beside it; adjacent rows share a wall.
WorldGrid make_large_office(const OfficeParams& p) {
  const double s = p.voxel_size_um / 1e6;
  auto vox = [&](double metres) { return static_cast<std::int32_t>(std::lround(metres / s)); };
  const std::int32_t t = std::max(1, vox(0.1)), cw = vox(2.0), depth = vox(6.5), room = vox(6.0);
  const auto rows = static_cast<std::int32_t>(p.rooms_y), cols = static_cast<std::int32_t>(p.rooms_x);
  // The bands: true a row, false a corridor.
  std::vector<bool> bands;
  for (std::int32_t r = 0; r < rows; r += 2) {
    bands.push_back(true);
    bands.push_back(false);
    if (r + 1 < rows) bands.push_back(true);
  }
  // The rows span x in [x0, x1); the end corridors lie west and east of them.
  const std::int32_t x0 = t + cw + t, x1 = x0 + cols * room, X = x1 + t + cw + t, Z = vox(p.height_m);
  std::int32_t Y = t;
  for (std::size_t b = 0; b < bands.size(); ++b)
    Y += bands[b] ? (b > 0 && !bands[b - 1] ? t : 0) + depth + t : cw;
  if (!bands.back()) Y += t;
  const std::string name = "office-" + std::to_string(cols) + "x" + std::to_string(rows) + "-seed" + std::to_string(p.seed);
  check_world_box(X, Y, Z, s, p.max_bytes, name);
  WorldGrid w(p.voxel_size_um, {0, 0, 0}, X, Y, Z, p.max_bytes);
  w.name = name;
  SeededPick pick(p.seed);
  w.fill_shell(t);
  const std::int32_t door_w = vox(p.door_width_m), door_h = vox(2.1);
  std::int32_t y = t, first_corridor = -1;
  for (std::size_t b = 0; b < bands.size(); ++b) {
    if (!bands[b]) {  // a corridor: pillars every 5 m, off-centre so it stays passable
      if (first_corridor < 0) first_corridor = y + cw / 2;
      for (std::int32_t px = x0 + vox(4.0); px < x1 - vox(2.0); px += vox(5.0))
        w.fill({px, y + vox(0.2), 0}, {px + vox(0.4) - 1, y + vox(0.6) - 1, Z - 1});
      y += cw;
      continue;
    }
    if (b > 0 && !bands[b - 1]) {  // the wall on the corridor south of this row
      w.fill({x0 - t, y, 0}, {x1 + t - 1, y + t - 1, Z - 1});
      y += t;
    }
    const std::int32_t y_lo = y, y_hi = y + depth - 1;  // the rooms' free interior
    w.fill({x0 - t, y_hi + 1, 0}, {x1 + t - 1, y_hi + t, Z - 1});  // north wall
    w.fill({x0 - t, y_lo, 0}, {x0 - 1, y_hi, Z - 1});               // west and east walls, on the end corridors
    w.fill({x1, y_lo, 0}, {x1 + t - 1, y_hi, Z - 1});
    const bool corridor_north = b + 1 < bands.size() && !bands[b + 1];
    const std::int32_t door_y = corridor_north ? y_hi + 1 : y_lo - t;
    for (std::int32_t k = 0, x = x0; k < cols; ++k) {
      // rooms_x rooms a row, their partitions within 1 m of the 6 m grid
      const std::int32_t x_end = k + 1 == cols ? x1 : x0 + (k + 1) * room + pick(-vox(1.0), vox(1.0));
      const std::int32_t d = pick(x + t + 1, std::max(x + t + 1, x_end - door_w - t - 1));
      w.fill({d, door_y, 1}, {d + door_w - 1, door_y + t - 1, door_h}, false);
      const int desks = pick(1, 3);
      for (int n = 0; n < desks; ++n) {
        const std::int32_t dx = pick(x + vox(0.6), std::max(x + vox(0.6), x_end - vox(1.8)));
        const std::int32_t dy = pick(y_lo + vox(0.5), std::max(y_lo + vox(0.5), y_hi - vox(1.1)));
        w.fill({dx, dy, 1}, {dx + vox(1.2) - 1, dy + vox(0.6) - 1, vox(0.75)});
      }
      const std::int32_t sy = corridor_north ? y_lo : y_hi - vox(0.4) + 1;  // a shelf against the wall away from the corridor
      const std::int32_t sx = pick(x + vox(0.3), std::max(x + vox(0.3), x_end - vox(1.3)));
      w.fill({sx, sy, 1}, {sx + vox(1.0) - 1, sy + vox(0.4) - 1, vox(1.8)});
      if (x_end < x1) {
        w.fill({x_end, y_lo, 0}, {x_end + t - 1, y_hi, Z - 1});  // partition
        if (pick(0, 2) == 0) {  // one in three: a door to the next room too
          const std::int32_t dy = pick(y_lo + vox(0.5), y_hi - vox(0.5) - door_w);
          w.fill({x_end, dy, 1}, {x_end + t - 1, dy + door_w - 1, door_h}, false);
        }
      }
      x = x_end + t;
    }
    y = y_hi + 1 + t;
  }
  w.start = {t + cw / 2, first_corridor, vox(1.0)};
  return w;
}
}  // namespace

WorldGrid make_office(const OfficeParams& p) {
  if (p.rooms_x || p.rooms_y) {
    if (!p.rooms_x || !p.rooms_y || p.rooms_x > 50 || p.rooms_y > 50)
      throw tools::InputError("--rooms " + std::to_string(p.rooms_x) + "x" + std::to_string(p.rooms_y) +
                              ": expected 1 to 50 rooms along each axis (e.g. 6x4)");
    return make_large_office(p);
  }
  const double s = p.voxel_size_um / 1e6;
  auto vox = [&](double metres) { return static_cast<std::int32_t>(std::lround(metres / s)); };
  const std::int32_t X = vox(p.length_m), Y = vox(p.width_m), Z = vox(p.height_m);
  const std::string name = "office-seed" + std::to_string(p.seed);
  check_world_box(X, Y, Z, s, p.max_bytes, name);
  WorldGrid w(p.voxel_size_um, {0, 0, 0}, X, Y, Z, p.max_bytes);
  w.name = name;
  SeededPick pick(p.seed);
  const std::int32_t t = std::max(1, vox(0.1));  // wall thickness
  // Shell: floor, ceiling, outer walls.
  w.fill_shell(t);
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
