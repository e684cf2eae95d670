// Image footprints of voxel faces, and the good/bad rule of a face.
//
// A face is a candidate when the camera centre is strictly on its outer side.
// Its footprint is the set of pixels whose centre's ray (undistorted through
// the camera model) meets the closed face square, decided with CGAL's exact
// orientation predicate; faces that share an edge therefore leave no cracks:
// a pixel exactly on the shared edge belongs to both (closed faces), never
// to neither. A face is good when the angle
// between its outward normal and the ray from its voxel's centre to the
// camera is under theta_max, it has at least p pixels, and its voxel's centre
// lies beyond the near plane (the camera measures it; DepthRange).
#pragma once

#include <cstdint>
#include <vector>

#include "camera_model.hpp"
#include "config.hpp"
#include "excov/format/records.hpp"
#include "view_frustum.hpp"

namespace excov::gen {

struct FaceFootprint {
  std::uint8_t dir = 0;  // format::FaceDir
  bool good = false;
  std::uint32_t pixels = 0;
  std::vector<format::SpanRecord> spans;  // sorted by row, then x
};

// Faces (candidate, with at least one pixel) of voxels[begin, end), element
// u - begin of the result; each voxel's faces in increasing dir order.
// Thread-safe: ranges can be computed in parallel.
std::vector<std::vector<FaceFootprint>> face_footprints(const std::vector<FrustumVoxel>& voxels, std::size_t begin,
                                                        std::size_t end, const CameraPose& pose,
                                                        const CameraModel& camera, const Config& config);

}  // namespace excov::gen
