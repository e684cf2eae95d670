#include "footprint_image.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <stdexcept>
#include <vector>

namespace excov::dump {

void write_footprint_png(const format::TableView& t, unsigned yaw, const std::string& path) {
  const auto& m = t.metadata();
  const auto& f = t.frustums()[t.yaws()[yaw].frustum];
  cv::Mat img(m.image_height, m.image_width, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<char> taken(static_cast<std::size_t>(m.image_width) * m.image_height, 0);
  for (std::size_t v = 0; v < f.voxels.records.size(); ++v) {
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
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path + ": cannot write PNG: " + e.what());
  }
  if (!ok) throw std::runtime_error(path + ": cannot write PNG");
}

}  // namespace excov::dump
