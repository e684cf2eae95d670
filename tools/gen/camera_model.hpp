// The camera model excov-gen rasterises with: OpenCV's pinhole + distortion
// model. Pixel (u, v) is sampled at its centre, i.e. image coordinates (u, v)
// in OpenCV's convention where pixel (0, 0) spans [-0.5, 0.5)^2.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "config.hpp"

namespace excov::gen {

class CameraModel {
 public:
  // Throws ConfigError when the (distorted) image does not map to a field of
  // view under 180 degrees.
  explicit CameraModel(const CameraConfig& c);

  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  [[nodiscard]] const CameraConfig& config() const { return cfg_; }

  // Normalised camera coordinates (x/z, y/z) of the ray through each pixel
  // centre, row-major (index v * width + u). Undistorted when the config has
  // distortion coefficients.
  [[nodiscard]] const std::vector<Eigen::Vector2d>& pixel_rays() const { return rays_; }

  // Direction (camera frame) of the ray through each pixel centre, row-major.
  // For a pinhole camera (fy (u - cx), fx (v - cy), fx fy): no division, so
  // with the usual half-integer principal points every component is exact
  // and the exact predicates downstream see the true ray. With distortion,
  // (x, y, 1) of the undistorted normalised coordinates.
  [[nodiscard]] const std::vector<Eigen::Vector3d>& pixel_directions() const { return dirs_; }

  // Normalised rays through the four outer image corners (-0.5,-0.5),
  // (w-0.5,-0.5), (w-0.5,h-0.5), (-0.5,h-0.5): the frustum's side edges.
  [[nodiscard]] const std::array<Eigen::Vector2d, 4>& corner_rays() const { return corners_; }

  // Image coordinates of camera-frame points (z > 0), distortion included.
  [[nodiscard]] std::vector<Eigen::Vector2d> project(const std::vector<Eigen::Vector3d>& points_cam) const;

  // Horizontal and vertical field of view through the principal point, degrees.
  [[nodiscard]] double hfov_deg() const;
  [[nodiscard]] double vfov_deg() const;

 private:
  std::vector<Eigen::Vector2d> undistort(const std::vector<Eigen::Vector2d>& pixels) const;

  CameraConfig cfg_;
  int width_, height_;
  std::vector<Eigen::Vector2d> rays_;
  std::vector<Eigen::Vector3d> dirs_;
  std::array<Eigen::Vector2d, 4> corners_;
};

}  // namespace excov::gen
