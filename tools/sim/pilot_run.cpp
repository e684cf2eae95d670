#include "pilot_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>

#include <sys/resource.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "beam_integrator.hpp"
#include "camera_model.hpp"
#include "coverage_metric.hpp"
#include "depth_camera.hpp"
#include "excov/planner/flown_space.hpp"
#include "json_string.hpp"
#include "report_file.hpp"
#include "provenance.hpp"
#include "truth_lattice.hpp"

namespace excov::sim {

namespace {
double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Depth in metres as grey (near dark, far light; no return white, too close black).
void write_depth_png(const DepthImage& img, double far, const std::string& path) {
  cv::Mat m(img.height, img.width, CV_8UC1);
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u) {
      const float z = img.at(u, v);
      m.at<std::uint8_t>(v, u) = z == kTooClose ? 0 : std::isinf(z) ? 255 : static_cast<std::uint8_t>(std::min(254.0, 20 + 220 * z / far));
    }
  tools::write_png(path, m);
}

// The map at one height: unknown grey, free white, occupied black; the MAV red.
void write_map_slice_png(const VoxelMap& map, const WorldGrid& w, VoxelKey mav, const std::string& path) {
  const int ppv = 3, W = w.size_x(), H = w.size_y();
  cv::Mat img(H * ppv, W * ppv, CV_8UC3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const Label l = map.label({w.min().x + x, w.min().y + y, mav.z});
      const cv::Scalar c = l == Label::kOccupied ? cv::Scalar(0, 0, 0) : l == Label::kFree ? cv::Scalar(255, 255, 255) : cv::Scalar(150, 150, 150);
      cv::rectangle(img, cv::Rect(x * ppv, (H - 1 - y) * ppv, ppv, ppv), c, cv::FILLED);
    }
  cv::circle(img, cv::Point((mav.x - w.min().x) * ppv + 1, (H - 1 - (mav.y - w.min().y)) * ppv + 1), 2 * ppv, cv::Scalar(0, 0, 230),
             cv::FILLED);
  tools::write_png(path, img);
}

void draw_picture(const WorldGrid& w, const CoverageMetric& m, const ObservableBound* bound, const std::vector<RunStep>& steps,
                  const std::string& path) {
  const int ppv = 3, W = w.size_x(), H = w.size_y();
  cv::Mat img(H * ppv, W * ppv, CV_8UC3, cv::Scalar(255, 255, 255));
  // Per column: exposed wall faces observed (green) or not (red), like Fig. 7;
  // with the bound, only the observable ones count, and a column with none
  // (no lattice state can see it) is grey.
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      int exposed = 0, seen = 0, any = 0;
      for (int z = w.min().z; z <= w.max().z; ++z)
        for (int d = 0; d < 4; ++d) {
          const Face f{{w.min().x + x, w.min().y + y, z}, d};
          if (!m.exposed(f)) continue;
          ++any;
          if (bound && !bound->observable(f)) continue;
          ++exposed;
          seen += m.observed(f);
        }
      if (!any) continue;
      if (!exposed) {
        cv::rectangle(img, cv::Rect(x * ppv, (H - 1 - y) * ppv, ppv, ppv), cv::Scalar(170, 170, 170), cv::FILLED);
        continue;
      }
      const double r = static_cast<double>(seen) / exposed;
      const cv::Scalar col(40, static_cast<int>(60 + 160 * r), static_cast<int>(220 * (1 - r)));
      cv::rectangle(img, cv::Rect(x * ppv, (H - 1 - y) * ppv, ppv, ppv), col, cv::FILLED);
    }
  for (std::size_t i = 1; i < steps.size(); ++i) {
    auto px = [&](const VoxelKey& k) {
      return cv::Point((k.x - w.min().x) * ppv + ppv / 2, (H - 1 - (k.y - w.min().y)) * ppv + ppv / 2);
    };
    cv::line(img, px(steps[i - 1].position), px(steps[i].position), cv::Scalar(200, 80, 0), 1, cv::LINE_AA);
  }
  tools::write_png(path, img);
}
}  // namespace

