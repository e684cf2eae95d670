// A world without walls around it: free-standing pillars on a floor, 3.2 x
// 2.4 x 1.4 m, so that the box of the world is the flight volume (what the
// pilots and the bound must keep to).
#pragma once

#include "world_grid.hpp"

namespace excov::test {

inline sim::WorldGrid pillars_world() {
  sim::WorldGrid w(100000, {0, 0, 0}, 32, 24, 14);
  w.fill({0, 0, 0}, {31, 23, 0});
  for (int x = 10; x < 32; x += 12)
    for (int y = 8; y < 24; y += 12) w.fill({x, y, 1}, {x + 2, y + 2, 13});
  w.start = {5, 5, 10};
  w.name = "pillars";
  return w;
}

}  // namespace excov::test
