// The experiment table's aggregation (experiment_table.hpp, results_table):
// the cells of results.csv, results.md and the HTML report, worked out by
// hand from a few runs' figures; and a planner whose runs had no upper bound
// (--no-bound) gets empty cells for the share of observable faces, not 0.
// And the run files the table reads back: run.csv round trips through its
// writer and reader, every CSV is read by column name, and each malformed
// file is an error naming the file, the line and the column.
#include <gtest/gtest.h>

#include <algorithm>

#include "experiment_table.hpp"
#include "run_files.hpp"

using excov::sim::PlannerResult;
using excov::sim::RunSummary;

namespace {
RunSummary run(double path_m, std::size_t observed, std::size_t observable, std::size_t in_bound, double known) {
  RunSummary r;
  r.path_m = path_m;
  r.flight_s = 3 * path_m;
  r.exposed_faces = 200;
  r.observed_faces = observed;
  r.observable_faces = observable;
  r.observed_in_bound = in_bound;
  r.known_free_percent = known;
  r.replans = 4;
  r.plan_total_ms = 3000;
  r.run_s = 10;
  return r;
}
}  // namespace

TEST(ResultsTable, CellsAreTheRunsMeansAndSpreadsAndEmptyWithoutTheBound) {
  PlannerResult with_bound{"coverage", {run(10, 100, 150, 90, 50), run(14, 120, 150, 120, 60)}, {1, 2, 3}, {}};
  PlannerResult no_bound{"nbv", {run(20, 80, 0, 0, 40)}, {5}, {}};
  const auto t = excov::sim::results_table({with_bound, no_bound});
  ASSERT_EQ(t.rows.size(), 2u);
  const auto& c = t.rows[0];
  const auto at = [&](const std::vector<std::string>& row, const char* name) { return t.cell(row, name); };
  EXPECT_EQ(at(c, "runs"), "2");
  EXPECT_EQ(at(c, "path_m_mean"), "12.0");  // path: (10 + 14) / 2
  EXPECT_EQ(at(c, "path_m_std"), "2.8");    // sample sd: sqrt(2^2 + 2^2) = 2.83
  EXPECT_EQ(at(c, "flight_s_mean"), "36.0");  // flight: (30 + 42) / 2
  EXPECT_EQ(at(c, "flight_s_std"), "8.5");    // sqrt(6^2 + 6^2) = 8.49
  EXPECT_EQ(at(c, "exposed_pct_mean"), "55.0");  // exposed: 100 / 200 and 120 / 200
  EXPECT_EQ(at(c, "exposed_pct_std"), "7.1");    // sqrt(5^2 + 5^2) = 7.07
  EXPECT_EQ(at(c, "observable_pct_mean"), "70.0");  // observable: 90 / 150 and 120 / 150
  EXPECT_EQ(at(c, "observable_pct_std"), "14.1");   // sqrt(10^2 + 10^2) = 14.14
  EXPECT_EQ(at(c, "known_free_pct_mean"), "55.0");  // known free: 50 and 60
  const auto& n = t.rows[1];
  EXPECT_EQ(at(n, "exposed_pct_mean"), "40.0");
  EXPECT_EQ(at(n, "exposed_pct_std"), "");  // one run: no spread
  EXPECT_EQ(at(n, "observable_pct_mean"), "") << "no bound: not 0 % of observable";
  EXPECT_EQ(at(n, "observable_pct_std"), "");
  EXPECT_THROW((void)at(n, "no_such_column"), std::logic_error);
  // What people read: human headers, the mean and spread in one cell.
  const auto d = excov::sim::results_display(t);
  EXPECT_EQ(d.header[2], "path length (m)");
  EXPECT_EQ(d.cell(d.rows[0], "path length (m)"), "12.0 ± 2.8");
  EXPECT_EQ(d.cell(d.rows[0], "flight time (s)"), "36.0 ± 8.5");
  EXPECT_EQ(d.cell(d.rows[0], "% observable faces observed"), "70.0 ± 14.1");
  EXPECT_EQ(d.cell(d.rows[1], "% exposed faces observed"), "40.0");
  const std::string md = excov::sim::results_markdown(excov::sim::results_display(t), {with_bound, no_bound}, "about", {});
  EXPECT_NE(md.find("| nbv | 1 | 20.0 | 60.0 | 40.0 |  | 40.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("the upper bound was not computed"), std::string::npos);
  const std::string both = excov::sim::results_markdown(excov::sim::results_display(excov::sim::results_table({with_bound})), {with_bound}, "about", {});
  EXPECT_EQ(both.find("the upper bound was not computed"), std::string::npos);
}

TEST(ResultsTable, RatiosToTheOracleAtTheSameFacesAndToItsWholeTour) {
  // The oracle saw 100 faces at 10 s, 150 at 20 s, 180 at 40 s (its whole tour).
  PlannerResult oracle{"oracle", {run(20, 180, 200, 180, 100)}, {}, {{0, 0}, {10, 100}, {20, 150}, {40, 180}}};
  oracle.runs[0].flight_s = 40;
  PlannerResult coverage{"coverage", {run(10, 150, 200, 150, 90), run(20, 190, 200, 190, 95)}, {1}, {}};
  coverage.runs[0].flight_s = 30, coverage.runs[1].flight_s = 80;
  EXPECT_EQ(excov::sim::flight_to_reach(oracle.curve, 120), 20);
  EXPECT_EQ(excov::sim::flight_to_reach(oracle.curve, 100), 10);
  EXPECT_EQ(excov::sim::flight_to_reach(oracle.curve, 190), 40) << "never reached: its whole tour";
  const auto t = excov::sim::results_table({coverage, oracle});
  // 150 faces: the oracle at 20 s, 30 / 20 = 1.5; 190: never, 80 / 40 = 2; mean 1.75.
  EXPECT_EQ(t.cell(t.rows[0], "oracle_ratio_mean"), "1.75");
  EXPECT_EQ(t.cell(t.rows[0], "oracle_full_ratio"), "1.38");  // (30 + 80) / 2 / 40 = 1.375
  EXPECT_EQ(t.cell(t.rows[1], "oracle_ratio_mean"), "1.00");
  const auto d = excov::sim::results_display(t);
  EXPECT_EQ(d.cell(d.rows[0], "flight / oracle's to the same faces"), "1.75");
  // Without the oracle the two columns are empty, and people do not see them.
  const auto no = excov::sim::results_display(excov::sim::results_table({coverage}));
  EXPECT_EQ(std::find(no.header.begin(), no.header.end(), "flight / oracle's whole tour"), no.header.end());
}

TEST(RunFiles, RunCsvRoundTripsEveryFieldQuotesAndCommasIncluded) {
  excov::sim::RunReport r;
  r.world = "office, \"big\"";
  r.pilot = "coverage";
  r.seed = 7;
  r.steps.resize(3);
  r.exposed_faces = 1000;
  r.observed_faces = 900;
  r.observable_faces = 950;
  r.observed_outside_bound = 0;
  r.collisions = 0;
  r.replans = 12;
  r.path_m = 123.25;
  r.flight_s = 456.5;
  r.known_free_percent = 97.5;
  r.timings.resize(2);
  r.timings[0].total_ms = 10;
  r.timings[1].total_ms = 2.5;
  r.run_s = 60.125;
  r.stop_reason = "no goal left, \"done\"";
  const RunSummary s = excov::sim::parse_run_csv(excov::sim::to_run_csv(r), "run.csv");
  EXPECT_EQ(s.world, r.world);
  EXPECT_EQ(s.pilot, "coverage");
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.states, 3u);
  EXPECT_EQ(s.exposed_faces, 1000u);
  EXPECT_EQ(s.observed_faces, 900u);
  EXPECT_EQ(s.observable_faces, 950u);
  EXPECT_EQ(s.observed_in_bound, 900u);
  EXPECT_EQ(s.replans, 12u);
  EXPECT_EQ(s.path_m, 123.25);
  EXPECT_EQ(s.flight_s, 456.5);
  EXPECT_EQ(s.known_free_percent, 97.5);
  EXPECT_EQ(s.plan_total_ms, 12.5);
  EXPECT_EQ(s.run_s, 60.125);
  EXPECT_EQ(s.stop_reason, r.stop_reason);
}

namespace {
std::string error_of(const std::string& text) {
  try {
    (void)excov::sim::parse_run_csv(text, "runs/x/run.csv");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

TEST(RunFiles, MalformedRunCsvNamesTheFileLineAndColumn) {
  excov::sim::RunReport r;
  r.world = "w";
  r.pilot = "p";
  const std::string good = excov::sim::to_run_csv(r);
  const std::string header = good.substr(0, good.find('\n'));
  const std::string row = good.substr(good.find('\n') + 1);
  EXPECT_EQ(error_of(""), "runs/x/run.csv: empty, expected a CSV header");
  EXPECT_EQ(error_of(header + "\n"), "runs/x/run.csv: 0 rows after the header, expected 1");
  // An older run.csv, without flight_s: the column is named.
  std::string old_header = header, old_row = row;
  const auto at = old_header.find(",flight_s");
  old_header.erase(at, 9);
  const auto field = static_cast<std::size_t>(std::count(header.begin(), header.begin() + static_cast<long>(at), ',')) + 1;
  std::size_t p = 0;
  for (std::size_t k = 0; k < field; ++k) p = old_row.find(',', p) + 1;
  old_row.erase(p, old_row.find(',', p) - p + 1);
  EXPECT_EQ(error_of(old_header + "\n" + old_row), "runs/x/run.csv: no column flight_s (written by an older excov-sim?)");
  // A field that is not a number, and a row with a field too few.
  std::string bad = row;
  bad.replace(bad.find(",0,"), 3, ",x1,");
  EXPECT_NE(error_of(header + "\n" + bad).find("runs/x/run.csv: line 2, column "), std::string::npos) << error_of(header + "\n" + bad);
  EXPECT_NE(error_of(header + "\n" + bad).find(": \"x1\", expected a"), std::string::npos);
  EXPECT_EQ(error_of(header + "\n1,2\n"), "runs/x/run.csv: line 2 has 2 fields, the header 16");
}

TEST(RunFiles, CsvColumnsByNameSkipEmptyCells) {
  const auto t = excov::sim::CsvTable::parse("a,step,b\n1,,2\n3,4,5\n\n6,7,\"8\"\n", "t.csv");
  EXPECT_EQ(t.rows(), 3u);
  EXPECT_EQ(t.column("b"), 2u);
  EXPECT_EQ(t.numbers("step"), (std::vector<double>{4, 7}));
  EXPECT_EQ(t.pairs("step", "b"), (std::vector<std::pair<double, double>>{{4, 5}, {7, 8}}));
  EXPECT_EQ(t.pairs("b", "a"), (std::vector<std::pair<double, double>>{{2, 1}, {5, 3}, {8, 6}}));
  try {
    (void)t.column("c");
    ADD_FAILURE() << "no error for a missing column";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "t.csv: no column c (written by an older excov-sim?)");
  }
  const auto bad = excov::sim::CsvTable::parse("a\n1e999\n-3\n", "t.csv");
  EXPECT_THROW((void)bad.number(0, 0), std::runtime_error);  // not finite
  EXPECT_EQ(bad.number(1, 0), -3);
  EXPECT_THROW((void)bad.count(1, 0), std::runtime_error);  // negative
}
