#include "maze_world.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "seeded_pick.hpp"

namespace excov::sim {

WorldGrid make_maze(const MazeParams& p) {
  const double s = p.voxel_size_um / 1e6;
  auto vox = [&](double metres) { return static_cast<std::int32_t>(std::lround(metres / s)); };
  const auto n = static_cast<std::int32_t>(p.cells);
  const std::int32_t t = std::max(1, vox(0.1)), c = vox(p.cell_m), X = n * c + t, Y = X, Z = vox(p.height_m);
  const std::string name = "maze-seed" + std::to_string(p.seed);
  check_world_box(X, Y, Z, s, p.max_bytes, name);
  WorldGrid w(p.voxel_size_um, {0, 0, 0}, X, Y, Z, p.max_bytes);
  w.name = name;
  SeededPick pick(p.seed);
  // Walls: east[i][j] between cell (i, j) and (i + 1, j); north[i][j]
  // between (i, j) and (i, j + 1). true: the wall stands.
  std::vector<std::vector<bool>> east(n, std::vector<bool>(n, true)), north = east;
  {  // the spanning tree: a depth-first walk, neighbours in random order
    std::vector<std::vector<bool>> seen(n, std::vector<bool>(n, false));
    std::vector<std::pair<std::int32_t, std::int32_t>> stack{{0, 0}};
    seen[0][0] = true;
    while (!stack.empty()) {
      const auto [i, j] = stack.back();
      std::vector<int> open;
      const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const std::int32_t a = i + di[k], b = j + dj[k];
        if (a >= 0 && a < n && b >= 0 && b < n && !seen[a][b]) open.push_back(k);
      }
      if (open.empty()) {
        stack.pop_back();
        continue;
      }
      const int k = open[static_cast<std::size_t>(pick(0, static_cast<std::int32_t>(open.size()) - 1))];
      const std::int32_t a = i + di[k], b = j + dj[k];
      if (di[k]) east[std::min(i, a)][j] = false;
      else north[i][std::min(j, b)] = false;
      seen[a][b] = true;
      stack.emplace_back(a, b);
    }
  }
  for (std::int32_t i = 0; i < n; ++i)  // loops
    for (std::int32_t j = 0; j < n; ++j) {
      if (i + 1 < n && east[i][j] && pick(0, 5) == 0) east[i][j] = false;
      if (j + 1 < n && north[i][j] && pick(0, 5) == 0) north[i][j] = false;
    }
  // Two halls of 2 x 2 cells, apart from each other: their lower-left cells.
  std::vector<std::pair<std::int32_t, std::int32_t>> halls;
  while (halls.size() < 2 && n >= 4) {
    const std::int32_t i = pick(0, n - 2), j = pick(0, n - 2);
    if (!halls.empty() && std::abs(halls[0].first - i) < 3 && std::abs(halls[0].second - j) < 3) continue;
    halls.emplace_back(i, j);
    east[i][j] = east[i][j + 1] = north[i][j] = north[i + 1][j] = false;
  }
  w.fill({0, 0, 0}, {X - 1, Y - 1, 0});
  w.fill({0, 0, Z - 1}, {X - 1, Y - 1, Z - 1});
  const std::int32_t gap = vox(3.0), stub = (c - t - gap) / 2;
  for (std::int32_t i = 0; i <= n; ++i)
    for (std::int32_t j = 0; j <= n; ++j) {
      const std::int32_t x = i * c, y = j * c;
      const bool hall_post = std::any_of(halls.begin(), halls.end(), [&](const auto& h) { return h.first + 1 == i && h.second + 1 == j; });
      if (!hall_post) w.fill({x, y, 0}, {x + t - 1, y + t - 1, Z - 1});  // the post at the corner
      else w.fill({x - vox(0.2), y - vox(0.2), 0}, {x + vox(0.2) - 1, y + vox(0.2) - 1, Z - 1});  // the hall's pillar
      if (j < n) {  // the wall along y from this post: the outer wall, or east[i - 1][j]
        const bool stands = i == 0 || i == n || east[i - 1][j];
        const bool outer = i == 0 || i == n;
        if (outer) w.fill({x, y, 0}, {x + t - 1, y + c + t - 1, Z - 1});
        else if (stands) w.fill({x, y, 0}, {x + t - 1, y + c - 1, Z - 1});
        else if (!std::any_of(halls.begin(), halls.end(), [&](const auto& h) { return h.first + 1 == i && (h.second == j || h.second + 1 == j); })) {
          w.fill({x, y, 0}, {x + t - 1, y + t + stub - 1, Z - 1});  // an opening: stubs either side
          w.fill({x, y + c - stub, 0}, {x + t - 1, y + c - 1, Z - 1});
        }
      }
      if (i < n) {  // the wall along x: the outer wall, or north[i][j - 1]
        const bool outer = j == 0 || j == n;
        const bool stands = outer || north[i][j - 1];
        if (outer) w.fill({x, y, 0}, {x + c + t - 1, y + t - 1, Z - 1});
        else if (stands) w.fill({x, y, 0}, {x + c - 1, y + t - 1, Z - 1});
        else if (!std::any_of(halls.begin(), halls.end(), [&](const auto& h) { return h.second + 1 == j && (h.first == i || h.first + 1 == i); })) {
          w.fill({x, y, 0}, {x + t + stub - 1, y + t - 1, Z - 1});
          w.fill({x + c - stub, y, 0}, {x + c - 1, y + t - 1, Z - 1});
        }
      }
    }
  // Crates, 1 x 1 x 1 m, in one cell in four (not the start's), against a random corner.
  for (std::int32_t i = 0; i < n; ++i)
    for (std::int32_t j = 0; j < n; ++j) {
      if ((i == 0 && j == 0) || pick(0, 3) != 0) continue;
      const std::int32_t cx = i * c + t + (pick(0, 1) ? vox(0.3) : c - t - vox(1.3)),
                         cy = j * c + t + (pick(0, 1) ? vox(0.3) : c - t - vox(1.3));
      w.fill({cx, cy, 1}, {cx + vox(1.0) - 1, cy + vox(1.0) - 1, vox(1.0)});
    }
  w.start = {c / 2, c / 2, vox(1.0)};
  return w;
}

}  // namespace excov::sim
