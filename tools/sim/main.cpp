// excov-sim: the simulator. `world` builds or loads a world and draws it;
// `run` flies a pilot (the scripted random walk by default) and `explore` a
// planner until it stops by itself, with the depth camera, the beam-model
// map and the independent coverage metric.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <unistd.h>
#include <iostream>

#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

#include "config.hpp"
#include "excov/runtime/tables.hpp"
#include "json_string.hpp"
#include "office_world.hpp"
#include "pilot.hpp"
#include "pilot_run.hpp"
#include "provenance.hpp"
#include "table_builder.hpp"
#include "truth_lattice.hpp"
#include "world_loader.hpp"
#include "world_view.hpp"

namespace {
// Runs a subcommand and maps its errors to exit codes: 4 for a bad input
// file (config or world), 3 for anything else (I/O).
template <class Fn>
int guarded(Fn&& fn) {
  try {
    return fn();
  } catch (const excov::gen::ConfigError& e) {
    std::cerr << "excov-sim: invalid config: " << e.what() << "\n";
    return 4;
  } catch (const excov::sim::WorldError& e) {
    std::cerr << "excov-sim: invalid world file: " << e.what() << "\n";
    return 4;
  } catch (const excov::sim::StartError& e) {
    std::cerr << "excov-sim: invalid start: " << e.what() << "\n";
    return 4;
  } catch (const excov::sim::BoundFileError& e) {
    std::cerr << "excov-sim: invalid bound file: " << e.what() << " (delete it to recompute)\n";
    return 4;
  } catch (const std::exception& e) {
    std::cerr << "excov-sim: " << e.what() << "\n";
    return 3;
  }
}
// The options that place a world file made by others, for both subcommands.
void add_load_options(CLI::App* cmd, excov::sim::LoadOptions& lo, std::vector<double>& start) {
  cmd->add_flag("--floor", lo.add_floor, "--load: close the scan with a floor slab");
  cmd->add_flag("--ceiling", lo.add_ceiling, "--load: close the scan with a ceiling slab");
  cmd->add_option("--yaw", lo.yaw_deg, "--load: rotate the world about z, degrees")->capture_default_str();
  cmd->add_option("--translate", lo.translate, "--load: then translate it, metres (x y z)")->expected(3);
  cmd->add_option("--start", start,
                  "start position, metres (x y z; after the --load transform); default: the office's start, or near the box "
                  "centre 1 m above its floor")
      ->expected(3);
}
// The world both subcommands fly or draw: the procedural office, or a file
// made by others, at `voxel_um`, with the optional --start (metres).
excov::sim::WorldGrid make_world(const std::string& load, excov::sim::OfficeParams office, excov::sim::LoadOptions lo,
                                 const std::vector<double>& start, std::uint32_t voxel_um) {
  if (!load.empty()) {
    lo.voxel_size_um = voxel_um;
    if (!start.empty()) lo.start = std::array<double, 3>{start[0], start[1], start[2]};
    return excov::sim::load_world(load, lo);
  }
  office.voxel_size_um = voxel_um;
  excov::sim::WorldGrid w = excov::sim::make_office(office);
  if (!start.empty()) {
    // Checked: a huge or non-finite --start must not reach an int conversion.
    const auto k = excov::VoxelGrid(voxel_um).key(start[0], start[1], start[2]);
    if (!k || !w.inside(*k) || w.occupied(*k))
      throw excov::sim::StartError("the requested start is outside the office or in an occupied voxel");
    w.start = *k;
  }
  return w;
}

// The options of `run` and `explore` (the same run loop, different pilots).
struct RunArgs {
  CLI::App* cmd = nullptr;
  std::string config_path = std::string(EXCOV_SOURCE_DIR) + "/data/configs/reference.yaml", load, out_dir, pilot, table;
  excov::sim::RunOptions ro;
  excov::sim::LoadOptions lo;
  std::vector<double> start;
  std::uint32_t office_seed = 1;
  bool no_bound = false, quiet = false;
  std::string bound_cache;
  excov::PlannerOptions planner;
};

void add_run_command(CLI::App& app, const std::string& name, const std::string& what, const std::string& pilot,
                     std::size_t steps, RunArgs& a) {
  auto* run = a.cmd = app.add_subcommand(name, what);
  a.pilot = pilot;
  a.ro.steps = steps;
  a.out_dir = "out/" + name;
  run->add_option("--config", a.config_path, "camera + MAV config")->capture_default_str()->check(CLI::ExistingFile);
  run->add_option("--load", a.load, "world file (.bt, .ot, .pcd, .ply, .stl, .obj); default: the procedural office");
  add_load_options(run, a.lo, a.start);
  run->add_option("--pilot", a.pilot, "random (the scripted test pilot), frontier or gain")
      ->capture_default_str()
      ->check(CLI::IsMember({"random", "frontier", "gain"}));
  run->add_option("--table", a.table, "the config's table file for the planners (default: generated in memory, a few seconds)");
  run->add_option("--lambda", a.planner.goal.lambda_per_s, "goal selection's lambda, per second of flight (U1 = I exp(-lambda l))")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  run->add_option("--replan-fraction", a.planner.replan_gain_fraction,
                  "replan when the goal's I(s) drops below this fraction of its value at selection")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  run->add_option("--seed", a.ro.seed, "pilot (and depth noise) seed")->capture_default_str();
  run->add_option("--office-seed", a.office_seed, "procedural office seed (without --load)")->capture_default_str();
  run->add_option("--steps", a.ro.steps, "most moves to fly")->capture_default_str();
  run->add_flag("--noise", a.ro.noise, "Kinect-like depth noise");
  run->add_option("--threads", a.ro.threads, "threads for rendering and the upper bound")->capture_default_str()->check(CLI::Range(1u, 256u));
  run->add_option("--out", a.out_dir, "output folder: report.json, steps.csv, coverage.png")->capture_default_str();
  run->add_option("--snapshots", a.ro.snapshot_every, "every N states, write depth-NNNNN.png and map-NNNNN.png (0: none)")
      ->capture_default_str();
  run->add_flag("--no-bound", a.no_bound, "skip the observable-faces upper bound (it renders every reachable lattice state once)");
  run->add_option("--bound-cache", a.bound_cache,
                  "reuse the upper bound from this file when it is of the same world and config, else compute and save it there");
  run->add_flag("--quiet", a.quiet, "no progress on stderr");
}

int do_run(RunArgs& a) {
  const auto cfg = excov::gen::load_config(a.config_path);
  const auto um = static_cast<std::uint32_t>(std::llround(cfg.voxel_size * 1e6));
  excov::sim::OfficeParams op;
  op.seed = a.office_seed;
  excov::sim::WorldGrid w = make_world(a.load, op, a.lo, a.start, um);
  // The body must fit at the start and be able to move; a default start
  // that does not is moved to the nearest place that does, a requested one
  // is an error.
  const excov::gen::CameraModel cam(cfg.camera);
  const excov::sim::TruthLattice lattice(cfg, cam);  // reused by the run
  if (!lattice.can_start_at(w, w.start)) {
    const double s = w.voxel_size();
    auto where = [&](excov::VoxelKey k) {
      char b[96];
      std::snprintf(b, sizeof b, "(%.2f, %.2f, %.2f) m", (k.x + 0.5) * s, (k.y + 0.5) * s, (k.z + 0.5) * s);
      return std::string(b);
    };
    char body[96];
    if (cfg.body.shape == excov::gen::BodyShape::kCylinder)
      std::snprintf(body, sizeof body, "cylinder r = %.2f m, h = %.2f m", cfg.body.radius, cfg.body.height);
    else
      std::snprintf(body, sizeof body, "box %.2f x %.2f x %.2f m", cfg.body.box_size[0], cfg.body.box_size[1], cfg.body.box_size[2]);
    const std::string why = std::string("the body (") + body + ") does not fit at every heading, or has no collision-free move, at " +
                            where(w.start);
    const auto moved = a.start.empty() ? lattice.nearest_start(w, w.start) : std::nullopt;
    if (!moved) throw excov::sim::StartError(why + (a.start.empty() ? " nor anywhere at that height" : "") + "; choose another with --start x y z");
    if (!a.quiet) std::cerr << "excov-sim: " << why << "; starting at " << where(*moved) << " instead\n";
    w.start = *moved;
  }
  std::filesystem::create_directories(a.out_dir);
  auto& ro = a.ro;
  ro.snapshot_dir = a.out_dir;
  ro.bound = !a.no_bound;
  ro.bound_cache = a.bound_cache;
  ro.lattice = &lattice;
  if (!a.quiet && ::isatty(2))
    ro.bound_progress = [](std::size_t done, std::size_t total) {
      std::fprintf(stderr, "\rexcov-sim: upper bound: %zu / %zu lattice states rendered%s", done, total, done == total ? "\n" : "");
    };
  // The planners read the config's table: a file, or one built here.
  std::vector<std::uint64_t> image;
  std::optional<excov::Tables> tables;
  if (a.pilot != "random") {
    if (!a.table.empty()) {
      auto t = excov::Tables::open(a.table);
      if (!t) throw std::runtime_error(t.error().message);
      if (t->view().header().config_signature != excov::gen::config_signature(cfg))
        throw excov::gen::ConfigError(a.table + ": the table was made from another config than " + a.config_path +
                                      " (config signatures differ)");
      tables.emplace(std::move(t.value()));
    } else {
      if (!a.quiet) std::cerr << "excov-sim: building the table for " << a.config_path << " (use --table to reuse a file)\n";
      image = excov::gen::build_table(cfg, {}).image;
      auto t = excov::Tables::from_memory({reinterpret_cast<const std::byte*>(image.data()), image.size() * 8}, cfg.name);
      if (!t) throw std::runtime_error(t.error().message);
      tables.emplace(std::move(t.value()));
    }
  }
  std::optional<excov::Lattice> table_lattice;
  std::unique_ptr<excov::sim::Pilot> pilot;
  if (a.pilot == "random") {
    pilot = std::make_unique<excov::sim::RandomWalkPilot>(w, lattice, excov::sim::world_volume(w), ro.seed);
  } else {
    table_lattice.emplace(*tables);
    auto po = a.planner;
    po.volume = excov::sim::world_volume(w);
    po.goal.rule = a.pilot == "frontier" ? excov::GoalRule::kNearest : excov::GoalRule::kUtility;
    pilot = std::make_unique<excov::sim::PlannerPilot>(a.pilot, *table_lattice, lattice, po);
  }
  const auto rep = excov::sim::run_pilot(w, cfg, ro, *pilot, a.out_dir + "/coverage.png");
  std::ofstream(a.out_dir + "/report.json") << excov::sim::to_json(rep);
  std::ofstream(a.out_dir + "/steps.csv") << excov::sim::to_csv(rep);
  std::cout << excov::sim::to_json(rep);
  std::cerr << "excov-sim: " << rep.pilot << " stopped after " << rep.steps.size() << " states (" << rep.stop_reason << "); wrote "
            << a.out_dir << "/report.json, steps.csv, coverage.png\n";
  // Invariants of any run: a failed one is a bug, reported as such.
  if (rep.collisions) std::cerr << "excov-sim: " << rep.collisions << " executed moves collided with the truth\n";
  if (rep.observed_outside_bound)
    std::cerr << "excov-sim: " << rep.observed_outside_bound << " observed faces are outside the upper bound\n";
  return rep.collisions == 0 && rep.observed_outside_bound == 0 ? 0 : 1;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"excov-sim: simulated exploration and coverage (worlds, depth camera, mapping, metric)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "excov-sim 0.2.0");
  app.footer("Exit codes: 0 ok, 1 a run broke an invariant (a collision, or a face observed outside the upper bound), 2 usage, 3 I/O error, 4 invalid input (config, world, bound file, start).");

  auto* world = app.add_subcommand("world", "build or load a world and draw it (top view PNG, PLY)");
  std::string load, png, ply;
  excov::sim::OfficeParams office;
  excov::sim::LoadOptions lo;
  double voxel = 0.1;
  world->add_option("--load", load, "world file made by others: .bt, .ot, .pcd, .ply, .stl or .obj (default: the procedural office)");
  world->add_option("--seed", office.seed, "procedural office seed")->capture_default_str();
  world->add_option("--voxel", voxel, "voxel size, metres")->capture_default_str()->check(CLI::PositiveNumber);
  std::vector<double> world_start;
  add_load_options(world, lo, world_start);
  world->add_option("--out", png, "top view PNG to write")->required();
  world->add_option("--ply", ply, "also write the occupied voxel centres as an ASCII PLY");
  bool world_json = false, world_quiet = false;
  world->add_flag("--json", world_json, "print the world's summary as JSON");
  world->add_flag("--quiet", world_quiet, "print nothing");

  RunArgs run_args, explore_args;
  add_run_command(app, "run", "fly a pilot through a world (default: the scripted random walk): metrics, CSV, picture", "random",
                  200, run_args);
  add_run_command(app, "explore",
                  "explore a world with a planner until it stops by itself (frontier: nearest goal; gain: the paper's U1)",
                  "gain", 5000, explore_args);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  for (RunArgs* a : {&run_args, &explore_args})
    if (a->cmd->parsed()) return guarded([&] { return do_run(*a); });
  return guarded([&] {
    const auto um = static_cast<std::uint32_t>(std::llround(voxel * 1e6));
    const excov::sim::WorldGrid w = make_world(load, office, lo, world_start, um);
    excov::sim::write_top_view_png(w, png);
    if (!ply.empty()) excov::sim::write_ply(w, ply);
    if (world_json) {
      std::printf("{\"world\":%s,\"size\":[%d,%d,%d],\"min\":[%d,%d,%d],\"voxel_size_m\":%.6g,\"occupied\":%zu,\"start\":[%d,%d,%d],"
                  "\"fingerprint\":\"%016llx\"}\n",
                  excov::tools::json_str(w.name).c_str(), w.size_x(), w.size_y(), w.size_z(), w.min().x, w.min().y, w.min().z,
                  w.voxel_size(), w.occupied_count(), w.start.x, w.start.y, w.start.z,
                  static_cast<unsigned long long>(w.fingerprint()));
    } else if (!world_quiet) {
      std::printf("%s: %d x %d x %d voxels of %.3f m, %zu occupied, start voxel (%d, %d, %d); wrote %s%s%s\n", w.name.c_str(),
                  w.size_x(), w.size_y(), w.size_z(), voxel, w.occupied_count(), w.start.x, w.start.y, w.start.z, png.c_str(),
                  ply.empty() ? "" : " and ", ply.c_str());
    }
    return 0;
  });
}
