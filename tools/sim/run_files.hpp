// The files of a finished run that `excov-sim table` reads back: run.csv
// (the report's scalars, one row) and observed-faces.bin (the metric's
// observed faces). One writer and one reader each, here, so the two never
// drift apart. report.json stays the file for people and scripts.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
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
  double flight_s = 0;       // RunReport::flight_s
  double plan_total_ms = 0;  // the planner's compute time over the run
  double run_s = 0;          // the whole run's wall time: rendering, mapping, metric and planning
  [[nodiscard]] double observed_percent() const { return exposed_faces ? 100.0 * observed_faces / exposed_faces : 0; }
  [[nodiscard]] double observed_of_observable_percent() const {
    return observable_faces ? 100.0 * observed_in_bound / observable_faces : 0;
  }
};

// A CSV file as excov-sim writes them (run.csv, steps.csv, replans.csv): a
// header of column names, then rows; a field in double quotes may hold
// commas and doubled quotes. Readers find columns by name, so a column added
// later moves nothing for them. Every error names the file, and the line
// and column where there is one.
class CsvTable {
 public:
  // Throws std::runtime_error when there is no header or a row has another
  // number of fields than it.
  static CsvTable parse(const std::string& text, const std::string& file);
  static CsvTable read(const std::string& path);  // read_text_file, then parse

  // The index of column `name`; throws naming the file and the column.
  [[nodiscard]] std::size_t column(const std::string& name) const;
  [[nodiscard]] std::size_t rows() const { return rows_.size(); }
  [[nodiscard]] const std::string& cell(std::size_t row, std::size_t col) const { return rows_[row][col]; }
  // The cell as a finite number, or as a non-negative integer; throws naming
  // the file, the line, the column and the text.
  [[nodiscard]] double number(std::size_t row, std::size_t col) const;
  [[nodiscard]] std::size_t count(std::size_t row, std::size_t col) const;
  // The column's non-empty cells as numbers.
  [[nodiscard]] std::vector<double> numbers(const std::string& name) const;
  // The rows where both columns hold a value, as (x, y) numbers.
  [[nodiscard]] std::vector<std::pair<double, double>> pairs(const std::string& x, const std::string& y) const;

 private:
  std::string file_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

std::string to_run_csv(const RunReport& r);
// Throws std::runtime_error naming `file` and the field when the text is not
// what to_run_csv writes (a missing column, a field that is not a number).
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
