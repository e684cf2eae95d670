#include "mesh_voxelizer.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <cmath>

namespace excov::sim {

std::vector<VoxelKey> voxelize_triangles(const std::vector<Triangle>& tris, double s) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  std::vector<VoxelKey> out;
  for (const auto& t : tris) {
    const K::Triangle_3 tri(K::Point_3(t[0][0], t[0][1], t[0][2]), K::Point_3(t[1][0], t[1][1], t[1][2]),
                            K::Point_3(t[2][0], t[2][1], t[2][2]));
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      const double mn = std::min({t[0][a], t[1][a], t[2][a]}), mx = std::max({t[0][a], t[1][a], t[2][a]});
      // A cube touching the box only at its boundary still counts: one voxel of slack.
      lo[a] = static_cast<int>(std::floor(mn / s)) - 1;
      hi[a] = static_cast<int>(std::floor(mx / s)) + 1;
    }
    const bool degenerate = tri.is_degenerate();
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) {
          const K::Iso_cuboid_3 cube(K::Point_3(x * s, y * s, z * s), K::Point_3((x + 1) * s, (y + 1) * s, (z + 1) * s));
          bool hit;
          if (degenerate) {
            // A sliver triangle: its longest edge (or its point) is what there is.
            hit = false;
            for (int i = 0; i < 3 && !hit; ++i) {
              const K::Point_3 &a = tri[i], &b = tri[(i + 1) % 3];
              hit = a == b ? !cube.has_on_unbounded_side(a) : CGAL::do_intersect(K::Segment_3(a, b), cube);
            }
          } else {
            hit = CGAL::do_intersect(tri, cube);
          }
          if (hit) out.push_back({x, y, z});
        }
  }
  return out;
}

}  // namespace excov::sim
