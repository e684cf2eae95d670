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
#include "excov/runtime/lattice.hpp"
#include "excov/runtime/orienteering.hpp"
#include "excov/runtime/tables.hpp"
#include "json_string.hpp"
#include "office_world.hpp"
#include "pilot.hpp"
#include "pilot_run.hpp"
#include "provenance.hpp"
#include "table_builder.hpp"
#include "report_file.hpp"
#include "solvers.hpp"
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
  } catch (const std::invalid_argument& e) {
    std::cerr << "excov-sim: invalid input: " << e.what() << "\n";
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
  std::vector<double> start, box;
  std::uint32_t office_seed = 1;
  bool no_bound = false, quiet = false;
  std::string bound_cache, solver = "heuristic", instances_dir;
  excov::PlannerOptions planner;
  double time_limit_s = 3;
  std::size_t trace_replan = 0;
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
  run->add_option("--box", a.box,
                  "flight volume, metres (xmin ymin zmin xmax ymax zmax; after the --load transform): states outside are "
                  "unreachable for the pilot, the planner and the upper bound (default: the world's box)")
      ->expected(6);
  run->add_option("--planner,--pilot", a.pilot,
                  "random (the scripted test pilot), frontier (nearest frontier goal, shortest path), gain (best U1 goal, "
                  "shortest path), coverage (best U1 goal, coverage path: the paper's algorithm) or nbv (an NBVP-style "
                  "receding-horizon tree, not in the paper)")
      ->capture_default_str()
      ->check(CLI::IsMember({"random", "frontier", "gain", "coverage", "nbv"}));
  run->add_option("--table", a.table, "the config's table file (default: generated in memory, a few seconds)");
  run->add_option("--lambda", a.planner.goal.lambda_per_s,
                  "goal selection's lambda, per second of flight (U1 = I exp(-lambda l)); default: the config's planner.lambda")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--replan-fraction", a.planner.replan_gain_fraction,
                  "replan when the goal's I(s) drops below this fraction of its value at selection (planner.replan_fraction)")
      ->check(CLI::Range(0.0, 1.0));
  run->add_option("--kappa", a.planner.coverage.kappa, "coverage path budget B = kappa * l_min(a, b) (planner.kappa)")
      ->check(CLI::Range(1.0, 100.0));
  run->add_option("--samples", a.planner.coverage.samples, "states sampled for the coverage path, N (planner.samples)")
      ->check(CLI::Range(1u, 1000u));
  run->add_option("--solver", a.solver,
                  "coverage path's orienteering solver: heuristic (ours), or cbc (the MIP, warm-started from it) (planner.solver)")
      ->check(CLI::IsMember({"heuristic", "cbc"}));
  run->add_option("--time-limit", a.time_limit_s, "the MIP solver's time limit per replan, seconds (planner.time_limit_s)")
      ->check(CLI::PositiveNumber);
  run->add_option("--finish-samples", a.planner.finish_samples,
                  "coverage: once exploration is done, go on to states that see unobserved good faces, drawing this many "
                  "reachable states a replan; 0: stop when exploration is done, as the paper (planner.finish_samples)");
  run->add_option("--save-instances", a.instances_dir,
                  "write each orienteering instance the coverage planner solves into this folder (for bench_orienteering)");
  run->add_option("--picture-replan", a.trace_replan,
                  "draw this replan's candidate goals (candidates.png) and coverage path (coverage-path.png); 0: the most telling one "
                  "(the coverage path visiting the most sampled states, else the longest path to a goal)")
      ->capture_default_str();
  run->add_option("--seed", a.ro.seed, "pilot, sampling (and depth noise) seed (planner.seed)");
  run->add_option("--office-seed", a.office_seed, "procedural office seed (without --load)")->capture_default_str();
  run->add_option("--steps", a.ro.steps, "most moves to fly")->capture_default_str();
  run->add_flag("--noise", a.ro.noise, "Kinect-like depth noise");
  run->add_option("--threads", a.ro.threads, "threads for rendering and the upper bound")->capture_default_str()->check(CLI::Range(1u, 256u));
  run->add_option("--out", a.out_dir, "output folder: report.json, steps.csv, replans.csv, coverage.png")->capture_default_str();
  run->add_option("--snapshots", a.ro.snapshot_every, "every N states, write depth-NNNNN.png and map-NNNNN.png (0: none)")
      ->capture_default_str();
  run->add_flag("--no-bound", a.no_bound, "skip the observable-faces upper bound (it renders every reachable lattice state once)");
  run->add_option("--bound-cache", a.bound_cache,
                  "reuse the upper bound from this file when it is of the same world, start, volume and config, else compute "
                  "and save it there");
  run->add_flag("--quiet", a.quiet, "no progress on stderr");
}

