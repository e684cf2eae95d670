// Orienteering solvers on instance files (both formats): per instance the
// score, the best known score (best_known.csv next to the file, when there
// is one), their ratio, the time and whether the route is valid; then the
// summary the docs/benchmarks.md "Orienteering" section records.
//
//   bench_orienteering FILE... [--solver heuristic|cbc] [--time-limit S] [--seed N]
//                      [--iterations N] [--repeat N] [--json]
//
// Exit codes: 0 ok, 1 a route failed route_error, 2 usage (or --solver cbc
// without CBC built in), 3 a file could not be read, 4 an invalid file, 5
// an instance is infeasible (even the cheapest start -> end path exceeds
// its budget), every route otherwise valid.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "excov/config.hpp"
#include "excov/planner/orienteering.hpp"
#include "cli_checks.hpp"
#include "json_string.hpp"
#include "tool_errors.hpp"
#if EXCOV_HAVE_CBC
#include "excov/planner/cbc_orienteering.hpp"
#endif

namespace {

namespace fs = std::filesystem;

// best_known.csv: a header naming the columns "file" and "best_known_score".
std::map<std::string, std::uint64_t> best_known_in(const fs::path& dir) {
  std::map<std::string, std::uint64_t> out;
  std::ifstream in(dir / "best_known.csv");
  std::string line;
  if (!std::getline(in, line)) return out;
  auto split = [](std::string l) {
    if (!l.empty() && l.back() == '\r') l.pop_back();
    std::vector<std::string> f;
    std::size_t b = 0;
    for (std::size_t e; (e = l.find(',', b)) != std::string::npos; b = e + 1) f.push_back(l.substr(b, e - b));
    f.push_back(l.substr(b));
    return f;
  };
  const auto head = split(line);
  const auto col = [&](const std::string& name) { return std::find(head.begin(), head.end(), name) - head.begin(); };
  const auto fc = static_cast<std::size_t>(col("file")), sc = static_cast<std::size_t>(col("best_known_score"));
  if (fc >= head.size() || sc >= head.size()) return out;
  while (std::getline(in, line)) {
    const auto f = split(line);
    if (f.size() <= std::max(fc, sc)) continue;
    try {
      out[f[fc]] = std::stoull(f[sc]);
    } catch (const std::exception&) {
    }
  }
  return out;
}

struct Row {
  std::string file;
  std::uint64_t score = 0;
  std::optional<std::uint64_t> best_known;
  double ms = 0;  // fastest of the repeats
  std::string error;  // route_error; empty: valid
  std::string extra;  // CBC: proven, bound, nodes, status
  bool proven = false;  // CBC proved the route optimal
  bool infeasible = false;  // no route within the budget exists
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_orienteering: orienteering solvers on instance files (Tsiligirides' format or excov-orienteering 1)"};
  std::vector<std::string> files;
  std::string solver = "heuristic";
  double time_limit_s = 0;
  excov::OrienteeringOptions ho;
  unsigned repeat = 1;
  bool json = false;
  std::uint32_t max_nodes = excov::kDefaultMaxOrienteeringNodes;
  app.add_option("files", files, "instance files")->required();
  app.add_option("--max-nodes", max_nodes, "refuse instances of more nodes (the cost matrix takes 8 bytes a pair)")
      ->capture_default_str()
      ->check(CLI::Range(2u, 1u << 20));
  app.add_option("--solver", solver, "heuristic (ours) or cbc (the MIP, warm-started from the heuristic)")
      ->capture_default_str()
      ->check(CLI::IsMember({"heuristic", "cbc"}));
  app.add_option("--time-limit", time_limit_s,
                 "seconds per instance, the whole solve (with cbc the heuristic's warm start included); 0: none for the "
                 "heuristic, 3 s for cbc")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber)
      ->check(excov::tools::finite_number());
  app.add_option("--seed", ho.seed, "the heuristic's seed")->capture_default_str();
  app.add_option("--iterations", ho.iterations, "the heuristic's rounds")->capture_default_str();
  app.add_option("--repeat", repeat, "solve each instance N times and report the fastest (the result is the same each time)")
      ->capture_default_str()
      ->check(CLI::Range(1u, 1000u));
  app.add_flag("--json", json, "one JSON array, an object per instance");
  app.footer("Exit codes: 0 ok, 1 a route is invalid, 2 usage, 3 I/O error, 4 invalid instance file, 5 an instance is infeasible "
             "(no route within its budget).");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : excov::tools::kExitUsage;
  }
#if !EXCOV_HAVE_CBC
  if (solver == "cbc") {
    std::fprintf(stderr, "bench_orienteering: --solver cbc: this bench_orienteering was built without CBC (install coinor-libcbc-dev and reconfigure)\n");
    return 2;
  }
#endif
  // The limit holds for the whole solve: with CBC, the warm start's time counts.
  ho.time_limit_ms = time_limit_s * 1000;

