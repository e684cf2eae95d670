// The files of a finished run that `excov-sim table` reads back: run.csv
// (the report's scalars, one row) and observed-faces.bin (the metric's
// observed faces). One writer and one reader each, here, so the two never
// drift apart. report.json stays the file for people and scripts.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pilot_run.hpp"

namespace excov::sim {

// One run's figures, as the table aggregates them.
struct RunSummary {
  std::string world, pilot, stop_reason;
  std::uint32_t seed = 0;
  std::size_t states = 0, exposed_faces = 0, observed_faces = 0;
  std::size_t observable_faces = 0;   // 0: the bound was not computed
  std::size_t observed_in_bound = 0;  // observed faces that are observable (all of them, in a valid run)
  std::size_t collisions = 0, replans = 0;
  double path_m = 0, known_free_percent = 0;
  double plan_total_ms = 0;  // the planner's compute time over the run
  double run_s = 0;          // the whole run's wall time: rendering, mapping, metric and planning
  [[nodiscard]] double observed_percent() const { return exposed_faces ? 100.0 * observed_faces / exposed_faces : 0; }
  [[nodiscard]] double observed_of_observable_percent() const {
    return observable_faces ? 100.0 * observed_in_bound / observable_faces : 0;
  }
};

std::string to_run_csv(const RunReport& r);
// Throws std::runtime_error naming `file` and the field when the text is not
// what to_run_csv writes.
RunSummary parse_run_csv(const std::string& text, const std::string& file);

// observed-faces.bin: "EXCOVOF1", a little-endian uint64 count, then that
// many CoverageMetric::key()s, ascending.
void write_observed_faces(const RunReport& r, const std::string& path);
std::vector<std::uint64_t> read_observed_faces(const std::string& path);

// The flown states' voxels, from a steps.csv (pilot_run.hpp's to_csv).
std::vector<VoxelKey> read_steps_positions(const std::string& path);

// The whole file, or std::runtime_error naming it.
std::string read_text_file(const std::string& path);

}  // namespace excov::sim
