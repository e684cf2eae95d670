// The experiment table's aggregation (experiment_table.hpp, results_table):
// the cells of results.csv, results.md and the HTML report, worked out by
// hand from a few runs' figures; and a planner whose runs had no upper bound
// (--no-bound) gets empty cells for the share of observable faces, not 0.
#include <gtest/gtest.h>

#include "experiment_table.hpp"

using excov::sim::PlannerResult;
using excov::sim::RunSummary;

namespace {
RunSummary run(double path_m, std::size_t observed, std::size_t observable, std::size_t in_bound, double known) {
  RunSummary r;
  r.path_m = path_m;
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
  PlannerResult with_bound{"coverage", {run(10, 100, 150, 90, 50), run(14, 120, 150, 120, 60)}, {1, 2, 3}};
  PlannerResult no_bound{"nbv", {run(20, 80, 0, 0, 40)}, {5}};
  const auto t = excov::sim::results_table({with_bound, no_bound});
  ASSERT_EQ(t.rows.size(), 2u);
  const auto& c = t.rows[0];
  const auto at = [&](const std::vector<std::string>& row, const char* name) { return t.cell(row, name); };
  EXPECT_EQ(at(c, "runs"), "2");
  EXPECT_EQ(at(c, "path_m_mean"), "12.0");  // path: (10 + 14) / 2
  EXPECT_EQ(at(c, "path_m_std"), "2.8");    // sample sd: sqrt(2^2 + 2^2) = 2.83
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
  EXPECT_EQ(d.cell(d.rows[0], "% observable faces observed"), "70.0 ± 14.1");
  EXPECT_EQ(d.cell(d.rows[1], "% exposed faces observed"), "40.0");
  const std::string md = excov::sim::results_markdown(excov::sim::results_display(t), {with_bound, no_bound}, "about", {});
  EXPECT_NE(md.find("| nbv | 1 | 20.0 | 40.0 |  | 40.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("the upper bound was not computed"), std::string::npos);
  const std::string both = excov::sim::results_markdown(excov::sim::results_display(excov::sim::results_table({with_bound})), {with_bound}, "about", {});
  EXPECT_EQ(both.find("the upper bound was not computed"), std::string::npos);
}