std::size_t auto_step_limit(const TruthLattice& lattice) {
  const Lattice& lat = lattice.lattice();
  const auto m = static_cast<std::int32_t>(std::max<std::uint32_t>(1, lat.tables().metadata().lattice_spacing_voxels));
  bool climbs = false;
  for (const auto& p : lat.tables().view().primitives()) climbs |= p.dz != 0;
  const VoxelKey s = lattice.truth().start;
  const KeyBox v = lattice.volume();
  // Positions s + m k inside [lo, hi] along one axis.
  auto along = [m](std::int32_t start, std::int32_t lo, std::int32_t hi) -> std::size_t {
    if (lo > hi) return 0;
    const auto floor_div = [](std::int64_t a, std::int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); };
    const std::int64_t first = -floor_div(start - std::int64_t{lo}, m), last = floor_div(std::int64_t{hi} - start, m);
    return last >= first ? static_cast<std::size_t>(last - first + 1) : 0;
  };
  const std::size_t nz = climbs ? along(s.z, v.min.z, v.max.z) : 1;
  return std::max<std::size_t>(1, kAutoStepsPerPosition * along(s.x, v.min.x, v.max.x) * along(s.y, v.min.y, v.max.y) * nz);
}

RunReport run_random_walk(const TruthLattice& lattice, const gen::Config& config, const RunOptions& o,
                          const std::string& picture_path) {
  RandomWalkPilot pilot(lattice, o.seed);
  return run_pilot(lattice, config, o, pilot, picture_path);
}

RunReport run_pilot(const TruthLattice& lattice, const gen::Config& config, const RunOptions& o, Pilot& pilot,
                    const std::string& picture_path) {
  const auto t_run = std::chrono::steady_clock::now();
  const WorldGrid& truth = lattice.truth();
  DepthNoise noise;
  noise.enabled = o.noise;
  noise.seed = o.seed;
  const DepthCamera camera(config, noise, o.depth_step);
  const Clearance clearance(truth);
  BeamIntegrator integ(camera.model(), beam_model(config, noise));
  VoxelMap map(truth.voxel_size_um(), map_limits(config));
  CoverageMetric metric(truth, config);
  ObservableBound bound;
  if (o.bound) bound = observable_bound(lattice, config, metric, o.threads, o.bound_cache, o.bound_progress);

  RunReport rep;
  rep.world = truth.name;
  rep.world_fingerprint = truth.fingerprint();
  rep.pilot = pilot.name();
  rep.seed = o.seed;
  rep.depth_step = o.depth_step;
  rep.config_signature = gen::config_signature(config);
  rep.step_limit_auto = o.steps == 0;
  rep.step_limit = rep.step_limit_auto ? auto_step_limit(lattice) : o.steps;
  rep.stop_reason = rep.step_limit_auto ? "step limit: " + std::to_string(rep.step_limit) + " moves (the safety limit, " +
                                              std::to_string(kAutoStepsPerPosition) +
                                              " per lattice position of the flight volume); --steps N raises it"
                                        : "step limit: " + std::to_string(rep.step_limit) + " moves (--steps)";
  VoxelKey pos = truth.start;
  int yaw = 0;
  double path = 0;
  std::uint64_t flight_ms = 0;  // integer, as the lattice's costs: no rounding drift over a long run
  // What the body swept to get here (at the start: the body standing there).
  std::span<const format::VoxelOffset> swept = lattice.lattice().body();
  VoxelKey swept_from = pos;
  for (std::size_t step = 0; step <= rep.step_limit; ++step) {
    const CameraPose pose = lattice_camera_pose(config, pos, static_cast<std::size_t>(yaw));
    auto t0 = std::chrono::steady_clock::now();
    const DepthImage img = camera.render(clearance, pose, o.threads, static_cast<std::uint32_t>(step));
    const double t_render = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    integ.integrate(map, img, pose, o.threads);
    carve_flown(map, swept, swept_from);
    const double t_int = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    metric.observe(pose);
    const double t_met = ms_since(t0);
    const double flight = static_cast<double>(flight_ms) / 1000;
    rep.steps.push_back({pos, yaw, path, flight, metric.observed_count(), t_render, t_int, t_met});
    if (o.progress) o.progress({rep.steps.size(), pilot.replans(), path, flight, metric.observed_percent()});
    if (o.snapshot_every && step % o.snapshot_every == 0) {
      char name[32];
      std::snprintf(name, sizeof name, "%05zu", step);
      write_depth_png(img, config.camera.depth_far, o.snapshot_dir + "/depth-" + name + ".png");
      write_map_slice_png(map, truth, pos, o.snapshot_dir + "/map-" + name + ".png");
    }
    if (step == rep.step_limit) break;
    const std::size_t replans_before = pilot.replans();
    const auto next = pilot.next(map, {pos, YawBin(static_cast<std::uint16_t>(yaw))});
    if (pilot.replans() > replans_before) rep.replan_steps.push_back(step);
    if (!next) {
      rep.stop_reason = pilot.stop_reason();
      break;
    }
    if (next->value() >= lattice.lattice().tables().view().primitives().size())
      throw std::logic_error("pilot " + pilot.name() + " chose primitive " + std::to_string(next->value()) + ", which does not exist");
    const auto& p = lattice.lattice().primitive(*next);
    if (p.start_yaw != yaw) throw std::logic_error("pilot " + pilot.name() + " chose a move that starts at another yaw");
    // Executing it: the truth check (a planner trusts its map; the truth decides).
    if (!lattice.swath_free(pos, *next)) ++rep.collisions;
    swept = lattice.lattice().swath(*next);
    swept_from = pos;
    pos = pos + VoxelKey{p.dx, p.dy, p.dz};
    yaw = p.end_yaw;
    path += p.length_um / 1e6;
    flight_ms += p.cost_ms;
  }
  rep.replans = pilot.replans();
  rep.timings = pilot.timings();
  rep.scratch_bytes = pilot.scratch_bytes();
  if (rusage ru{}; ::getrusage(RUSAGE_SELF, &ru) == 0) rep.peak_rss_bytes = static_cast<std::size_t>(ru.ru_maxrss) * 1024;  // KiB on Linux
  rep.gain_queries = pilot.gain_queries();
  rep.gain_lookups = pilot.gain_lookups();
  rep.gain_skipped = pilot.gain_skipped();
  rep.exposed_faces = metric.exposed_count();
  rep.observed_faces = metric.observed_count();
  rep.observed_percent = metric.observed_percent();
  rep.observed_face_keys = metric.observed_keys();
  rep.path_m = path;
  rep.flight_s = static_cast<double>(flight_ms) / 1000;
  if (o.bound) {
    rep.reachable_states = bound.states;
    rep.observable_faces = bound.faces.size();
    rep.observable_percent = bound.percent();
    rep.observed_outside_bound = metric.observed_count() - metric.observed_in(bound.faces);
  }
  // Exploration completeness: reachable free truth voxels the map knows as free.
  std::size_t known = 0;
  for (int z = truth.min().z; z <= truth.max().z; ++z)
    for (int y = truth.min().y; y <= truth.max().y; ++y)
      for (int x = truth.min().x; x <= truth.max().x; ++x)
        known += metric.reachable_free({x, y, z}) && map.label({x, y, z}) == Label::kFree;
  rep.known_free_percent = metric.reachable_free_count() ? 100.0 * static_cast<double>(known) / metric.reachable_free_count() : 0;
  if (!picture_path.empty()) draw_picture(truth, metric, o.bound ? &bound : nullptr, rep.steps, picture_path);
  rep.run_s = ms_since(t_run) / 1000;
  return rep;
}

