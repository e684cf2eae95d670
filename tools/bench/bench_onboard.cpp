// OnboardExplorer as a flight computer runs it, on one core: each frame's
// integration (add_frame) and plan (plan), CPU time of the calling thread,
// on the simulator's images of a procedural world (rendered outside the
// timed part), the MAV flying each setpoint exactly. Prints one JSON
// object: per-frame means, 95th percentiles and maxima, and the replans'.
//   ./build/tools/bench_onboard --table out/reference.excov [--world office] [--planner coverage]
#include <CLI/CLI.hpp>

#include <time.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "beam_integrator.hpp"
#include "clearance.hpp"
#include "config.hpp"
#include "depth_camera.hpp"
#include "excov/planner/onboard_explorer.hpp"
#include "procedural_worlds.hpp"
#include "tool_errors.hpp"
#include "truth_lattice.hpp"

namespace {

double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

struct Stats {
  double mean = 0, p95 = 0, max = 0;
  std::size_t n = 0;
};
Stats stats(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  for (const double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  s.p95 = v[std::min(v.size() - 1, static_cast<std::size_t>(0.95 * static_cast<double>(v.size())))];
  s.max = v.back();
  return s;
}
std::string json(const char* name, const Stats& s) {
  char b[200];
  std::snprintf(b, sizeof b, "\"%s\":{\"n\":%zu,\"mean\":%.3f,\"p95\":%.3f,\"max\":%.3f}", name, s.n, s.mean, s.p95, s.max);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"OnboardExplorer's CPU time per frame (integration and planning) on one core, on the simulator's images"};
  std::string table = "out/reference.excov", config_path = std::string(EXCOV_SOURCE_DIR) + "/data/configs/reference.yaml";
  std::string world = "office", planner = "coverage";
  int depth_step = 1;
  std::size_t steps = 0;
  app.add_option("--table", table, "the config's table file")->capture_default_str();
  app.add_option("--config", config_path, "the config the table was made from")->capture_default_str();
  app.add_option("--world", world, "a procedural world: " + excov::sim::procedural_world_names())->capture_default_str();
  app.add_option("--planner", planner, "a planner of the registry")->capture_default_str();
  app.add_option("--depth-step", depth_step, "measure every K-th pixel row and column (1: the whole 640x480 image)")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  app.add_option("--steps", steps, "most frames; 0: until the planner stops")->capture_default_str();
  app.footer("Exit codes: 0 ok, 2 usage, 3 I/O error (a file missing or unreadable), 4 invalid input (config or table).");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : excov::tools::kExitUsage;
  }
  try {
    excov::tools::check_input_file(config_path, "config");
    excov::tools::check_input_file(table, "table");
    const auto config = excov::gen::load_config(config_path);
    auto tables = excov::Tables::open(table);
    if (!tables) throw excov::tools::InputError(table + ": " + tables.error().message);
    const excov::Lattice lattice(tables.value());
    const excov::sim::WorldGrid w = excov::sim::make_procedural_world({world});
    const excov::sim::TruthLattice truth(w, lattice);
    excov::OnboardOptions o;
    o.planner = planner;
    o.settings.volume = truth.volume();
    o.camera = excov::sim::depth_intrinsics(config);
    o.beam = excov::sim::beam_model(config);
    o.limits = excov::sim::map_limits(config);
    auto made = excov::OnboardExplorer::create(tables.value(), o);
    if (!made) throw excov::tools::InputError(made.error().message);
    auto& ex = *made.value();
    const excov::sim::DepthCamera camera(config, {}, depth_step);
    const excov::sim::Clearance clearance(w);
    excov::LatticeState s{w.start, excov::YawBin(0)};
    std::vector<double> integrate_ms, plan_ms, frame_ms, replan_ms;
    std::size_t frame = 0;
    std::string status = "step limit";
    for (; steps == 0 || frame < steps; ++frame) {
      const auto pose = excov::sim::lattice_camera_pose(config, s.position, s.yaw.value());
      const auto img = camera.render(clearance, pose, 2, static_cast<std::uint32_t>(frame));
      const double t0 = thread_cpu_ms();
      const auto r = ex.add_frame(excov::sim::depth_frame(img), excov::sim::depth_pose(pose));
      const double t1 = thread_cpu_ms();
      if (!r) throw excov::tools::InputError(r.error().message);
      const excov::TimedState at = ex.setpoint_of(s);
      const auto plan = ex.plan({at.x, at.y, at.z, at.yaw});
      const double t2 = thread_cpu_ms();
      if (!plan) throw excov::tools::InputError(plan.error().message);
      integrate_ms.push_back(t1 - t0);
      plan_ms.push_back(t2 - t1);
      frame_ms.push_back(t2 - t0);
      if (plan->replanned) replan_ms.push_back(t2 - t1);
      if (plan->status == excov::OnboardStatus::kDone || !plan->setpoint) {
        status = ex.planner().stop().text;
        ++frame;
        break;
      }
      s = plan->setpoint->state;
      if (frame % 200 == 0) std::fprintf(stderr, "bench_onboard: %zu frames\n", frame);
    }
    std::printf("{\"world\":\"%s\",\"planner\":\"%s\",\"depth_step\":%d,\"frames\":%zu,%s,%s,%s,%s,\"stop\":\"%s\"}\n",
                world.c_str(), planner.c_str(), depth_step, frame, json("integrate_ms", stats(integrate_ms)).c_str(),
                json("plan_ms", stats(plan_ms)).c_str(), json("frame_ms", stats(frame_ms)).c_str(),
                json("replan_ms", stats(replan_ms)).c_str(), status.c_str());
    return 0;
  } catch (const excov::tools::IoError& e) {
    std::fprintf(stderr, "bench_onboard: %s\n", e.what());
    return excov::tools::kExitIo;
  } catch (const excov::tools::UsageError& e) {
    std::fprintf(stderr, "bench_onboard: %s\n", e.what());
    return excov::tools::kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_onboard: %s\n", e.what());
    return excov::tools::kExitInvalid;
  }
}
