// A line plot as a picture (OpenCV only: the simulator draws its own
// figures, no plotting stack): axes with round ticks, one polyline per
// series, a legend with one entry per distinct label.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <utility>
#include <vector>

namespace excov::sim {

struct PlotSeries {
  std::string label;  // series with the same label share one legend entry
  cv::Scalar colour;  // BGR
  std::vector<std::pair<double, double>> xy;
};

struct PlotAxes {
  std::string title, x_label, y_label;
  bool log_y = false;  // y values <= 0 are left out on a log axis
  int width = 900, height = 560;
};

cv::Mat line_plot(const PlotAxes& axes, const std::vector<PlotSeries>& series);

// A distinct colour per index (BGR), for planners.
cv::Scalar plot_colour(std::size_t i);

}  // namespace excov::sim
