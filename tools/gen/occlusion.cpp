#include "occlusion.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace excov::gen {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;

// Dense offset -> frustum index lookup over the frustum's bounding box.
class IndexGrid {
 public:
  explicit IndexGrid(const std::vector<FrustumVoxel>& v) {
    lo_ = {std::numeric_limits<int>::max(), std::numeric_limits<int>::max(), std::numeric_limits<int>::max()};
    std::array<int, 3> hi{std::numeric_limits<int>::min(), std::numeric_limits<int>::min(), std::numeric_limits<int>::min()};
    for (const auto& x : v)
      for (int a = 0; a < 3; ++a) {
        lo_[a] = std::min(lo_[a], x.offset[a]);
        hi[a] = std::max(hi[a], x.offset[a]);
      }
    for (int a = 0; a < 3; ++a) n_[a] = v.empty() ? 0 : hi[a] - lo_[a] + 1;
    cells_.assign(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2], -1);
    for (std::size_t i = 0; i < v.size(); ++i) cells_[cell(v[i].offset[0], v[i].offset[1], v[i].offset[2])] = static_cast<int>(i);
    stamp_.assign(cells_.size(), 0);
  }
  [[nodiscard]] int at(int i, int j, int k) const {
    if (i < lo_[0] || j < lo_[1] || k < lo_[2] || i >= lo_[0] + n_[0] || j >= lo_[1] + n_[1] || k >= lo_[2] + n_[2]) return -1;
    return cells_[cell(i, j, k)];
  }
  // Per-query de-duplication: true the first time a cell is seen for `tag`.
  bool first_visit(int i, int j, int k, std::uint32_t tag) {
    const std::size_t c = cell(i, j, k);
    if (stamp_[c] == tag) return false;
    stamp_[c] = tag;
    return true;
  }

 private:
  [[nodiscard]] std::size_t cell(int i, int j, int k) const {
    return (static_cast<std::size_t>(k - lo_[2]) * n_[1] + (j - lo_[1])) * n_[0] + (i - lo_[0]);
  }
  std::array<int, 3> lo_{}, n_{};
  std::vector<int> cells_;
  std::vector<std::uint32_t> stamp_;
};
}  // namespace

std::vector<std::vector<std::uint32_t>> occluder_sets(const std::vector<FrustumVoxel>& voxels, const Eigen::Vector3d& cam,
                                                      std::size_t begin, std::size_t end_index) {
  IndexGrid grid(voxels);
  const K::Point_3 c(cam.x(), cam.y(), cam.z());
  std::vector<std::vector<std::uint32_t>> out(end_index - begin);
  for (std::size_t u = begin; u < end_index; ++u) {
    if (voxels[u].occluder) continue;  // only V_psi voxels are counted, so only they need O(v) entries
    const auto& o = voxels[u].offset;
    const Eigen::Vector3d end(o[0] + 0.5, o[1] + 0.5, o[2] + 0.5);
    const K::Segment_3 seg(c, K::Point_3(end.x(), end.y(), end.z()));
    // Candidates: the 27-neighbourhoods of sample points at most 0.9 voxel
    // apart. Any point q of the segment is within 0.45 (max-norm) of a sample,
    // so every cube containing q is among the neighbours of that sample's voxel.
    const double len = (end - cam).norm();
    const int steps = static_cast<int>(std::ceil(len / 0.9));
    const auto tag = static_cast<std::uint32_t>(u + 1);
    auto& list = out[u - begin];
    for (int s = 0; s <= steps; ++s) {
      const Eigen::Vector3d p = cam + (end - cam) * (static_cast<double>(s) / steps);
      const int bi = static_cast<int>(std::floor(p.x())), bj = static_cast<int>(std::floor(p.y())),
                bk = static_cast<int>(std::floor(p.z()));
      for (int dk = -1; dk <= 1; ++dk)
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int i = bi + di, j = bj + dj, k = bk + dk;
            const int v = grid.at(i, j, k);
            if (v < 0 || static_cast<std::size_t>(v) == u || !grid.first_visit(i, j, k, tag)) continue;
            const K::Iso_cuboid_3 cube(K::Point_3(i, j, k), K::Point_3(i + 1, j + 1, k + 1));
            if (CGAL::do_intersect(seg, cube)) list.push_back(static_cast<std::uint32_t>(v));
          }
    }
    std::sort(list.begin(), list.end());
  }
  return out;
}

}  // namespace excov::gen
