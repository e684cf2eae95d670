// A run through a world: a pilot (pilot.hpp: the scripted random walk or a
// planner) picks lattice moves (the config's motion primitives), every
// executed state is collision-checked against the ground truth with the
// primitive's swath, rendered, integrated into the runtime's VoxelMap and
// scored by the independent coverage metric. The run ends when the pilot
// stops or after `steps` moves.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "config.hpp"
#include "observable_bound.hpp"
#include "pilot.hpp"
#include "truth_lattice.hpp"
#include "world_grid.hpp"

namespace excov::sim {

// What a progress line shows, after each state.
struct RunProgress {
  std::size_t states = 0, replans = 0;
  double path_m = 0, flight_s = 0, observed_percent = 0;
};

struct RunOptions {
  // Most moves flown; 0: the safety limit auto_step_limit() (a planner
  // usually stops by itself long before either).
  std::size_t steps = 200;
  std::uint32_t seed = 1;
  bool noise = false;
  // The depth camera measures every this-many-th pixel row and column
  // (DepthCamera's pixel_step; 1: every pixel). The metric is unaffected.
  int depth_step = 1;
  unsigned threads = 2;
  // Every this many states (0: never), write the depth image and a slice of
  // the map at the MAV's height as PNGs into `snapshot_dir`.
  std::size_t snapshot_every = 0;
  std::string snapshot_dir;
  // The observable-faces upper bound (renders every reachable lattice state
  // once): computed unless `bound` is false, reused from / saved to
  // `bound_cache` when that is set.
  bool bound = true;
  std::string bound_cache;
  BoundProgress bound_progress;
  std::function<void(const RunProgress&)> progress;  // optional, after each state
};

struct RunStep {
  VoxelKey position;
  int yaw;
  double path_m;
  // Flight time so far: the sum of the flown primitives' cost_ms (moves at
  // the configured speed, turns in place at the yaw rate), in seconds.
  double flight_s;
  std::size_t faces_observed;
  double render_ms, integrate_ms, metric_ms;
};

struct RunReport {
  std::string world, pilot;
  std::string stop_reason;        // why the pilot stopped, or which step limit it hit
  std::size_t step_limit = 0;     // the most moves the run could fly
  bool step_limit_auto = false;   // step_limit is auto_step_limit() (no --steps)
  std::size_t replans = 0;
  std::vector<ReplanTiming> timings;  // where each replan's time went
  std::size_t scratch_bytes = 0;      // the planner's working memory at the end
  std::size_t peak_rss_bytes = 0;     // the process's peak resident memory at the end (world, bound, map, planner)
  std::size_t gain_queries = 0;       // I(s) evaluated by the planner
  std::size_t gain_lookups = 0;       // I(s) taken from its cache instead
  std::size_t gain_skipped = 0;       // candidates its bound on I(s) ruled out
  std::uint64_t world_fingerprint = 0;  // WorldGrid::fingerprint()
  std::uint64_t config_signature = 0;
  std::uint32_t seed = 0;
  int depth_step = 1;             // RunOptions::depth_step of the run
  std::size_t exposed_faces = 0, observed_faces = 0;
  double observed_percent = 0;
  double known_free_percent = 0;  // reachable free truth voxels the map knows as free
  // The upper bound: exposed faces observable from some reachable lattice
  // state (0 states when not computed), and observed faces outside it (must
  // be 0: a run flies lattice states only).
  std::size_t reachable_states = 0, observable_faces = 0, observed_outside_bound = 0;
  double observable_percent = 0;
  double path_m = 0;
  double flight_s = 0;            // RunStep::flight_s at the last state
  std::size_t collisions = 0;     // executed moves whose swath hit truth geometry (must be 0)
  std::vector<RunStep> steps;
  std::vector<std::size_t> replan_steps;          // per replan, the step (index into steps) it was made at
  std::vector<std::uint64_t> observed_face_keys;  // CoverageMetric::key()s of the observed faces, ascending
  double run_s = 0;                               // wall time of the whole run
};

// The safety limit on a run's moves when none is given: kAutoStepsPerPosition
// moves per lattice position the MAV can reach in the flight volume (at
// its start's height when no primitive climbs). It scales with the world,
// and a planner that stops by itself never meets it.
inline constexpr std::size_t kAutoStepsPerPosition = 4;
std::size_t auto_step_limit(const TruthLattice& lattice);

// Flies `pilot` through the lattice's world from its start (yaw 0); the
// lattice's flight volume bounds the upper bound's states.
RunReport run_pilot(const TruthLattice& lattice, const gen::Config& config, const RunOptions& options, Pilot& pilot,
                    const std::string& picture_path = "");

// Random-walk pilot: at each state, a uniformly chosen collision-free move
// (by the truth: it is a test pilot) that stays in the flight volume,
// preferring straight moves.
RunReport run_random_walk(const TruthLattice& lattice, const gen::Config& config, const RunOptions& options,
                          const std::string& picture_path = "");

std::string to_json(const RunReport& r);
// steps.csv: one line per state (RunStep). Readers find columns by name.
inline constexpr const char* kStepsCsvHeader =
    "step,x,y,z,yaw,path_m,flight_s,faces_observed,render_ms,integrate_ms,metric_ms";
std::string to_csv(const RunReport& r);
// One line per replan: where its time went, whose route it flew, and the
// goal selection's work (states settled, candidates, I(s) evaluated, cached,
// ruled out by the bound), the part of goal_ms choosing a far goal, the
// I(s) evaluations that stopped at their floor (of gain_queries), and for
// the tour planner the part of goal_ms ordering its goals and how many. Its
// header:
inline constexpr const char* kReplansCsvHeader =
    "replan,goal_ms,sampling_ms,weights_ms,costs_ms,solve_ms,total_ms,solver,step,finish_ms,settled,candidates,gain_queries,"
    "gain_lookups,gain_skipped,far_ms,gain_floored,tour_ms,tour_goals";
std::string to_replans_csv(const RunReport& r);

}  // namespace excov::sim