namespace {
// Seconds that are whole milliseconds, printed as run.csv and steps.csv do.
std::string exact_ms(double s) {
  std::ostringstream o;
  o.precision(10);
  o << s;
  return o.str();
}
}  // namespace

std::string to_json(const RunReport& r) {
  std::ostringstream o;
  auto num = [](double v) {
    std::ostringstream t;
    t << v;
    return t.str();
  };
  double render = 0, integ = 0, met = 0;
  for (const auto& s : r.steps) render += s.render_ms, integ += s.integrate_ms, met += s.metric_ms;
  const double n = r.steps.empty() ? 1 : static_cast<double>(r.steps.size());
  char sig[32];
  std::snprintf(sig, sizeof sig, "%016llx", static_cast<unsigned long long>(r.config_signature));
  const bool bound = r.reachable_states != 0;  // else the bound was not computed: null, not 0
  auto or_null = [&](auto v) { return bound ? std::to_string(v) : std::string("null"); };
  char fp[32];
  std::snprintf(fp, sizeof fp, "%016llx", static_cast<unsigned long long>(r.world_fingerprint));
  o << "{\"world\":" << tools::json_str(r.world) << ",\"world_fingerprint\":\"" << fp << "\",\"pilot\":"
    << tools::json_str(r.pilot) << ",\"seed\":" << r.seed << ",\"depth_pixel_step\":" << r.depth_step << ",\"config_signature\":\"" << sig << "\",\"states\":"
    << r.steps.size() << ",\"exposed_faces\":" << r.exposed_faces << ",\"observed_faces\":" << r.observed_faces
    << ",\"observed_percent\":" << r.observed_percent << ",\"known_free_percent\":" << r.known_free_percent
    << ",\"reachable_states\":" << or_null(r.reachable_states) << ",\"observable_faces\":" << or_null(r.observable_faces)
    << ",\"observable_percent\":" << (bound ? num(r.observable_percent) : "null")
    << ",\"observed_of_observable_percent\":"
    << (bound && r.observable_faces ? num(100.0 * static_cast<double>(r.observed_faces - r.observed_outside_bound) /
                                          static_cast<double>(r.observable_faces))
                                    : "null")
    << ",\"observed_outside_bound\":" << or_null(r.observed_outside_bound) << ",\"path_m\":" << r.path_m
    << ",\"flight_s\":" << exact_ms(r.flight_s) << ",\"collisions\":" << r.collisions << ",\"stop_reason\":" << tools::json_str(r.stop_reason)
    << ",\"step_limit\":{\"moves\":" << r.step_limit << ",\"rule\":"
    << tools::json_str(r.step_limit_auto ? std::to_string(kAutoStepsPerPosition) + " per lattice position of the flight volume"
                                         : std::string("--steps"))
    << "}"
    << ",\"replans\":" << r.replans;
  // Planning time per replan: the whole, and its parts (median, p95, total).
  auto stats = [&](auto part) {
    std::vector<double> v;
    for (const auto& t : r.timings) v.push_back(part(t));
    if (v.empty()) return std::string("null");
    std::sort(v.begin(), v.end());
    auto at = [&](double q) { return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))]; };
    double total = 0;
    for (double x : v) total += x;
    return "{\"median\":" + num(at(0.5)) + ",\"p95\":" + num(at(0.95)) + ",\"total\":" + num(total) + "}";
  };
  o << ",\"plan_ms\":" << stats([](const ReplanTiming& t) { return t.total_ms; }) << ",\"plan_parts_ms\":{\"goal\":"
    << stats([](const ReplanTiming& t) { return t.goal_ms; }) << ",\"sampling\":" << stats([](const ReplanTiming& t) { return t.sampling_ms; })
    << ",\"weights\":" << stats([](const ReplanTiming& t) { return t.weights_ms; })
    << ",\"costs\":" << stats([](const ReplanTiming& t) { return t.costs_ms; })
    << ",\"solve\":" << stats([](const ReplanTiming& t) { return t.solve_ms; }) << "},\"solvers\":{";
  // Whose route each replan flew: "shortest", "heuristic", or the second solver's name.
  std::map<std::string, std::size_t> solvers;
  for (const auto& t : r.timings) ++solvers[t.solver];
  bool first = true;
  for (const auto& [name, n] : solvers) o << (first ? "" : ",") << tools::json_str(name) << ":" << n, first = false;
  o << "},\"scratch_bytes\":" << r.scratch_bytes << ",\"scratch_bytes_per_reachable_state\":"
    << (bound ? num(static_cast<double>(r.scratch_bytes) / static_cast<double>(r.reachable_states)) : "null")
    << ",\"peak_rss_bytes\":" << r.peak_rss_bytes << ",\"gain_queries\":" << r.gain_queries << ",\"gain_lookups\":" << r.gain_lookups
    << ",\"gain_skipped\":" << r.gain_skipped;
  o << ",\"ms_per_state\":{\"render\":" << render / n << ",\"integrate\":" << integ / n << ",\"metric\":" << met / n << "}}\n";
  return o.str();
}

