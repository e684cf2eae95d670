#include "camera_model.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <string>

namespace excov::gen {

namespace {
cv::Mat camera_matrix(const CameraConfig& c) {
  return (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
}
}  // namespace

CameraModel::CameraModel(const CameraConfig& c) : cfg_(c), width_(c.width), height_(c.height) {
  std::vector<Eigen::Vector2d> px;
  px.reserve(static_cast<std::size_t>(width_) * height_);
  for (int v = 0; v < height_; ++v)
    for (int u = 0; u < width_; ++u) px.emplace_back(u, v);
  rays_ = undistort(px);
  dirs_.reserve(px.size());
  for (std::size_t i = 0; i < px.size(); ++i)
    dirs_.push_back(c.distortion.empty()
                        ? Eigen::Vector3d(c.fy * (px[i].x() - c.cx), c.fx * (px[i].y() - c.cy), c.fx * c.fy)
                        : Eigen::Vector3d(rays_[i].x(), rays_[i].y(), 1.0));
  const double w = width_ - 0.5, h = height_ - 0.5;
  const auto cr = undistort({{-0.5, -0.5}, {w, -0.5}, {w, h}, {-0.5, h}});
  for (int i = 0; i < 4; ++i) corners_[i] = cr[i];
  // A distortion model can fold the image back on itself; a pinhole image
  // always spans less than 180 degrees, a folded one does not.
  const bool ok = std::isfinite(cr[0].x()) && std::isfinite(cr[2].x()) && cr[0].x() < cr[1].x() &&
                  cr[3].x() < cr[2].x() && cr[0].y() < cr[3].y() && cr[1].y() < cr[2].y();
  if (!ok)
    throw ConfigError("camera: field 'camera.distortion': expected a model whose image spans a field of view under "
                      "180 degrees, got corners that undistort to a folded or unbounded image");
}

std::vector<Eigen::Vector2d> CameraModel::undistort(const std::vector<Eigen::Vector2d>& pixels) const {
  std::vector<Eigen::Vector2d> out(pixels.size());
  if (cfg_.distortion.empty()) {
    // Exact pinhole inverse; no iterative solver in the way of determinism.
    for (std::size_t i = 0; i < pixels.size(); ++i)
      out[i] = {(pixels[i].x() - cfg_.cx) / cfg_.fx, (pixels[i].y() - cfg_.cy) / cfg_.fy};
    return out;
  }
  std::vector<cv::Point2d> src(pixels.size()), dst;
  for (std::size_t i = 0; i < pixels.size(); ++i) src[i] = {pixels[i].x(), pixels[i].y()};
  cv::undistortPoints(src, dst, camera_matrix(cfg_), cfg_.distortion, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  for (std::size_t i = 0; i < pixels.size(); ++i) out[i] = {dst[i].x, dst[i].y};
  return out;
}

std::vector<Eigen::Vector2d> CameraModel::project(const std::vector<Eigen::Vector3d>& pts) const {
  std::vector<Eigen::Vector2d> out(pts.size());
  if (cfg_.distortion.empty()) {
    for (std::size_t i = 0; i < pts.size(); ++i)
      out[i] = {cfg_.fx * pts[i].x() / pts[i].z() + cfg_.cx, cfg_.fy * pts[i].y() / pts[i].z() + cfg_.cy};
    return out;
  }
  std::vector<cv::Point3d> src(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) src[i] = {pts[i].x(), pts[i].y(), pts[i].z()};
  std::vector<cv::Point2d> dst;
  cv::projectPoints(src, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera_matrix(cfg_), cfg_.distortion, dst);
  for (std::size_t i = 0; i < pts.size(); ++i) out[i] = {dst[i].x, dst[i].y};
  return out;
}

double CameraModel::hfov_deg() const {
  return (std::atan(-corners_[0].x()) + std::atan(corners_[1].x())) * 180.0 / M_PI;
}
double CameraModel::vfov_deg() const {
  return (std::atan(-corners_[0].y()) + std::atan(corners_[3].y())) * 180.0 / M_PI;
}

}  // namespace excov::gen
