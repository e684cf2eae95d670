#include "line_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace excov::sim {

namespace {
// A round tick step (1, 2 or 5 times a power of ten) giving about `n` ticks.
double tick_step(double span, int n) {
  const double raw = span / n, p = std::pow(10.0, std::floor(std::log10(raw))), f = raw / p;
  return p * (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10);
}
std::string label_of(double v) {
  char b[32];
  if (std::fabs(v) >= 1e4 || (std::fabs(v) < 1e-2 && v != 0)) std::snprintf(b, sizeof b, "%.0e", v);
  else std::snprintf(b, sizeof b, "%g", v);
  return b;
}
}  // namespace

cv::Scalar plot_colour(std::size_t i) {
  static const cv::Scalar c[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214}, {189, 103, 148}, {75, 86, 140}};
  return c[i % 6];
}

cv::Mat line_plot(const PlotAxes& ax, const std::vector<PlotSeries>& series) {
  cv::Mat img(ax.height, ax.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 80, right = 30, top = 56, bottom = 60;
  const cv::Rect plot(left, top, ax.width - left - right, ax.height - top - bottom);
  auto fy = [&](double y) { return ax.log_y ? std::log10(y) : y; };
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series)
    for (auto [x, y] : s.xy) {
      if (ax.log_y && y <= 0) continue;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, fy(y)), y1 = std::max(y1, fy(y));
    }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= y0) y1 = y0 + 1;
  if (!ax.log_y) y0 = std::min(y0, 0.0);
  else y0 = std::floor(y0), y1 = std::ceil(y1);
  auto px = [&](double x, double y) {
    return cv::Point(plot.x + static_cast<int>(std::lround((x - x0) / (x1 - x0) * plot.width)),
                     plot.y + plot.height - static_cast<int>(std::lround((fy(y) - y0) / (y1 - y0) * plot.height)));
  };
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar grid(225, 225, 225), ink(40, 40, 40);
  const double xs = tick_step(x1 - x0, 8);
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9 * xs; x += xs) {
    const int u = px(x, ax.log_y ? std::pow(10, y0) : y0).x;
    cv::line(img, {u, plot.y}, {u, plot.y + plot.height}, grid, 1);
    cv::putText(img, label_of(x), {u - 12, plot.y + plot.height + 20}, font, 0.45, ink, 1, cv::LINE_AA);
  }
  if (ax.log_y) {
    for (double e = y0; e <= y1 + 1e-9; e += 1) {
      const int v = px(x0, std::pow(10, e)).y;
      cv::line(img, {plot.x, v}, {plot.x + plot.width, v}, grid, 1);
      cv::putText(img, label_of(std::pow(10, e)), {8, v + 5}, font, 0.45, ink, 1, cv::LINE_AA);
    }
  } else {
    const double ys = tick_step(y1 - y0, 6);
    for (double y = std::ceil(y0 / ys) * ys; y <= y1 + 1e-9 * ys; y += ys) {
      const int v = px(x0, y).y;
      cv::line(img, {plot.x, v}, {plot.x + plot.width, v}, grid, 1);
      cv::putText(img, label_of(y), {8, v + 5}, font, 0.45, ink, 1, cv::LINE_AA);
    }
  }
  cv::rectangle(img, plot, ink, 1);
  for (const auto& s : series) {
    std::vector<cv::Point> pts;
    for (auto [x, y] : s.xy)
      if (!ax.log_y || y > 0) pts.push_back(px(x, y));
    if (pts.size() == 1) cv::circle(img, pts[0], 2, s.colour, cv::FILLED, cv::LINE_AA);
    if (pts.size() > 1) cv::polylines(img, pts, false, s.colour, 1, cv::LINE_AA);
  }
  cv::putText(img, ax.title, {left, 26}, font, 0.6, ink, 1, cv::LINE_AA);
  cv::putText(img, ax.x_label, {plot.x + plot.width / 2 - 60, ax.height - 18}, font, 0.5, ink, 1, cv::LINE_AA);
  cv::putText(img, ax.y_label, {8, top - 8}, font, 0.45, ink, 1, cv::LINE_AA);
  std::vector<std::pair<std::string, cv::Scalar>> legend;
  for (const auto& s : series)
    if (std::none_of(legend.begin(), legend.end(), [&](const auto& l) { return l.first == s.label; })) legend.emplace_back(s.label, s.colour);
  int ly = plot.y + 18;
  for (const auto& [label, colour] : legend) {
    cv::line(img, {plot.x + plot.width - 150, ly - 5}, {plot.x + plot.width - 125, ly - 5}, colour, 3, cv::LINE_AA);
    cv::putText(img, label, {plot.x + plot.width - 118, ly}, font, 0.5, ink, 1, cv::LINE_AA);
    ly += 20;
  }
  return img;
}

}  // namespace excov::sim
