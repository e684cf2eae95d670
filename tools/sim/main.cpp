// excov-sim: the simulator. `world` builds or loads a world and draws it;
// `run` flies a pilot (the scripted random walk by default) and `explore` a
// planner until it stops by itself, with the depth camera, the beam-model
// map and the independent coverage metric.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unistd.h>
#include <iostream>

#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>

#include "excov/config.hpp"
#include "cli_checks.hpp"
#include "config.hpp"
#include "excov/planner/lattice.hpp"
#include "excov/planner/orienteering.hpp"
#include "excov/planner/planner_registry.hpp"
#include "excov/runtime/tables.hpp"
#include "json_string.hpp"
#include "oracle.hpp"
#include "procedural_worlds.hpp"
#include "pilot.hpp"
#include "pilot_run.hpp"
#include "provenance.hpp"
#include "run_files.hpp"
#include "experiment_table.hpp"
#include "html_report.hpp"
#include "coverage_metric.hpp"
#include "table_builder.hpp"
#include "report_file.hpp"
#include "progress.hpp"
#include "solvers.hpp"
#include "tool_errors.hpp"
#include "truth_lattice.hpp"
#include "world_loader.hpp"
#include "world_view.hpp"

namespace {

// Runs a subcommand and maps its errors to the exit codes (tool_errors.hpp):
// 2 usage, 3 a file that cannot be read or written, 4 invalid input.
template <class Fn>
int guarded(Fn&& fn) {
  namespace t = excov::tools;
  try {
    return fn();
  } catch (const t::UsageError& e) {
    std::cerr << "excov-sim: " << e.what() << "\n";
    return t::kExitUsage;
  } catch (const t::IoError& e) {
    std::cerr << "excov-sim: " << e.what() << "\n";
    return t::kExitIo;
  } catch (const t::InputError& e) {  // LimitError too
    std::cerr << "excov-sim: " << e.what() << "\n";
    return t::kExitInvalid;
  } catch (const excov::gen::ConfigError& e) {
    std::cerr << "excov-sim: invalid config: " << e.what() << "\n";
    return t::kExitInvalid;
  } catch (const excov::sim::WorldError& e) {
    std::cerr << "excov-sim: invalid world file: " << e.what() << "\n";
    return t::kExitInvalid;
  } catch (const excov::sim::StartError& e) {
    std::cerr << "excov-sim: invalid start: " << e.what() << "\n";
    return t::kExitInvalid;
  } catch (const excov::sim::BoundFileError& e) {
    std::cerr << "excov-sim: invalid bound file: " << e.what() << " (delete it to recompute)\n";
    return t::kExitInvalid;
  } catch (const std::exception& e) {
    std::cerr << "excov-sim: " << e.what() << "\n";
    return t::kExitIo;
  }
}

// Which world to fly or draw, and for a file made by others how its
// coordinates become the world frame (world_transform.hpp).
struct WorldArgs {
  CLI::App* cmd = nullptr;
  std::string load;  // a world file, or a procedural world (procedural_worlds.hpp; "": the office)
  std::uint32_t seed = 1;                  // a procedural world's seed
  std::uint32_t rooms_x = 0, rooms_y = 0;  // --rooms NxM: the larger office
  excov::sim::LoadOptions lo;
  std::string up = "z", units;
  double scale = 0;  // 0: not given
  std::vector<double> rotate, translate, start;
  double max_memory_gib = excov::sim::kDefaultMaxWorldBytes / (1024.0 * 1024 * 1024);
  [[nodiscard]] bool procedural() const { return excov::sim::is_procedural_world(load); }
};

void add_world_options(CLI::App* cmd, WorldArgs& w) {
  using excov::tools::finite_number;
  w.cmd = cmd;
  cmd->add_option_function<std::string>(
         "--rooms",
         [&w](const std::string& v) {
           unsigned x = 0, y = 0;
           char sep = 0, extra = 0;
           if (std::sscanf(v.c_str(), "%u%c%u%c", &x, &sep, &y, &extra) != 3 || (sep != 'x' && sep != 'X') || x < 1 || y < 1 ||
               x > 50 || y > 50)
             throw CLI::ValidationError("--rooms", "'" + v + "': expected NxM, 1 to 50 rooms along x and y (e.g. 6x4)");
           w.rooms_x = x, w.rooms_y = y;
         },
         "the procedural office with N x M rooms (about 6 x 6.5 m each; 6x4 is 40 x 31 m) instead of the 20 x 15 m one")
      ->type_name("NxM");
  cmd->add_flag("--floor", w.lo.add_floor, "--load: close the scan with a floor slab");
  cmd->add_flag("--ceiling", w.lo.add_ceiling, "--load: close the scan with a ceiling slab");
  cmd->add_option("--margin", w.lo.margin_m,
                  "--load: free space around the scan, metres, on every side but below a --floor (to fly around a structure "
                  "seen from outside; the world's box, and so the default flight volume, grows with it)")
      ->check(finite_number())
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--up", w.up, "--load: the file's up axis, turned to +z first (most mesh tools and glTF write y up)")
      ->capture_default_str()
      ->check(CLI::IsMember(excov::sim::kUpAxes));
  auto* units = cmd->add_option("--units", w.units, "--load: the file's length unit (m, cm, mm, in); default m")
                    ->check(CLI::IsMember(excov::sim::kLengthUnits));
  cmd->add_option("--scale", w.scale, "--load: metres per file unit, instead of --units")
      ->check(finite_number())
      ->check(CLI::PositiveNumber)
      ->excludes(units);
  cmd->add_option("--rotate", w.rotate, "--load: then rotate it, roll pitch yaw in degrees (about x, then y, then z)")
      ->expected(3)
      ->check(finite_number());
  cmd->add_option("--yaw", w.lo.transform.yaw_deg, "--load: then rotate it about z, degrees")
      ->capture_default_str()
      ->check(finite_number());
  cmd->add_option("--translate", w.translate, "--load: then translate it, metres (x y z)")->expected(3)->check(finite_number());
  cmd->add_option("--start", w.start,
                  "start position, metres (x y z; after the --load transform); default: a procedural world's start, or near the box "
                  "centre 1 m above its floor")
      ->expected(3)
      ->check(finite_number());
  cmd->add_option("--max-memory", w.max_memory_gib,
                  "GiB a world may ask for (its points and voxels while loading, its box for the run); larger worlds are refused "
                  "before anything is allocated")
      ->capture_default_str()
      ->check(finite_number())
      ->check(CLI::PositiveNumber);
}

// The world to fly or draw, at `voxel_um`, with the optional --start
// (metres). Transform options with a procedural world are a usage error:
// they place files made by others.
excov::sim::WorldGrid make_world(const WorldArgs& a, std::uint32_t voxel_um, bool quiet) {
  const double max_bytes = a.max_memory_gib * 1024.0 * 1024 * 1024;
  if (!a.procedural()) {
    if (a.rooms_x) throw excov::tools::UsageError("--rooms sizes the procedural office, not a world file (" + a.load + ")");
    excov::sim::LoadOptions lo = a.lo;
    lo.voxel_size_um = voxel_um;
    lo.max_bytes = max_bytes;
    lo.transform.up = a.up;
    if (!a.units.empty()) lo.transform.set_units(a.units);
    if (a.scale > 0) lo.transform.unit_scale = a.scale;
    if (!a.rotate.empty()) lo.transform.rotate_deg = {a.rotate[0], a.rotate[1], a.rotate[2]};
    if (!a.translate.empty()) lo.transform.translate = {a.translate[0], a.translate[1], a.translate[2]};
    if (!a.start.empty()) lo.start = std::array<double, 3>{a.start[0], a.start[1], a.start[2]};
    if (!quiet) lo.warn = [](const std::string& w) { std::cerr << "excov-sim: warning: " << w << "\n"; };
    return excov::sim::load_world(a.load, lo);
  }
  for (const char* opt : {"--floor", "--ceiling", "--margin", "--up", "--units", "--scale", "--rotate", "--yaw", "--translate"})
    if (a.cmd->count(opt))
      throw excov::tools::UsageError(std::string(opt) + " places a world file made by others (--load FILE), not the procedural " +
                                     (a.load.empty() ? "office" : a.load));
  excov::sim::ProceduralSpec spec;
  spec.name = a.load;
  spec.seed = a.seed;
  spec.rooms_x = a.rooms_x;
  spec.rooms_y = a.rooms_y;
  spec.voxel_size_um = voxel_um;
  spec.max_bytes = max_bytes;
  excov::sim::WorldGrid w = excov::sim::make_procedural_world(spec);
  if (!a.start.empty()) w.set_start({a.start[0], a.start[1], a.start[2]});
  return w;
}

// The options of `run` and `explore` (the same run loop, different pilots).
struct RunArgs {
  CLI::App* cmd = nullptr;
  std::string config_path = std::string(EXCOV_SOURCE_DIR) + "/data/configs/reference.yaml", out_dir, pilot, table;
  excov::sim::RunOptions ro;
  WorldArgs world;
  std::vector<double> box;
  bool no_bound = false, quiet = false, no_gain_cache = false, no_edge_cache = false, no_gain_bound = false,
       no_frontier_cache = false, no_far_goals = false, no_dense_labels = false;
  std::string bound_cache, solver = "heuristic", instances_dir;
  excov::PlannerOptions planner;
  double time_limit_s = 3;
  std::size_t trace_replan = 0;
  std::size_t oracle_min_new_faces = 1;
  std::uint32_t oracle_rounds = excov::TourOptions{}.iterations;
};

// `table` takes the same options as `explore` but its planners from
// --planners (many runs of each, parallel processes: no --save-instances).
struct TableArgs {
  std::vector<std::string> planners{"frontier", "gain", "coverage"};
  std::size_t runs = 10;
  unsigned jobs = 2;
};

void add_run_command(CLI::App& app, const std::string& name, const std::string& what, const std::string& pilot,
                     std::size_t steps, RunArgs& a, TableArgs* table = nullptr) {
  auto* run = a.cmd = app.add_subcommand(name, what);
  a.pilot = pilot;
  a.ro.steps = steps;
  a.out_dir = "out/" + name;
  run->add_option("--config", a.config_path, "camera + MAV config")->capture_default_str();
  auto* load = run->add_option("--load", a.world.load,
                  "world file (.bt, .ot, .pcd, .ply, .stl, .obj), or a procedural world: " + excov::sim::procedural_world_names() +
                      " (default: office)");
  // --world as in `table` (the same option: a user who just ran a table
  // reruns one of its runs with the same words).
  run->add_option("--world", a.world.load, "world file (as --load), or a procedural world: " + excov::sim::procedural_world_names())
      ->excludes(load);
  add_world_options(run, a.world);
  run->add_option("--box", a.box,
                  "flight volume, metres (xmin ymin zmin xmax ymax zmax; after the --load transform): states outside are "
                  "unreachable for the pilot, the planner and the upper bound (default: the world's box)")
      ->expected(6)
      ->check(excov::tools::finite_number());
  // The planners of the registry, and the scripted random walk.
  std::string planners_help =
      "random (the scripted test pilot), oracle (the known-map reference: it reads the truth; excov-sim oracle)";
  std::vector<std::string> names{"random", "oracle"};
  for (const auto& p : excov::planner_registry()) {
    planners_help += ", " + std::string(p.name) + " (" + std::string(p.description) + ")";
    names.emplace_back(p.name);
  }
  const auto planner_names = CLI::IsMember(names);
  if (table) {
    run->add_option("--planners", table->planners, "comma-separated planners, a row each: " + planners_help)
        ->delimiter(',')
        ->capture_default_str()
        ->check(planner_names);
    run->add_option("--runs", table->runs, "seeded runs per planner (seeds --seed, --seed + 1, ...); one of frontier and gain without --noise, since no seed changes their run")->capture_default_str()->check(CLI::Range(std::size_t{1}, std::size_t{1000}));
    run->add_option("--jobs", table->jobs, "runs at once, each in its own process (one core each)")->capture_default_str()->check(CLI::Range(1u, 256u));
  } else {
    run->add_option("--planner,--pilot", a.pilot, planners_help)->capture_default_str()->check(planner_names);
  }
  run->add_option("--table", a.table, "the config's table file (default: generated in memory, a few seconds)");
  run->add_option("--lambda", a.planner.goal.lambda_per_s,
                  "goal selection's lambda, per second of flight (U1 = I exp(-lambda l)); default: the config's planner.lambda")
      ->check(excov::tools::finite_number())
      ->check(CLI::NonNegativeNumber);
  run->add_option("--replan-fraction", a.planner.replan_gain_fraction,
                  "replan when the goal's I(s) drops below this fraction of its value at selection (planner.replan_fraction)")
      ->check(excov::tools::finite_number())
      ->check(CLI::Range(0.0, 1.0));
  run->add_option("--kappa", a.planner.coverage.kappa, "coverage path budget B = kappa * l_min(a, b) (planner.kappa)")
      ->check(excov::tools::finite_number())
      ->check(CLI::Range(1.0, 100.0));
  run->add_option("--samples", a.planner.coverage.samples, "states sampled for the coverage path, N (planner.samples)")
      ->check(CLI::Range(1u, 1000u));
  run->add_option("--solver", a.solver,
                  "coverage path's orienteering solver: heuristic (ours), or cbc (the MIP, warm-started from it) (planner.solver)")
      ->check(CLI::IsMember({"heuristic", "cbc"}));
  run->add_option("--time-limit", a.time_limit_s, "the MIP solver's time limit per replan, seconds (planner.time_limit_s)")
      ->check(excov::tools::finite_number())
      ->check(CLI::PositiveNumber);
  run->add_option("--finish-samples", a.planner.finish_samples,
                  "coverage: once exploration is done, go on to states that see unobserved good faces, drawing this many "
                  "reachable states a replan; 0: stop when exploration is done, as the paper (planner.finish_samples)");
  run->add_option("--oracle-min-faces", a.oracle_min_new_faces,
                  "oracle: choose views while one adds at least this many faces (1: until every observable face is covered)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}));
  run->add_option("--oracle-rounds", a.oracle_rounds, "oracle: the tour's perturbation rounds (its local search)")
      ->capture_default_str()
      ->check(CLI::Range(0u, 1000000u));
  run->add_flag("--no-far-goals", a.no_far_goals,
                "coverage: once no frontier candidate has I(s) > 0, do not fly to states that see unknown space from afar "
                "(planner.far_goals false: the paper's candidates only)");
  if (!table) run->add_option("--save-instances", a.instances_dir,
                  "write each orienteering instance the coverage planner solves into this folder (for bench_orienteering)");
  run->add_option("--picture-replan", a.trace_replan,
                  "draw this replan's candidate goals (candidates.png) and coverage path (coverage-path.png); 0: the most telling one "
                  "(the coverage path visiting the most sampled states, else the longest path to a goal)")
      ->capture_default_str();
  run->add_option("--seed", a.ro.seed, "pilot, sampling (and depth noise) seed (planner.seed)");
  run->add_option("--world-seed,--office-seed", a.world.seed, "a procedural world's seed (its walls, doors and furniture)")
      ->capture_default_str();
  run->add_option("--steps", a.ro.steps,
                  steps ? "most moves to fly"
                        : "most moves to fly; 0: until the planner stops by itself, with a safety limit of " +
                              std::to_string(excov::sim::kAutoStepsPerPosition) +
                              " moves per lattice position of the flight volume (report.json's step_limit)")
      ->capture_default_str();
  run->add_flag("--noise", a.ro.noise, "Kinect-like depth noise");
  run->add_option("--depth-step", a.ro.depth_step,
                  "the depth camera measures every K-th pixel row and column (1: all; 2: a quarter of the beams, about 3x "
                  "faster runs; the coverage metric is unaffected)")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  run->add_option("--threads", a.ro.threads,
                  table ? "threads for the upper bound (and for rendering with --jobs 1; more jobs render on one thread each)"
                        : "threads for rendering and the upper bound")
      ->capture_default_str()
      ->check(CLI::Range(1u, 256u));
  run->add_option("--out", a.out_dir,
                  table ? "output folder: results.csv, results.md, index.html, pictures, runs/PLANNER-SEED/ (the same command resumes it)"
                        : "output folder: report.json, steps.csv, replans.csv, run.csv, pictures")
      ->capture_default_str();
  run->add_option("--snapshots", a.ro.snapshot_every, "every N states, write depth-NNNNN.png and map-NNNNN.png (0: none)")
      ->capture_default_str();
  run->add_flag("--no-gain-cache", a.no_gain_cache, "evaluate every I(s) afresh at each replan (for benchmarks: the choices are the same; nbv: no caches at all)");
  run->add_flag("--no-gain-bound", a.no_gain_bound,
                "evaluate I(s) of every candidate the lazy order reaches, even where its bound cannot win (for benchmarks: the "
                "choices are the same)");
  run->add_flag("--no-dense-labels", a.no_dense_labels,
                "gather each I(s) query's frustum box from the map, not from the planner's dense copy of the flight volume's "
                "labels (for benchmarks: the choices are the same)");
  run->add_flag("--no-edge-cache", a.no_edge_cache, "check every swath afresh at each replan (for benchmarks: the choices are the same)");
  run->add_flag("--no-frontier-cache", a.no_frontier_cache,
                "test each candidate position for frontier voxels voxel by voxel, not through the per-block counts (for benchmarks: the choices are the same)");
  auto* no_bound = run->add_flag("--no-bound", a.no_bound, "skip the observable-faces upper bound (it renders every reachable lattice state once)");
  run->add_option("--bound-cache", a.bound_cache,
                  "reuse the upper bound from this file when it is of the same world, start, volume and config, else compute "
                  "and save it there")
      ->excludes(no_bound);
  run->add_flag("--quiet", a.quiet, "no progress on stderr");
}

// The config's table: the file given, checked against the config, or one
// built in memory. `image` holds the bytes of a built one.
excov::Tables open_tables(const RunArgs& a, const excov::gen::Config& cfg, std::vector<std::uint64_t>& image) {
  if (!a.table.empty()) {
    auto t = excov::Tables::open(a.table);
    if (!t && t.error().code == excov::ErrorCode::kIo) throw excov::tools::IoError(t.error().message);
    if (!t) throw excov::tools::InputError("invalid table file: " + t.error().message);
    if (t->view().header().config_signature != excov::gen::config_signature(cfg))
      throw excov::gen::ConfigError(a.table + ": the table was made from another config than " + a.config_path +
                                    " (config signatures differ)");
    return std::move(t.value());
  }
  if (!a.quiet) std::cerr << "excov-sim: building the table for " << a.config_path << " (use --table to reuse a file)\n";
  try {
    image = excov::gen::build_table(cfg, {}).image;
  } catch (const excov::tools::LimitError& e) {
    throw excov::tools::LimitError(a.config_path + ": " + e.what());
  }
  auto t = excov::Tables::from_memory({reinterpret_cast<const std::byte*>(image.data()), image.size() * 8}, cfg.name);
  if (!t) throw std::runtime_error(t.error().message);
  return std::move(t.value());
}

// --box in metres to a key box, checked: inside the key range, min <= max,
// and holding the start.
excov::KeyBox flight_volume(const RunArgs& a, const excov::sim::WorldGrid& w) {
  if (a.box.empty()) return excov::sim::world_volume(w);
  const excov::VoxelGrid g(w.voxel_size_um());
  const auto lo = g.key(a.box[0], a.box[1], a.box[2]), hi = g.key(a.box[3], a.box[4], a.box[5]);
  if (!lo || !hi) throw excov::tools::UsageError("--box: a corner is outside the addressable key range (|coordinate| < 2^20 voxels)");
  if (lo->x > hi->x || lo->y > hi->y || lo->z > hi->z)
    throw excov::tools::UsageError("--box: the minimum corner must not exceed the maximum corner in any axis");
  const excov::KeyBox box{*lo, *hi};
  if (!box.contains(w.start)) {
    const double s = w.voxel_size();
    char b[240];
    std::snprintf(b, sizeof b, "the start (%.2f, %.2f, %.2f) m is outside the flight volume --box %g %g %g %g %g %g",
                  (w.start.x + 0.5) * s, (w.start.y + 0.5) * s, (w.start.z + 0.5) * s, a.box[0], a.box[1], a.box[2], a.box[3],
                  a.box[4], a.box[5]);
    throw excov::sim::StartError(b);
  }
  return box;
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
  a.planner.far_goals = pc.far_goals && !a.no_far_goals;
  a.planner.far_min_gain = static_cast<std::uint32_t>(pc.far_min_gain);
}

// Everything a run needs, built once: `explore` flies one pilot from it,
// `table` forks its runs from it.
struct RunSetup {
  explicit RunSetup(RunArgs& a)
      : cfg(load_config_with_planner(a)), world(make_world(a.world, voxel_um(cfg), a.quiet)),
        tables(open_tables(a, cfg, image)), table_lattice(tables), volume(flight_volume(a, world)),
        lattice(world, table_lattice, volume) {
    place_start(a);
  }
  excov::gen::Config cfg;
  excov::sim::WorldGrid world;
  std::vector<std::uint64_t> image;  // the bytes of a table built in memory
  excov::Tables tables;
  excov::Lattice table_lattice;
  excov::KeyBox volume;
  excov::sim::TruthLattice lattice;

 private:
  static excov::gen::Config load_config_with_planner(RunArgs& a) {
    auto cfg = excov::gen::load_config(a.config_path);
    apply_planner_config(a, cfg.planner);
    return cfg;
  }
  static std::uint32_t voxel_um(const excov::gen::Config& c) { return static_cast<std::uint32_t>(std::llround(c.voxel_size * 1e6)); }
  // The body must fit at the start and be able to move; a default start
  // that does not is moved to the nearest place that does, a requested one
  // is an error.
  void place_start(const RunArgs& a) {
    excov::sim::WorldGrid& w = world;
    if (lattice.can_start_at(w.start)) return;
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
    const auto moved = a.world.start.empty() ? lattice.nearest_start(w.start) : std::nullopt;
    if (!moved) throw excov::sim::StartError(why + (a.world.start.empty() ? " nor anywhere at that height" : "") + "; choose another with --start x y z");
    if (!a.quiet) std::cerr << "excov-sim: " << why << "; starting at " << where(*moved) << " instead\n";
    w.start = *moved;
  }
};

// The run's planner settings (the config's planner section, then the
// command line) for planner `name` and `seed`.
excov::PlannerSettings planner_settings(const RunArgs& a, const RunSetup& s, const std::string& name, std::uint32_t seed) {
  excov::PlannerSettings ps;
  ps.exploration = a.planner;
  ps.volume = s.volume;
  ps.seed = seed;
  ps.trace = true;
  auto& po = ps.exploration;
  po.cache_gains = !a.no_gain_cache;
  po.cache_edges = !a.no_edge_cache;
  po.cache_frontier = !a.no_frontier_cache;
  po.bound_gains = !a.no_gain_bound;
  po.dense_labels = !a.no_dense_labels;
  if (name == "coverage" && a.solver == "cbc") po.coverage.solver = excov::sim::cbc_solver(a.time_limit_s), po.coverage.solver_name = "cbc";
  if (!a.instances_dir.empty()) {
    std::filesystem::create_directories(a.instances_dir);
    // The planner copies its options each replan: the count lives outside.
    po.coverage.record = [dir = a.instances_dir, n = std::make_shared<std::size_t>(0)](const excov::OrienteeringProblem& p) {
      char file[32];
      std::snprintf(file, sizeof file, "/instance-%05zu.op", (*n)++);
      excov::tools::write_file(dir + file, excov::write_orienteering(p));
    };
  }
  return ps;
}

// The pilot named `name`: the scripted random walk, or a planner of the
// registry with the run's settings and `seed`.
std::unique_ptr<excov::sim::Pilot> make_pilot(const RunArgs& a, const RunSetup& s, const std::string& name, std::uint32_t seed) {
  if (name == "random") return std::make_unique<excov::sim::RandomWalkPilot>(s.lattice, seed);
  if (name == "oracle") {
    const excov::sim::CoverageMetric metric(s.lattice.truth(), s.cfg);
    excov::sim::OracleOptions oo;
    oo.threads = a.ro.threads;
    oo.min_new_faces = a.oracle_min_new_faces;
    oo.tour.iterations = a.oracle_rounds;
    excov::tools::ProgressReporter reporter("excov-sim: oracle", !a.quiet);
    oo.progress = [&reporter](const std::string& stage, std::size_t done, std::size_t total) {
      const std::string what = stage == "covering" ? std::to_string(done) + " faces covered"
                                                   : stage + ": " + std::to_string(done) + " / " + std::to_string(total);
      reporter.report(total ? static_cast<double>(done) / static_cast<double>(total) : -1, what);
    };
    auto plan = excov::sim::plan_oracle(s.lattice, s.cfg, metric, oo);
    char b[256];
    std::snprintf(b, sizeof b, "%zu views over %zu faces, tour %.1f s of flight (%zu candidates, %zu renders; %.0f + %.0f + %.0f s)",
                  plan.views.size(), plan.claimed.size(), plan.tour_ms / 1000, plan.candidates, plan.renders, plan.cover_s,
                  plan.distances_s, plan.order_s);
    reporter.done(b);
    return std::make_unique<excov::sim::OraclePilot>(s.lattice, std::move(plan));
  }
  const excov::PlannerInfo* info = excov::find_planner(name);
  if (!info) throw excov::tools::UsageError("--planner: no planner named '" + name + "'");
  auto pp = std::make_unique<excov::sim::PlannerPilot>(name, info->make(s.table_lattice, planner_settings(a, s, name, seed)), s.volume);
  pp->set_picture_replan(a.trace_replan);
  return pp;
}

// A finished run's files in `dir`; returns their names for the message.
std::string write_run_outputs(const RunSetup& s, const excov::sim::RunReport& rep, const excov::sim::Pilot& pilot, const std::string& dir) {
  excov::tools::write_file(dir + "/report.json", excov::sim::to_json(rep));
  excov::tools::write_file(dir + "/steps.csv", excov::sim::to_csv(rep));
  excov::tools::write_file(dir + "/replans.csv", excov::sim::to_replans_csv(rep));
  excov::tools::write_file(dir + "/run.csv", excov::sim::to_run_csv(rep));
  excov::sim::write_observed_faces(rep, dir + "/observed-faces.bin");
  std::vector<excov::VoxelKey> flown;
  for (const auto& st : rep.steps) flown.push_back(st.position);
  excov::sim::write_path_png(s.world, flown, rep.path_m, rep.flight_s, dir + "/path.png");
  std::string files = "report.json, steps.csv, replans.csv, run.csv, observed-faces.bin, coverage.png, path.png";
  if (const auto* op = dynamic_cast<const excov::sim::OraclePilot*>(&pilot)) {
    excov::tools::write_file(dir + "/oracle.json", excov::sim::to_json(op->plan()));
    files += ", oracle.json";
  }
  if (const auto* pp = dynamic_cast<const excov::sim::PlannerPilot*>(&pilot); pp && pp->traced_map()) {
    const auto& tr = pp->traced();
    excov::sim::write_candidates_png(*pp->traced_map(), tr, dir + "/candidates.png");
    files += ", candidates.png";
    if (!tr.coverage.path.empty() && tr.goal) {  // a coverage path was planned
      excov::sim::write_coverage_path_png(*pp->traced_map(), tr, s.table_lattice, dir + "/coverage-path.png");
      files += ", coverage-path.png";
    }
  }
  return files;
}

// The upper bound's progress (progress.hpp: in place on a terminal, a line
// every 10 s elsewhere); `reporter` must outlive the bound's computation.
excov::sim::BoundProgress bound_progress(excov::tools::ProgressReporter& reporter) {
  return [&reporter](std::size_t done, std::size_t total) {
    const std::string what = std::to_string(done) + " / " + std::to_string(total) + " lattice states rendered";
    if (done == total) reporter.done(what);
    else reporter.report(total ? static_cast<double>(done) / static_cast<double>(total) : -1, what);
  };
}

// Flies the pilot `name` with `seed`, writes the run's files into `dir`
// and says so, and reports a broken invariant: what `explore` does once and
// each of `table`'s runs does in its process. `after_run` is called between
// the flight and the files (explore ends its progress line there).
excov::sim::RunReport fly(const RunArgs& a, const RunSetup& s, const excov::sim::RunOptions& ro, const std::string& name,
                          const std::string& dir, const std::function<void()>& after_run = {}) {
  const auto pilot = make_pilot(a, s, name, ro.seed);
  auto rep = excov::sim::run_pilot(s.lattice, s.cfg, ro, *pilot, dir + "/coverage.png");
  if (after_run) after_run();
  const std::string files = write_run_outputs(s, rep, *pilot, dir);
  std::cerr << "excov-sim: " << rep.pilot << " stopped after " << rep.steps.size() << " states (" << rep.stop_reason << "); wrote "
            << dir << "/" << files << "\n";
  // Invariants of any run: a failed one is a bug, reported as such.
  if (rep.collisions) std::cerr << "excov-sim: " << rep.collisions << " executed moves collided with the truth\n";
  if (rep.observed_outside_bound)
    std::cerr << "excov-sim: " << rep.observed_outside_bound << " observed faces are outside the upper bound\n";
  return rep;
}
int invariant_exit(const excov::sim::RunReport& rep) { return rep.collisions == 0 && rep.observed_outside_bound == 0 ? 0 : 1; }

int do_run(RunArgs& a) {
  RunSetup s(a);
  std::filesystem::create_directories(a.out_dir);
  auto& ro = a.ro;
  ro.snapshot_dir = a.out_dir;
  ro.bound = !a.no_bound;
  ro.bound_cache = a.bound_cache;
  excov::tools::ProgressReporter bound_reporter("excov-sim: upper bound", !a.quiet), run_reporter("excov-sim", !a.quiet);
  ro.bound_progress = bound_progress(bound_reporter);
  ro.progress = [&run_reporter](const excov::sim::RunProgress& p) {
    char b[160];
    std::snprintf(b, sizeof b, "%zu states, %.1f m, %.0f s of flight, %.1f %% of exposed faces observed, %zu replans", p.states,
                  p.path_m, p.flight_s, p.observed_percent, p.replans);
    run_reporter.report(-1, b);
  };
  const auto rep = fly(a, s, ro, a.pilot, a.out_dir, [&run_reporter] { run_reporter.done("flown"); });
  std::cout << excov::sim::to_json(rep);
  return invariant_exit(rep);
}
// `table`: the experiment (experiment_table.hpp) with the run's settings,
// each job flown by fly() in its process.
int do_table(RunArgs& a, const TableArgs& t, const std::string& command_line) {
  RunSetup s(a);
  excov::sim::TableSpec spec;
  spec.out_dir = a.out_dir;
  spec.planners = t.planners;
  spec.runs = t.runs;
  spec.jobs = t.jobs;
  spec.first_seed = a.ro.seed;
  for (const auto& p : spec.planners)
    if (!excov::sim::seed_changes_run(p, a.ro.noise)) spec.seedless.push_back(p);
  excov::sim::TableSettings settings;
  settings.config_path = a.config_path;
  settings.noise = a.ro.noise;
  settings.depth_step = a.ro.depth_step;
  settings.step_limit = a.ro.steps;
  settings.bound = !a.no_bound;
  settings.planner = a.planner;
  settings.solver = a.solver;
  settings.time_limit_s = a.time_limit_s;
  settings.command_line = command_line;
  const std::string bound_cache = a.bound_cache.empty() ? spec.out_dir + "/bound.cache" : a.bound_cache;
  auto run_one = [&](const excov::sim::TableJob& job, const std::string& dir) {
    excov::sim::RunOptions ro = a.ro;
    ro.seed = job.seed;
    ro.threads = spec.jobs > 1 ? 1 : a.ro.threads;  // one core per process
    ro.bound = !a.no_bound;
    ro.bound_cache = bound_cache;
    ro.snapshot_dir = dir;
    return invariant_exit(fly(a, s, ro, job.planner, dir));
  };
  std::size_t collisions = 0;
  std::cout << excov::sim::run_experiment(spec, settings, s.lattice, s.cfg, a.ro.threads, bound_cache, a.quiet, run_one, collisions);
  if (collisions) std::cerr << "excov-sim: " << collisions << " executed moves collided with the truth\n";
  return collisions == 0 ? 0 : 1;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"excov-sim: simulated exploration and coverage (worlds, depth camera, mapping, metric)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "excov-sim " EXCOV_VERSION);
  app.footer("Exit codes: 0 ok, 1 a run broke an invariant (a collision, or a face observed outside the upper bound), 2 usage, "
             "3 I/O error (a file missing, unreadable or not writable), 4 invalid input (config, world, table or bound file, start, "
             "or a world over --max-memory).");

  auto* world = app.add_subcommand("world", "build or load a world and draw it (top view PNG, PLY)");
  std::string png, ply;
  WorldArgs world_args;
  double voxel = 0.1;
  auto* world_load = world->add_option("--load", world_args.load,
                                       "world file made by others: .bt, .ot, .pcd, .ply, .stl or .obj; or a procedural world: " +
                                           excov::sim::procedural_world_names() + " (default: office)");
  world->add_option("--world", world_args.load, "world file (as --load), or a procedural world (as explore and table)")
      ->excludes(world_load);
  world->add_option("--seed", world_args.seed, "a procedural world's seed")->capture_default_str();
  world->add_option("--voxel", voxel, "voxel size, metres, 0.001 to 10")
      ->capture_default_str()
      ->check(excov::tools::finite_number())
      ->check(CLI::Range(0.001, 10.0));
  add_world_options(world, world_args);
  world->add_option("--out", png, "top view PNG to write")->required()->check(excov::tools::extension(".png"));
  world->add_option("--ply", ply, "also write the occupied voxel centres as an ASCII PLY")->check(excov::tools::extension(".ply"));
  bool world_json = false, world_quiet = false;
  world->add_flag("--json", world_json, "print the world's summary as JSON");
  world->add_flag("--quiet", world_quiet, "print nothing");

  RunArgs run_args, explore_args, oracle_args;
  add_run_command(app, "run", "fly a pilot through a world (default: the scripted random walk): metrics, CSV, picture", "random",
                  200, run_args);
  add_run_command(app, "explore",
                  "explore a world with a planner until it stops by itself (frontier, gain or coverage: the paper's three; nbv and tour: ours; --planner)",
                  "coverage", 0, explore_args);
  add_run_command(app, "oracle",
                  "fly the known-map reference: views that together see every observable face (a greedy set cover on the "
                  "truth), ordered as one tour by lattice flight time (docs/sim.md, \"The oracle\")",
                  "oracle", 0, oracle_args);

  RunArgs table_args;
  TableArgs table;
  add_run_command(app, "table",
                  "the paper's Table I: seeded runs of several planners, in parallel processes, resumable; results.md, "
                  "results.csv and pictures",
                  "coverage", 0, table_args, &table);
  table_args.out_dir = "out/table";
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : excov::tools::kExitUsage;
  }
  for (RunArgs* a : {&run_args, &explore_args, &oracle_args})
    if (a->cmd->parsed()) return guarded([&] { return do_run(*a); });
  if (table_args.cmd->parsed()) {
    std::string line = "excov-sim";
    for (int i = 1; i < argc; ++i) line += std::string(" ") + argv[i];
    return guarded([&] { return do_table(table_args, table, line); });
  }
  return guarded([&] {
    const auto um = static_cast<std::uint32_t>(std::llround(voxel * 1e6));
    const excov::sim::WorldGrid w = make_world(world_args, um, world_quiet || world_json);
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
