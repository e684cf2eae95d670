// Exact occlusion sets of a frustum: v occludes u when the segment from the
// camera centre to u's centre meets v's closed cube. Decided with CGAL's exact
// predicates on the double coordinates (the camera centre is the only inexact
// input; voxel corners and centres are exact in double).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "view_frustum.hpp"

namespace excov::gen {

// Element u - begin of the result: the sorted indices of every frustum voxel
// v != u (in V_psi or an occluder) that occludes voxel u, for u in [begin,
// end); empty for occluders u (nothing counts them). Thread-safe: ranges can
// be computed in parallel.
std::vector<std::vector<std::uint32_t>> occluder_sets(const std::vector<FrustumVoxel>& voxels,
                                                      const Eigen::Vector3d& camera, std::size_t begin,
                                                      std::size_t end);

}  // namespace excov::gen
