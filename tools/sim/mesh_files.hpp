// Readers for mesh and point files made by others: STL (ascii and binary),
// OBJ (v / f, polygons fanned into triangles), PLY (ascii and
// binary_little_endian; vertex x y z as float or double, optional face list).
// Errors throw WorldError naming the file and the line or byte offset.
#pragma once

#include <string>
#include <vector>

#include "mesh_voxelizer.hpp"

namespace excov::sim {

struct MeshData {
  std::vector<Triangle> triangles;
  std::vector<Vec3> points;  // PLY without faces: a point cloud
};

MeshData read_stl(const std::string& path);
MeshData read_obj(const std::string& path);
MeshData read_ply(const std::string& path);

}  // namespace excov::sim
