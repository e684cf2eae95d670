#include "world_view.hpp"

#include "report_file.hpp"

#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fstream>
#include <stdexcept>

namespace excov::sim {

void write_top_view_png(const WorldGrid& w, const std::string& path, int ppv) {
  const int W = w.size_x(), H = w.size_y();
  // A layer that is almost entirely occupied is a floor or ceiling slab.
  std::vector<char> slab(static_cast<std::size_t>(w.size_z()), 0);
  for (int z = 0; z < w.size_z(); ++z) {
    std::size_t n = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) n += w.occupied({w.min().x + x, w.min().y + y, w.min().z + z});
    slab[static_cast<std::size_t>(z)] = n > static_cast<std::size_t>(W) * H * 9 / 10;
  }
  int layers = 0;
  for (char c : slab) layers += !c;
  cv::Mat img(H * ppv, W * ppv, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      int n = 0;
      for (int z = 0; z < w.size_z(); ++z)
        n += !slab[static_cast<std::size_t>(z)] && w.occupied({w.min().x + x, w.min().y + y, w.min().z + z});
      if (!n) continue;
      const int g = 200 - 180 * n / std::max(1, layers);
      // Image rows go down, world y goes up: flip so the picture is a map.
      cv::rectangle(img, cv::Rect(x * ppv, (H - 1 - y) * ppv, ppv, ppv), cv::Scalar(g, g, g), cv::FILLED);
    }
  const int sx = w.start.x - w.min().x, sy = w.start.y - w.min().y;
  cv::circle(img, cv::Point(sx * ppv + ppv / 2, (H - 1 - sy) * ppv + ppv / 2), 3 * ppv, cv::Scalar(0, 0, 230), cv::FILLED);
  tools::write_png(path, img);
}

void write_ply(const WorldGrid& w, const std::string& path) {
  std::ostringstream f;
  f << "ply\nformat ascii 1.0\ncomment excov world " << w.name << ", occupied voxel centres\nelement vertex "
    << w.occupied_count() << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  const double s = w.voxel_size();
  for (int z = w.min().z; z <= w.max().z; ++z)
    for (int y = w.min().y; y <= w.max().y; ++y)
      for (int x = w.min().x; x <= w.max().x; ++x)
        if (w.occupied({x, y, z})) f << (x + 0.5) * s << " " << (y + 0.5) * s << " " << (z + 0.5) * s << "\n";
  tools::write_file(path, f.str());
}

}  // namespace excov::sim