// The config's table: the file given, checked against the config, or one
// built in memory. `image` holds the bytes of a built one.
excov::Tables open_tables(const RunArgs& a, const excov::gen::Config& cfg, std::vector<std::uint64_t>& image) {
  if (!a.table.empty()) {
    auto t = excov::Tables::open(a.table);
    if (!t) throw excov::gen::ConfigError(t.error().message);
    if (t->view().header().config_signature != excov::gen::config_signature(cfg))
      throw excov::gen::ConfigError(a.table + ": the table was made from another config than " + a.config_path +
                                    " (config signatures differ)");
    return std::move(t.value());
  }
  if (!a.quiet) std::cerr << "excov-sim: building the table for " << a.config_path << " (use --table to reuse a file)\n";
  image = excov::gen::build_table(cfg, {}).image;
  auto t = excov::Tables::from_memory({reinterpret_cast<const std::byte*>(image.data()), image.size() * 8}, cfg.name);
  if (!t) throw std::runtime_error(t.error().message);
  return std::move(t.value());
}

// --box in metres to a key box, checked: inside the key range, min <= max.
excov::KeyBox flight_volume(const RunArgs& a, const excov::sim::WorldGrid& w) {
  if (a.box.empty()) return excov::sim::world_volume(w);
  const excov::VoxelGrid g(w.voxel_size_um());
  const auto lo = g.key(a.box[0], a.box[1], a.box[2]), hi = g.key(a.box[3], a.box[4], a.box[5]);
  if (!lo || !hi) throw std::invalid_argument("--box: a corner is outside the addressable key range");
  if (lo->x > hi->x || lo->y > hi->y || lo->z > hi->z)
    throw std::invalid_argument("--box: the minimum corner must not exceed the maximum corner in any axis");
  return {*lo, *hi};
}

// The config's planner: section gives the planner settings; an option on
// the command line overrides its field.
void apply_planner_config(RunArgs& a, const excov::gen::PlannerConfig& pc) {
  auto given = [&](const char* opt) { return a.cmd->count(opt) > 0; };
  if (!given("--lambda")) a.planner.goal.lambda_per_s = pc.lambda_per_s;
  if (!given("--kappa")) a.planner.coverage.kappa = pc.kappa;
  if (!given("--samples")) a.planner.coverage.samples = static_cast<std::uint32_t>(pc.samples);
  if (!given("--solver")) a.solver = pc.solver;
  if (!given("--time-limit")) a.time_limit_s = pc.time_limit_s;
  if (!given("--replan-fraction")) a.planner.replan_gain_fraction = pc.replan_fraction;
  if (!given("--seed")) a.ro.seed = pc.seed;
  a.planner.goal.min_gain = static_cast<std::uint32_t>(pc.min_gain);
  if (!given("--finish-samples")) a.planner.finish_samples = static_cast<std::uint32_t>(pc.finish_samples);
  a.planner.finish_min_faces = static_cast<std::uint32_t>(pc.finish_min_faces);
}