  std::map<fs::path, std::map<std::string, std::uint64_t>> known_by_dir;
  std::vector<Row> rows;
  for (const auto& file : files) {
    auto p = excov::read_orienteering(file, max_nodes);
    if (!p) {
      std::fprintf(stderr, "bench_orienteering: %s\n", p.error().message.c_str());
      return p.error().code == excov::ErrorCode::kIo ? excov::tools::kExitIo : excov::tools::kExitInvalid;
    }
    const fs::path path(file);
    const fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    if (!known_by_dir.count(dir)) known_by_dir[dir] = best_known_in(dir);
    Row row;
    row.file = path.filename().string();
    if (const auto it = known_by_dir[dir].find(row.file); it != known_by_dir[dir].end()) row.best_known = it->second;
    excov::OrienteeringRoute route;
    for (unsigned r = 0; r < repeat; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      route = excov::solve_orienteering(*p, ho);
#if EXCOV_HAVE_CBC
      if (solver == "cbc") {
        excov::CbcOptions co;
        const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        co.time_limit_s = std::max(0.05, (time_limit_s > 0 ? time_limit_s : 3) - spent);
        co.warm_start = route.nodes.empty() ? nullptr : &route;
        const auto res = excov::solve_orienteering_cbc(*p, co);
        if (!res) {
          std::fprintf(stderr, "bench_orienteering: %s: %s\n", file.c_str(), res.error().message.c_str());
          return 4;
        }
        route = res->route;
        row.proven = res->proven_optimal;
        char buf[256];
        std::snprintf(buf, sizeof buf, "\"proven_optimal\":%s,\"bound\":%.17g,\"nodes\":%zu,\"status\":%s",
                      res->proven_optimal ? "true" : "false", res->best_bound, res->nodes, excov::tools::json_str(res->status).c_str());
        row.extra = buf;
      }
#endif
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      row.ms = r == 0 ? ms : std::min(row.ms, ms);
    }
    row.score = route.score;
    // No route at all: infeasible when even the cheapest start -> end path
    // exceeds the budget, else the solver broke its contract.
    row.error = route.nodes.empty() ? std::string() : excov::route_error(*p, route);
    if (route.nodes.empty()) {
      const double cheapest = excov::orienteering_reach(*p).from_start[p->end];
      if (excov::within_budget(cheapest, p->budget)) row.error = "no route returned, yet the cheapest start -> end path fits the budget";
      else row.infeasible = true;
      if (row.infeasible)
        std::fprintf(stderr, "%s: infeasible: the cheapest path from the start to the end costs %.17g, over the budget %.17g\n",
                     file.c_str(), cheapest, p->budget);
    }
    rows.push_back(std::move(row));
  }

  bool all_valid = true, any_infeasible = false;
  std::vector<double> ratios, times;
  for (const auto& r : rows) {
    all_valid = all_valid && r.error.empty();
    any_infeasible = any_infeasible || r.infeasible;
    times.push_back(r.ms);
    if (r.best_known && *r.best_known > 0) ratios.push_back(static_cast<double>(r.score) / static_cast<double>(*r.best_known));
  }
  if (json) {
    std::printf("[");
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto& r = rows[i];
      std::printf("%s\n  {\"file\":%s,\"score\":%llu,\"best_known\":", i ? "," : "", excov::tools::json_str(r.file).c_str(),
                  static_cast<unsigned long long>(r.score));
      if (r.best_known) {
        std::printf("%llu,\"ratio\":", static_cast<unsigned long long>(*r.best_known));
        if (*r.best_known > 0) std::printf("%.6f", static_cast<double>(r.score) / static_cast<double>(*r.best_known));
        else std::printf("null");
      } else {
        std::printf("null,\"ratio\":null");
      }
      std::printf(",\"ms\":%.3f,\"valid\":%s,\"infeasible\":%s", r.ms, r.error.empty() && !r.infeasible ? "true" : "false",
                  r.infeasible ? "true" : "false");
      if (!r.error.empty()) std::printf(",\"error\":%s", excov::tools::json_str(r.error).c_str());
      if (!r.extra.empty()) std::printf(",%s", r.extra.c_str());
      std::printf("}");
    }
    std::printf("\n]\n");
  } else {
    std::printf("%-40s %8s %10s %7s %10s  %s\n", "file", "score", "best_known", "ratio", "ms", "valid");
    for (const auto& r : rows) {
      char known[32] = "-", ratio[32] = "-";
      if (r.best_known) {
        std::snprintf(known, sizeof known, "%llu", static_cast<unsigned long long>(*r.best_known));
        if (*r.best_known > 0) std::snprintf(ratio, sizeof ratio, "%.4f", static_cast<double>(r.score) / static_cast<double>(*r.best_known));
      }
      std::printf("%-40s %8llu %10s %7s %10.2f  %s%s\n", r.file.c_str(), static_cast<unsigned long long>(r.score), known, ratio, r.ms,
                  r.infeasible ? "infeasible" : r.error.empty() ? "yes" : "NO: ", r.error.c_str());
    }
    std::printf("%zu instances (%s), %zu with a best known score", rows.size(), solver.c_str(), ratios.size());
    if (!ratios.empty()) {
      double sum = 0;
      for (const double x : ratios) sum += x;
      std::printf(": mean ratio %.4f, min %.4f, %zu below 1",
                  sum / static_cast<double>(ratios.size()), *std::min_element(ratios.begin(), ratios.end()),
                  static_cast<std::size_t>(std::count_if(ratios.begin(), ratios.end(), [](double x) { return x < 1; })));
    }
    if (solver == "cbc")
      std::printf("; %zu proven optimal", static_cast<std::size_t>(std::count_if(rows.begin(), rows.end(), [](const Row& r) { return r.proven; })));
    std::printf("; time median %.2f ms, max %.2f ms; %s\n", median(times), *std::max_element(times.begin(), times.end()),
                !all_valid ? "SOME ROUTES INVALID" : any_infeasible ? "every route valid, some instances infeasible" : "every route valid");
  }
  return !all_valid ? excov::tools::kExitInvariant : any_infeasible ? excov::tools::kExitInfeasible : excov::tools::kExitOk;
}
