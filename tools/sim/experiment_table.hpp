// `excov-sim table`: the paper's Table I on our worlds. Seeded runs of each
// planner from the same start, each until it stops by itself, in forked
// processes over the cores; then per planner the mean and standard deviation
// of what the runs measured, written as results.csv, results.md and
// pictures. A run's files go to DIR/runs/PLANNER-SEED.partial and are
// renamed to DIR/runs/PLANNER-SEED when it ends, so an interrupted table is
// resumed by running the same command again: finished runs are kept,
// partial ones are run again.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "config.hpp"
#include "excov/planner/exploration_planner.hpp"
#include "run_files.hpp"
#include "truth_lattice.hpp"

namespace excov::sim {

struct TableSpec {
  std::string out_dir;
  std::vector<std::string> planners;
  std::size_t runs = 10;
  std::uint32_t first_seed = 1;  // run k has seed first_seed + k
  unsigned jobs = 2;             // processes at once
  // Planners whose run no seed changes (see seed_changes_run): flown once,
  // with first_seed, instead of `runs` copies of the same run.
  std::vector<std::string> seedless;
};

// Whether the seed changes a run of `planner`: it does for the random walk,
// for the planners of the registry that draw random numbers
// (PlannerInfo::draws_random), and for every planner with depth noise; it
// never does for the oracle (oracle.hpp), which flies the truth.
bool seed_changes_run(const std::string& planner, bool depth_noise);

struct TableJob {
  std::string planner;
  std::uint32_t seed = 0;
  [[nodiscard]] std::string name() const { return planner + "-" + std::to_string(seed); }
};

// The runs of the table, planner by planner: `runs` seeds each, one for
// the seedless planners.
std::vector<TableJob> table_jobs(const TableSpec& spec);
// DIR/runs/NAME: the finished run's folder.
std::string job_dir(const TableSpec& spec, const TableJob& job);

// What a table's runs depend on, one "name: value" per line (world, config,
// flight volume, depth, planner options, commit: the caller writes them).
// DIR/table-settings.txt keeps the settings of the runs in DIR/runs: the
// first call writes it; a later call with other settings, or a DIR with
// runs and no settings file, throws tools::InputError naming the file
// and the first line that differs, before any run starts, so a resumed
// table never mixes runs of different settings or binaries.
void check_table_settings(const TableSpec& spec, const std::string& settings);

// Runs every job whose folder does not exist yet, each in a child process
// (fork: the parent's world, tables and bound are shared, not rebuilt) that
// calls `run_one(job, dir)` with its output folder and its stdout and
// stderr going to dir/log.txt. run_one returns the exit code: 0, or 1 when
// the run broke an invariant (both keep the run), anything else is a failure:
// no new runs start, and std::runtime_error names the run and its log.
// `done(job, finished, total)` is called in the parent as each run ends.
// Returns how many runs were already there.
// `waiting(finished, total, running)` is called in the parent about once a
// second while runs are under way (progress for a log).
std::size_t run_table_jobs(const TableSpec& spec, const std::function<int(const TableJob&, const std::string&)>& run_one,
                           const std::function<void(const TableJob&, std::size_t, std::size_t)>& done,
                           const std::function<void(std::size_t, std::size_t, std::size_t)>& waiting = {});

// Per planner, what its runs measured.
struct PlannerResult {
  std::string planner;
  std::vector<RunSummary> runs;
  std::vector<double> replan_ms;  // every replan's time over all runs
  // The first run's (flight_s, faces_observed) at each state (steps.csv):
  // for the oracle, how long it took to see as many faces as another run.
  std::vector<std::pair<double, double>> curve;
  [[nodiscard]] std::size_t collisions() const;
};

// The flight time at which `curve` (PlannerResult::curve) first reaches
// `faces`, or its last flight time when it never does.
double flight_to_reach(const std::vector<std::pair<double, double>>& curve, double faces);

// Reads every run's run.csv and replans.csv; throws naming the file when
// one is missing or malformed.
std::vector<PlannerResult> read_table_results(const TableSpec& spec);

// The table as text: the header and a row per planner. results.csv holds
// it with machine column names (path_m_mean, path_m_std, ...);
// results_display gives what people read in results.md and the HTML report:
// human headers with units, and "mean ± sd" in one cell, the same numbers.
struct ResultsTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  // The cell of `row` in the column named `name`; throws std::logic_error
  // for a name the header lacks.
  [[nodiscard]] const std::string& cell(const std::vector<std::string>& row, const std::string& name) const;
};
// With the oracle among the results, each planner's flight time also as a
// ratio to the oracle's: to the time the oracle took to observe as many
// faces as the run did (oracle_ratio), and to its whole tour
// (oracle_full_ratio); means over the runs.
ResultsTable results_table(const std::vector<PlannerResult>& results);
ResultsTable results_display(const ResultsTable& csv);
std::string to_csv(const ResultsTable& t);

// The pictures, into spec.out_dir: paths.png (run 1 of each planner over
// the world's slice at flight height, paper Fig. 6), coverage-maps.png
// (frontier's and coverage's final coverage, Fig. 7, when both ran),
// coverage-vs-length.png and planning-time.png (one curve per run).
// Returns their file names, with captions.
std::vector<std::pair<std::string, std::string>> write_table_pictures(const TableSpec& spec,
                                                                      const std::vector<PlannerResult>& results);

// results.md: the display table, the paper's Table I beside it, why runs stopped,
// `about` (world, commands, config, seeds, commit, the metric's definition:
// given by the caller) and the pictures.
std::string results_markdown(const ResultsTable& display, const std::vector<PlannerResult>& results, const std::string& about,
                             const std::vector<std::pair<std::string, std::string>>& pictures);

// What a table's runs depend on beyond the planners and seeds (the lines of
// table-settings.txt) and what its report says of them, filled by the
// caller from its config and options.
struct TableSettings {
  std::string config_path;
  bool noise = false;
  int depth_step = 1;
  std::size_t step_limit = 0;  // --steps; 0: the safety limit
  bool bound = true;           // the upper bound is computed
  PlannerOptions planner;
  std::string solver = "heuristic";
  double time_limit_s = 3;
  std::string command_line;  // the command as typed, for the report
};

// The whole experiment on `lattice`'s world: checks (or writes) the
// table's settings, computes the upper bound once (on `threads`, cached in
// `bound_cache`) when settings.bound, runs every job not kept from before
// through run_one (run_table_jobs), then writes results.csv, results.md
// (results_markdown: the world, config, seeds, commit, command and the
// metric's definition), the pictures and index.html (the table, the
// pictures, the world in 3D with each planner's first path and the faces
// coverage's first run observed). Progress and what was written go to
// stderr unless `quiet`; results.csv's text is returned, and the executed
// moves that collided are added to `collisions`.
std::string run_experiment(const TableSpec& spec, const TableSettings& settings, const TruthLattice& lattice,
                           const gen::Config& config, unsigned threads, const std::string& bound_cache, bool quiet,
                           const std::function<int(const TableJob&, const std::string&)>& run_one, std::size_t& collisions);

}  // namespace excov::sim
