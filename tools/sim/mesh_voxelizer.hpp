// Exact voxelisation of triangle meshes: a voxel is occupied when its closed
// cube meets a triangle, decided with CGAL's exact predicates on the
// (double) vertex coordinates. Used by the mesh loaders (STL, OBJ, PLY).
#pragma once

#include <array>
#include <vector>

#include "excov/runtime/voxel_key.hpp"

namespace excov::sim {

using Vec3 = std::array<double, 3>;
using Triangle = std::array<Vec3, 3>;

// Keys (unsorted, possibly repeated) of every voxel of edge `voxel_size`
// whose closed cube meets one of the triangles.
std::vector<VoxelKey> voxelize_triangles(const std::vector<Triangle>& triangles, double voxel_size);

}  // namespace excov::sim
