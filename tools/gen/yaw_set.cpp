#include "yaw_set.hpp"

#include <cmath>
#include <utility>

namespace excov::gen {

double angle_between(double a, double b) {
  double d = std::fmod(std::fabs(a - b), 2 * M_PI);
  return d > M_PI ? 2 * M_PI - d : d;
}

YawSet make_yaw_set(const YawConfig& c) {
  YawSet s;
  if (c.count > 0) {
    // SBPL's convention: headings are integer vectors so that straight moves
    // along them end on lattice points. First quadrant, then quarter turns.
    std::vector<std::pair<int, int>> q;
    if (c.count == 4) q = {{1, 0}};
    if (c.count == 8) q = {{1, 0}, {1, 1}};
    if (c.count == 16) q = {{1, 0}, {2, 1}, {1, 1}, {1, 2}};
    for (int turn = 0; turn < 4; ++turn) {
      for (std::size_t i = 0; i < q.size(); ++i) {
        auto [x, y] = q[i];
        for (int t = 0; t < turn; ++t) std::tie(x, y) = std::pair{-y, x};
        Yaw y0;
        y0.heading_x = x;
        y0.heading_y = y;
        const double n = std::hypot(x, y);
        y0.cos = x / n;
        y0.sin = y / n;
        y0.angle_rad = std::atan2(y, x);
        if (y0.angle_rad < 0) y0.angle_rad += 2 * M_PI;
        y0.frustum = static_cast<int>(i);
        y0.quarter_turns = turn;
        s.yaws.push_back(y0);
      }
    }
    for (std::size_t i = 0; i < q.size(); ++i) s.canonical.push_back(static_cast<int>(i));
    return s;
  }
  // Explicit angles: a yaw reuses an earlier frustum only when its angle is
  // that one's plus an exact multiple of 90 degrees (as written in degrees).
  for (std::size_t j = 0; j < c.angles_deg.size(); ++j) {
    Yaw y;
    const double a = c.angles_deg[j];
    y.angle_rad = a * M_PI / 180.0;
    y.cos = std::cos(y.angle_rad);
    y.sin = std::sin(y.angle_rad);
    if (std::fmod(a, 90.0) == 0) {  // exact axis headings: cos(pi/2) is not 0 in double
      const int q = static_cast<int>(a / 90.0);
      y.cos = q == 0 ? 1 : q == 2 ? -1 : 0;
      y.sin = q == 1 ? 1 : q == 3 ? -1 : 0;
      y.heading_x = static_cast<int>(y.cos);
      y.heading_y = static_cast<int>(y.sin);
    }
    y.frustum = -1;
    for (int ci = 0; ci < static_cast<int>(s.canonical.size()) && y.frustum < 0; ++ci) {
      const double base = c.angles_deg[static_cast<std::size_t>(s.canonical[ci])];
      for (int t = 1; t < 4; ++t)
        if (std::fmod(base + 90.0 * t, 360.0) == a) {
          y.frustum = ci;
          y.quarter_turns = t;
          // Use the exactly rotated cos/sin so that the frustum and its yaw agree.
          const Yaw& b = s.yaws[static_cast<std::size_t>(s.canonical[ci])];
          double cs = b.cos, sn = b.sin;
          for (int k = 0; k < t; ++k) std::tie(cs, sn) = std::pair{-sn, cs};
          y.cos = cs;
          y.sin = sn;
          break;
        }
    }
    if (y.frustum < 0) {
      y.frustum = static_cast<int>(s.canonical.size());
      s.canonical.push_back(static_cast<int>(j));
    }
    s.yaws.push_back(y);
  }
  return s;
}

}  // namespace excov::gen
