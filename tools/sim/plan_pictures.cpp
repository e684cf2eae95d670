#include "plan_pictures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "report_file.hpp"

namespace excov::sim {

namespace {
constexpr int kPpv = 4;  // pixels per voxel

struct Canvas {
  KeyBox box;
  cv::Mat img;
  explicit Canvas(const KeyBox& b)
      : box(b), img((b.max.y - b.min.y + 1) * kPpv, (b.max.x - b.min.x + 1) * kPpv, CV_8UC3, cv::Scalar(255, 255, 255)) {}
  [[nodiscard]] cv::Point px(const VoxelKey& k) const {
    return {(k.x - box.min.x) * kPpv + kPpv / 2, (box.max.y - k.y) * kPpv + kPpv / 2};
  }
  void cell(int x, int y, const cv::Scalar& c) {
    cv::rectangle(img, cv::Rect((x - box.min.x) * kPpv, (box.max.y - y) * kPpv, kPpv, kPpv), c, cv::FILLED);
  }
  void text(const std::string& s, int row) {
    cv::putText(img, s, {6, 16 + 16 * row}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 3, cv::LINE_AA);
    cv::putText(img, s, {6, 16 + 16 * row}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  }
};

void draw_map(Canvas& c, const MapSlice& m) {
  for (int y = m.box.min.y; y <= m.box.max.y; ++y)
    for (int x = m.box.min.x; x <= m.box.max.x; ++x) {
      const Label l = m.at(x, y);
      c.cell(x, y, l == Label::kOccupied ? cv::Scalar(40, 40, 40) : l == Label::kFree ? cv::Scalar(255, 255, 255) : cv::Scalar(175, 175, 175));
    }
}

// The states a path passes, from `from`.
std::vector<VoxelKey> positions(const Lattice& lat, LatticeState from, const std::vector<PrimitiveId>& path) {
  std::vector<VoxelKey> out{from.position};
  for (const auto p : path) {
    from = lat.apply(from, p);
    out.push_back(from.position);
  }
  return out;
}

void polyline(Canvas& c, const std::vector<VoxelKey>& ks, const cv::Scalar& col, int width) {
  for (std::size_t i = 1; i < ks.size(); ++i) cv::line(c.img, c.px(ks[i - 1]), c.px(ks[i]), col, width, cv::LINE_AA);
}

// A heading tick from the state's position along its yaw.
void tick(Canvas& c, const Lattice& lat, LatticeState s, const cv::Scalar& col) {
  const double a = lat.tables().view().yaws()[s.yaw.value()].angle_udeg * 1e-6 * M_PI / 180;
  const cv::Point p = c.px(s.position);
  cv::line(c.img, p, p + cv::Point(static_cast<int>(std::lround(2.5 * kPpv * std::cos(a))), static_cast<int>(std::lround(-2.5 * kPpv * std::sin(a)))),
           col, 1, cv::LINE_AA);
}
}  // namespace

MapSlice MapSlice::of(const VoxelMap& map, const KeyBox& volume, int z) {
  MapSlice s;
  s.box = {{volume.min.x, volume.min.y, z}, {volume.max.x, volume.max.y, z}};
  for (int y = volume.min.y; y <= volume.max.y; ++y)
    for (int x = volume.min.x; x <= volume.max.x; ++x) s.labels.push_back(map.label({x, y, z}));
  return s;
}

void write_path_png(const WorldGrid& w, const std::vector<VoxelKey>& ks, double path_m, double flight_s, const std::string& path) {
  const int z = ks.empty() ? w.start.z : ks.front().z;
  Canvas c({w.min(), w.max()});
  for (int y = w.min().y; y <= w.max().y; ++y)
    for (int x = w.min().x; x <= w.max().x; ++x)
      if (w.occupied({x, y, z})) c.cell(x, y, cv::Scalar(40, 40, 40));
  polyline(c, ks, cv::Scalar(200, 90, 0), 2);
  if (!ks.empty()) {
    cv::circle(c.img, c.px(ks.front()), 2 * kPpv, cv::Scalar(0, 170, 0), cv::FILLED);
    cv::circle(c.img, c.px(ks.back()), 2 * kPpv, cv::Scalar(0, 0, 220), cv::FILLED);
  }
  char t[160];
  std::snprintf(t, sizeof t, "flown path at z = %.2f m: %zu states, %.1f m, %.0f s of flight (start green, end red)",
                (z + 0.5) * w.voxel_size(), ks.size(), path_m, flight_s);
  c.text(t, 0);
  tools::write_png(path, c.img);
}

void write_candidates_png(const MapSlice& m, const ReplanTrace& tr, const std::string& path) {
  Canvas c(m.box);
  draw_map(c, m);
  double best = 0;
  std::size_t bounded = 0;
  for (const auto& k : tr.candidates)
    if (k.bounded) ++bounded;
    else best = std::max(best, k.utility);
  // Ruled out by the bound first (grey), then by utility, lowest first, so
  // the best ones are drawn on top.
  auto order = tr.candidates;
  std::stable_sort(order.begin(), order.end(), [](const CandidateScore& a, const CandidateScore& b) {
    return a.bounded != b.bounded ? a.bounded : a.utility < b.utility;
  });
  for (const auto& k : order) {
    const double r = best > 0 ? k.utility / best : 0;  // blue (low U1) to red (high)
    const cv::Scalar colour = k.bounded ? cv::Scalar(150, 150, 150) : cv::Scalar(255 * (1 - r), 40, 255 * r);
    cv::circle(c.img, c.px(k.state.position), kPpv, colour, cv::FILLED, cv::LINE_AA);
  }
  cv::circle(c.img, c.px(tr.from.position), 2 * kPpv, cv::Scalar(0, 170, 0), cv::FILLED);
  if (tr.goal) cv::circle(c.img, c.px(tr.goal->position), 3 * kPpv, cv::Scalar(0, 0, 220), 2, cv::LINE_AA);
  char t[200];
  std::snprintf(t, sizeof t, "replan %zu: %zu candidate goals evaluated, colour = U1 = I exp(-lambda l) (blue low, red high); %zu grey: bound on I too low",
                tr.replan, tr.candidates.size() - bounded, bounded);
  c.text(t, 0);
  if (tr.goal) {
    const auto it = std::find_if(tr.candidates.begin(), tr.candidates.end(), [&](const CandidateScore& k) { return k.state == *tr.goal; });
    if (it != tr.candidates.end()) {
      std::snprintf(t, sizeof t, "goal (ring): I = %u voxels, l = %.1f s, U1 = %.1f; MAV green", it->gain, it->cost_ms / 1000.0, it->utility);
      c.text(t, 1);
    }
  } else {
    c.text("no goal: the exploration ends", 1);
  }
  tools::write_png(path, c.img);
}

void write_coverage_path_png(const MapSlice& m, const ReplanTrace& tr, const Lattice& lat, const std::string& path) {
  Canvas c(m.box);
  draw_map(c, m);
  const CoveragePlan& p = tr.coverage;
  for (std::size_t i = 0; i < p.samples.size(); ++i) tick(c, lat, p.samples[i], cv::Scalar(230, 120, 0));
  polyline(c, positions(lat, tr.from, tr.shortest), cv::Scalar(230, 80, 0), 2);
  polyline(c, positions(lat, tr.from, p.path), cv::Scalar(0, 0, 220), 2);
  for (const auto& w : p.waypoints) cv::circle(c.img, c.px(w.position), kPpv, cv::Scalar(0, 0, 220), cv::FILLED, cv::LINE_AA);
  cv::circle(c.img, c.px(tr.from.position), 2 * kPpv, cv::Scalar(0, 170, 0), cv::FILLED);
  if (tr.goal) cv::circle(c.img, c.px(tr.goal->position), 3 * kPpv, cv::Scalar(0, 0, 220), 2, cv::LINE_AA);
  char t[200];
  std::snprintf(t, sizeof t, "replan %zu: shortest path (blue) %.1f s, coverage path (red) %.1f s, budget %.1f s", tr.replan,
                p.shortest_ms / 1000.0, p.cost_ms / 1000.0, p.budget_ms / 1000.0);
  c.text(t, 0);
  std::snprintf(t, sizeof t, "%zu sampled states (ticks), %zu visited (dots), predicted %llu new faces; solver %s", p.samples.size(),
                p.waypoints.size(), static_cast<unsigned long long>(p.predicted), p.solver.c_str());
  c.text(t, 1);
  tools::write_png(path, c.img);
}

}  // namespace excov::sim
