#include "footprint_image.hpp"

#include "report_file.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace excov::dump {

void write_footprint_png(const format::TableView& t, unsigned yaw, const std::string& path, const Scene& scene) {
  const auto& m = t.metadata();
  const auto& yr = t.yaws()[yaw];
  const auto& f = t.frustums()[yr.frustum];
  // The stored frustum is in its canonical yaw's frame: put the scene there.
  const double a = (yr.angle_udeg / 1e6 - 90.0 * yr.quarter_turns) * M_PI / 180.0;
  const double s = m.voxel_size_um / 1e6;
  const int floor_k = -static_cast<int>(std::lround(scene.floor_drop_m / s));
  auto occupied = [&](const format::VoxelRecord& r) {
    if (scene.all_occupied) return true;
    if (r.dz == floor_k) return true;
    const double ahead = ((r.dx + 0.5) * std::cos(a) + (r.dy + 0.5) * std::sin(a) - 0.5) * s;  // from the MAV centre
    return ahead >= scene.wall_m && ahead < scene.wall_m + s;
  };
  cv::Mat img(m.image_height, m.image_width, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<char> taken(static_cast<std::size_t>(m.image_width) * m.image_height, 0);
  for (std::size_t v = 0; v < f.voxels.records.size(); ++v) {
    if (!occupied(f.voxels.records[v])) continue;
    // A golden-ratio hue walk gives neighbouring voxels distinct colours.
    const unsigned hue = static_cast<unsigned>((v * 0.618033988749895 - static_cast<std::size_t>(v * 0.618033988749895)) * 150) + 15;
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue, 200, 230)), bgr;
    cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
    const cv::Vec3b good = bgr.at<cv::Vec3b>(0, 0);
    const std::uint32_t fb = f.face_begin(v);
    for (std::uint32_t k = fb; k < f.voxels.records[v].face_end; ++k) {
      const bool is_good = f.faces.records[k].flags & format::kFaceGood;
      for (const auto& s : f.spans_of_face(k))
        for (unsigned x = s.x_begin; x < s.x_end; ++x) {
          char& tk = taken[static_cast<std::size_t>(s.row) * m.image_width + x];
          if (tk) continue;
          tk = 1;
          img.at<cv::Vec3b>(s.row, static_cast<int>(x)) = is_good ? good : cv::Vec3b(40, 40, 220);
        }
    }
  }
  tools::write_png(path, img);
}

}  // namespace excov::dump