int do_run(RunArgs& a) {
  const auto cfg = excov::gen::load_config(a.config_path);
  apply_planner_config(a, cfg.planner);
  const auto um = static_cast<std::uint32_t>(std::llround(cfg.voxel_size * 1e6));
  excov::sim::OfficeParams op;
  op.seed = a.office_seed;
  excov::sim::WorldGrid w = make_world(a.load, op, a.lo, a.start, um);
  std::vector<std::uint64_t> image;
  const excov::Tables tables = open_tables(a, cfg, image);
  const excov::Lattice table_lattice(tables);
  const excov::KeyBox volume = flight_volume(a, w);
  const excov::sim::TruthLattice lattice(w, table_lattice, volume);
  // The body must fit at the start and be able to move; a default start
  // that does not is moved to the nearest place that does, a requested one
  // is an error.
  if (!lattice.can_start_at(w.start)) {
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
    const std::string why = std::string("the body (") + body +
                            ") does not fit at every heading, or has no collision-free move inside the flight volume, at " +
                            where(w.start);
    const auto moved = a.start.empty() ? lattice.nearest_start(w.start) : std::nullopt;
    if (!moved) throw excov::sim::StartError(why + (a.start.empty() ? " nor anywhere at that height" : "") + "; choose another with --start x y z");
    if (!a.quiet) std::cerr << "excov-sim: " << why << "; starting at " << where(*moved) << " instead\n";
    w.start = *moved;
  }
  std::filesystem::create_directories(a.out_dir);
  auto& ro = a.ro;
  ro.snapshot_dir = a.out_dir;
  ro.bound = !a.no_bound;
  ro.bound_cache = a.bound_cache;
  const bool tty = !a.quiet && ::isatty(2);
  if (tty) {
    ro.bound_progress = [](std::size_t done, std::size_t total) {
      std::fprintf(stderr, "\rexcov-sim: upper bound: %zu / %zu lattice states rendered%s", done, total, done == total ? "\n" : "");
    };
    ro.progress = [](const excov::sim::RunProgress& p) {
      std::fprintf(stderr, "\rexcov-sim: %zu states, %.1f m, %.1f %% of exposed faces observed, %zu replans   ", p.states, p.path_m,
                   p.observed_percent, p.replans);
    };
  }
  std::unique_ptr<excov::sim::Pilot> pilot;
  if (a.pilot == "random") {
    pilot = std::make_unique<excov::sim::RandomWalkPilot>(lattice, ro.seed);
  } else if (a.pilot == "nbv") {
    excov::NbvOptions no;
    no.lambda_per_s = a.planner.goal.lambda_per_s;  // planner.lambda or --lambda
    no.min_gain = a.planner.goal.min_gain;
    no.seed = ro.seed;
    no.volume = volume;
    pilot = std::make_unique<excov::sim::NbvPilot>(table_lattice, no);
  } else {
    auto po = a.planner;
    po.volume = volume;
    po.goal.rule = a.pilot == "frontier" ? excov::GoalRule::kNearest : excov::GoalRule::kUtility;
    po.path = a.pilot == "coverage" ? excov::PathRule::kCoverage : excov::PathRule::kShortest;
    po.coverage.seed = ro.seed;
    po.trace = true;
    if (a.pilot == "coverage" && a.solver == "cbc") po.coverage.solver = excov::sim::cbc_solver(a.time_limit_s), po.coverage.solver_name = "cbc";
    if (!a.instances_dir.empty()) {
      std::filesystem::create_directories(a.instances_dir);
      // The planner copies its options each replan: the count lives outside.
      po.coverage.record = [dir = a.instances_dir, n = std::make_shared<std::size_t>(0)](const excov::OrienteeringProblem& p) {
        char name[32];
        std::snprintf(name, sizeof name, "/instance-%05zu.op", (*n)++);
        excov::tools::write_file(dir + name, excov::write_orienteering(p));
      };
    }
    auto pp = std::make_unique<excov::sim::PlannerPilot>(a.pilot, table_lattice, po);
    pp->set_picture_replan(a.trace_replan);
    pilot = std::move(pp);
  }
  const auto rep = excov::sim::run_pilot(lattice, cfg, ro, *pilot, a.out_dir + "/coverage.png");
  if (tty) std::fprintf(stderr, "\n");
  excov::tools::write_file(a.out_dir + "/report.json", excov::sim::to_json(rep));
  excov::tools::write_file(a.out_dir + "/steps.csv", excov::sim::to_csv(rep));
  excov::tools::write_file(a.out_dir + "/replans.csv", excov::sim::to_replans_csv(rep));
  std::vector<excov::VoxelKey> flown;
  for (const auto& s : rep.steps) flown.push_back(s.position);
  excov::sim::write_path_png(w, flown, rep.path_m, a.out_dir + "/path.png");
  std::string pictures = "coverage.png, path.png";
  if (const auto* pp = dynamic_cast<const excov::sim::PlannerPilot*>(pilot.get()); pp && pp->traced_map()) {
    const auto& tr = pp->traced();
    excov::sim::write_candidates_png(*pp->traced_map(), tr, a.out_dir + "/candidates.png");
    pictures += ", candidates.png";
    if (a.pilot == "coverage" && tr.goal) {
      excov::sim::write_coverage_path_png(*pp->traced_map(), tr, table_lattice, a.out_dir + "/coverage-path.png");
      pictures += ", coverage-path.png";
    }
  }
  std::cout << excov::sim::to_json(rep);
  std::cerr << "excov-sim: " << rep.pilot << " stopped after " << rep.steps.size() << " states (" << rep.stop_reason << "); wrote "
            << a.out_dir << "/report.json, steps.csv, replans.csv, " << pictures << "\n";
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
                  "explore a world with a planner until it stops by itself (frontier, gain or coverage: the paper's three)",
                  "coverage", 5000, explore_args);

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