std::string to_replans_csv(const RunReport& r) {
  std::ostringstream o;
  o << kReplansCsvHeader << "\n";
  for (std::size_t i = 0; i < r.timings.size(); ++i) {
    const auto& t = r.timings[i];
    o << i << "," << t.goal_ms << "," << t.sampling_ms << "," << t.weights_ms << "," << t.costs_ms << "," << t.solve_ms << ","
      << t.total_ms << "," << t.solver << "," << (i < r.replan_steps.size() ? std::to_string(r.replan_steps[i]) : "") << ","
      << t.finish_ms << "," << t.settled << "," << t.candidates << "," << t.gain_queries << "," << t.gain_lookups << ","
      << t.gain_skipped << "," << t.far_ms << "," << t.gain_floored << "," << t.tour_ms << "," << t.tour_goals << "\n";
  }
  return o.str();
}

std::string to_csv(const RunReport& r) {
  std::ostringstream o;
  o.precision(10);  // flight_s to the millisecond on long runs, as run.csv writes it
  o << kStepsCsvHeader << "\n";
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    const auto& s = r.steps[i];
    o << i << "," << s.position.x << "," << s.position.y << "," << s.position.z << "," << s.yaw << "," << s.path_m << ","
      << s.flight_s << "," << s.faces_observed << "," << s.render_ms << "," << s.integrate_ms << "," << s.metric_ms << "\n";
  }
  return o.str();
}

}  // namespace excov::sim
