#include "two_rooms_world.hpp"

#include <cmath>

namespace excov::sim {

WorldGrid make_two_rooms(std::uint32_t voxel_size_um, double max_bytes) {
  const double s = voxel_size_um / 1e6;
  auto v = [&](double metres) { return static_cast<std::int32_t>(std::lround(metres / s)); };
  const std::int32_t X = v(10), Y = v(4), Z = v(2);
  check_world_box(X, Y, Z, s, max_bytes, "two-rooms");
  WorldGrid w(voxel_size_um, {0, 0, 0}, X, Y, Z, max_bytes);
  w.fill_shell(1);  // floor, ceiling and outer walls
  const std::int32_t wall = v(3);
  w.fill({wall, 0, 0}, {wall, Y - 1, Z - 1});  // the dividing wall
  // Its door, 1.2 m wide: the 0.6 m body on a 0.2 m lattice needs the map to
  // know 0.7 m of it free, and the sensor model blurs the frame by a voxel
  // (a 0.9 m door stays shut to this MAV: measured, docs/sim.md).
  w.fill({wall, v(1.4), 1}, {wall, v(2.6) - 1, v(1.7) - 1}, false);
  w.fill({v(1.2), v(1.0), 1}, {v(1.5) - 1, v(1.3) - 1, Z - 2});  // a pillar in the west room
  w.start = {v(1.5), v(2.5), v(1.0)};
  w.name = "two-rooms";
  return w;
}

}  // namespace excov::sim
