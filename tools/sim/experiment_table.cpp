#include "experiment_table.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "coverage_metric.hpp"
#include "excov/planner/planner_registry.hpp"
#include "excov/source_commit.hpp"
#include "html_report.hpp"
#include "line_plot.hpp"
#include "observable_bound.hpp"
#include "progress.hpp"
#include "provenance.hpp"
#include "report_file.hpp"
#include "tool_errors.hpp"

namespace excov::sim {

namespace fs = std::filesystem;

bool seed_changes_run(const std::string& planner, bool depth_noise) {
  if (planner == "oracle") return false;  // it flies the truth: neither the seed nor the depth noise changes its run
  const PlannerInfo* p = find_planner(planner);
  return depth_noise || !p || p->draws_random;  // the random walk, or a planner that draws random numbers
}

std::vector<TableJob> table_jobs(const TableSpec& spec) {
  std::vector<TableJob> jobs;
  for (const auto& p : spec.planners) {
    const bool once = std::find(spec.seedless.begin(), spec.seedless.end(), p) != spec.seedless.end();
    for (std::size_t k = 0; k < (once ? 1 : spec.runs); ++k) jobs.push_back({p, spec.first_seed + static_cast<std::uint32_t>(k)});
  }
  return jobs;
}

std::string job_dir(const TableSpec& spec, const TableJob& job) { return spec.out_dir + "/runs/" + job.name(); }

void check_table_settings(const TableSpec& spec, const std::string& settings) {
  const std::string file = spec.out_dir + "/table-settings.txt";
  bool runs = false;
  if (fs::is_directory(spec.out_dir + "/runs"))
    for (const auto& e : fs::directory_iterator(spec.out_dir + "/runs"))
      runs = runs || (e.is_directory() && e.path().extension() != ".partial");
  if (!fs::exists(file)) {
    if (runs)
      throw tools::InputError(file + " is missing, but " + spec.out_dir +
                                  "/runs holds finished runs (of an older excov-sim?): give another --out or remove " +
                                  spec.out_dir + "/runs");
    tools::write_file(file, settings);
    return;
  }
  const std::string kept = read_text_file(file);
  if (kept == settings) return;
  auto lines = [](const std::string& text) {
    std::vector<std::string> v;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) v.push_back(l);
    return v;
  };
  const auto was = lines(kept), now = lines(settings);
  std::size_t i = 0;
  while (i < was.size() && i < now.size() && was[i] == now[i]) ++i;
  auto line = [i](const std::vector<std::string>& v) { return i < v.size() ? v[i] : std::string("(nothing)"); };
  throw tools::InputError(spec.out_dir + " holds runs made with other settings (" + file + "): they had '" + line(was) +
                              "', this table has '" + line(now) + "': give another --out, or remove " + spec.out_dir +
                              " to start it anew");
}

std::size_t run_table_jobs(const TableSpec& spec, const std::function<int(const TableJob&, const std::string&)>& run_one,
                           const std::function<void(const TableJob&, std::size_t, std::size_t)>& done,
                           const std::function<void(std::size_t, std::size_t, std::size_t)>& waiting) {
  const auto jobs = table_jobs(spec);
  std::vector<TableJob> todo;
  for (const auto& j : jobs)
    if (!fs::exists(job_dir(spec, j))) todo.push_back(j);
  const std::size_t kept = jobs.size() - todo.size();
  std::size_t finished = kept;
  std::map<pid_t, TableJob> running;
  std::string failure;
  auto reap = [&] {
    int status = 0;
    pid_t pid = 0;
    // Polled once a second, so that the parent can say how far it is.
    for (int tick = 0; (pid = ::waitpid(-1, &status, waiting ? WNOHANG : 0)) == 0; ++tick) {
      ::usleep(100000);
      if (tick % 10 == 9) waiting(finished, jobs.size(), running.size());
    }
    if (pid < 0) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    const TableJob job = running.at(pid);
    running.erase(pid);
    const std::string dir = job_dir(spec, job), partial = dir + ".partial";
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (code == 0 || code == 1) {
      fs::rename(partial, dir);
      done(job, ++finished, jobs.size());
    } else if (failure.empty()) {
      failure = "run " + job.name() + " failed (exit " + std::to_string(code) + "); its log: " + partial + "/log.txt";
    }
  };
  for (const auto& job : todo) {
    if (!failure.empty()) break;
    while (running.size() >= std::max(1u, spec.jobs)) reap();
    if (!failure.empty()) break;
    const std::string partial = job_dir(spec, job) + ".partial";
    fs::remove_all(partial);
    fs::create_directories(partial);
    std::cout.flush();
    std::cerr.flush();
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    if (pid == 0) {
      int code = 3;
      const int log = ::open((partial + "/log.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (log >= 0) ::dup2(log, 1), ::dup2(log, 2), ::close(log);
      try {
        code = run_one(job, partial);
      } catch (const std::exception& e) {
        std::cerr << "excov-sim: run " << job.name() << ": " << e.what() << "\n";
      }
      std::cout.flush();
      std::cerr.flush();
      std::_Exit(code);  // no atexit handlers or static destructors of the parent's state
    }
    running.emplace(pid, job);
  }
  while (!running.empty()) reap();
  if (!failure.empty()) throw std::runtime_error(failure);
  return kept;
}

std::size_t PlannerResult::collisions() const {
  std::size_t n = 0;
  for (const auto& r : runs) n += r.collisions;
  return n;
}

namespace {
double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}
// Sample standard deviation (n - 1). Precondition: two values or more.
double stdev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}
// The q-quantile by the nearest rank (the value of a real replan).
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::clamp<std::size_t>(rank, 1, v.size()) - 1];
}
std::string fixed(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}
template <class F>
std::vector<double> each(const PlannerResult& p, F f) {
  std::vector<double> v;
  for (const auto& r : p.runs) v.push_back(f(r));
  return v;
}
}  // namespace

std::vector<PlannerResult> read_table_results(const TableSpec& spec) {
  std::vector<PlannerResult> out;
  for (const auto& p : spec.planners) {
    PlannerResult pr;
    pr.planner = p;
    for (const auto& j : table_jobs(spec)) {
      if (j.planner != p) continue;
      const std::string dir = job_dir(spec, j);
      pr.runs.push_back(parse_run_csv(read_text_file(dir + "/run.csv"), dir + "/run.csv"));
      const auto t = CsvTable::read(dir + "/replans.csv").numbers("total_ms");
      pr.replan_ms.insert(pr.replan_ms.end(), t.begin(), t.end());
      if (j.seed == spec.first_seed) pr.curve = CsvTable::read(dir + "/steps.csv").pairs("flight_s", "faces_observed");
    }
    out.push_back(std::move(pr));
  }
  return out;
}

double flight_to_reach(const std::vector<std::pair<double, double>>& curve, double faces) {
  for (const auto& [s, f] : curve)
    if (f >= faces) return s;
  return curve.empty() ? 0 : curve.back().first;
}

ResultsTable results_table(const std::vector<PlannerResult>& results) {
  ResultsTable t;
  const auto oracle = std::find_if(results.begin(), results.end(), [](const PlannerResult& p) { return p.planner == "oracle"; });
  const bool with_oracle = oracle != results.end() && !oracle->runs.empty() && !oracle->curve.empty();
  t.header = {"planner",         "runs",          "path_m_mean",   "path_m_std",         "flight_s_mean",     "flight_s_std",
              "exposed_pct_mean",  "exposed_pct_std",
              "observable_pct_mean", "observable_pct_std", "known_free_pct_mean", "known_free_pct_std", "collisions",
              "replans_mean",    "plan_ms_median", "plan_ms_p95",  "compute_s_mean",     "run_s_mean",
              "oracle_ratio_mean", "oracle_full_ratio"};
  for (const auto& p : results) {
    const auto path = each(p, [](const RunSummary& r) { return r.path_m; });
    const auto flight = each(p, [](const RunSummary& r) { return r.flight_s; });
    const auto exposed = each(p, [](const RunSummary& r) { return r.observed_percent(); });
    const auto observable = each(p, [](const RunSummary& r) { return r.observed_of_observable_percent(); });
    const auto known = each(p, [](const RunSummary& r) { return r.known_free_percent; });
    const auto replans = each(p, [](const RunSummary& r) { return static_cast<double>(r.replans); });
    const auto compute = each(p, [](const RunSummary& r) { return r.plan_total_ms / 1000; });
    const auto wall = each(p, [](const RunSummary& r) { return r.run_s; });
    // One run has no standard deviation: its cell stays empty.
    auto sd = [](const std::vector<double>& v) { return v.size() < 2 ? std::string() : fixed(stdev(v), 1); };
    // Without the upper bound (--no-bound) the share of observable faces is
    // not known: its cells stay empty rather than read 0.
    const bool bound = !p.runs.empty() && std::all_of(p.runs.begin(), p.runs.end(), [](const RunSummary& r) { return r.observable_faces > 0; });
    t.rows.push_back({p.planner, std::to_string(p.runs.size()), fixed(mean(path), 1), sd(path), fixed(mean(flight), 1), sd(flight),
                      fixed(mean(exposed), 1),
                      sd(exposed), bound ? fixed(mean(observable), 1) : std::string(), bound ? sd(observable) : std::string(),
                      fixed(mean(known), 1), sd(known),
                      std::to_string(p.collisions()), fixed(mean(replans), 1),
                      fixed(quantile(p.replan_ms, 0.5), 1), fixed(quantile(p.replan_ms, 0.95), 1), fixed(mean(compute), 1),
                      fixed(mean(wall), 1)});
    // Against the oracle: empty without it (and a 0 s flight has no ratio).
    std::string ratio, full;
    if (with_oracle) {
      const double whole = oracle->runs.front().flight_s;
      const auto same = each(p, [&](const RunSummary& r) {
        const double o = flight_to_reach(oracle->curve, static_cast<double>(r.observed_faces));
        return o > 0 ? r.flight_s / o : 0;
      });
      if (whole > 0) ratio = fixed(mean(same), 2), full = fixed(mean(flight) / whole, 2);
    }
    t.rows.back().push_back(ratio);
    t.rows.back().push_back(full);
  }
  return t;
}

std::string to_csv(const ResultsTable& t) {
  std::string s;
  auto line = [&](const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) s += (i ? "," : "") + cells[i];
    s += "\n";
  };
  line(t.header);
  for (const auto& r : t.rows) line(r);
  return s;
}

namespace {
// A picture with a caption bar above it.
cv::Mat captioned(const cv::Mat& img, const std::string& caption) {
  cv::Mat out(img.rows + 30, img.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  img.copyTo(out(cv::Rect(0, 30, img.cols, img.rows)));
  cv::putText(out, caption, {8, 21}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  return out;
}
// Panels side by side, `per_row` a row, padded to the largest.
cv::Mat grid_of(const std::vector<cv::Mat>& panels, int per_row) {
  int w = 0, h = 0;
  for (const auto& p : panels) w = std::max(w, p.cols), h = std::max(h, p.rows);
  const int n = static_cast<int>(panels.size()), cols = std::min(n, per_row), rows = (n + per_row - 1) / per_row;
  cv::Mat out(rows * (h + 10), cols * (w + 10), CV_8UC3, cv::Scalar(255, 255, 255));
  for (int i = 0; i < n; ++i) panels[i].copyTo(out(cv::Rect((i % per_row) * (w + 10), (i / per_row) * (h + 10), panels[i].cols, panels[i].rows)));
  return out;
}
cv::Mat read_png(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
  if (m.empty()) throw std::runtime_error(path + ": cannot read the picture");
  return m;
}
}  // namespace

std::vector<std::pair<std::string, std::string>> write_table_pictures(const TableSpec& spec,
                                                                      const std::vector<PlannerResult>& results) {
  std::vector<std::pair<std::string, std::string>> written;
  const std::string dir = spec.out_dir;
  auto first_dir = [&](const std::string& planner) { return job_dir(spec, {planner, spec.first_seed}); };
  std::vector<cv::Mat> panels;
  for (const auto& p : results) panels.push_back(captioned(read_png(first_dir(p.planner) + "/path.png"), p.planner + ", seed " + std::to_string(spec.first_seed)));
  if (!panels.empty()) {
    tools::write_png(dir + "/paths.png", grid_of(panels, 2));
    written.emplace_back("paths.png", "Flown paths at flight height, the first run of each planner (paper Fig. 6).");
  }
  const bool both = std::any_of(results.begin(), results.end(), [](const auto& p) { return p.planner == "frontier"; }) &&
                    std::any_of(results.begin(), results.end(), [](const auto& p) { return p.planner == "coverage"; });
  if (both) {
    tools::write_png(dir + "/coverage-maps.png",
                     grid_of({captioned(read_png(first_dir("frontier") + "/coverage.png"), "frontier"),
                              captioned(read_png(first_dir("coverage") + "/coverage.png"), "coverage")},
                             2));
    written.emplace_back("coverage-maps.png",
                         "Final coverage of frontier (left) and coverage (right), first runs: per column of the top view, the "
                         "share of observable wall faces observed, red none to green all; grey: no lattice state can see it "
                         "(paper Fig. 7).");
  }
  std::vector<PlotSeries> cov, cov_time, plan;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& p = results[i];
    for (const auto& j : table_jobs(spec)) {
      if (j.planner != p.planner) continue;
      const std::string d = job_dir(spec, j);
      const auto& r = p.runs[j.seed - spec.first_seed];
      PlotSeries c{p.planner, plot_colour(i), {}}, ct{p.planner, plot_colour(i), {}}, t{p.planner, plot_colour(i), {}};
      const CsvTable steps = CsvTable::read(d + "/steps.csv");
      const double denom = r.observable_faces ? static_cast<double>(r.observable_faces) : static_cast<double>(r.exposed_faces);
      for (const auto& [m, faces] : steps.pairs("path_m", "faces_observed")) c.xy.emplace_back(m, 100.0 * faces / std::max(1.0, denom));
      for (const auto& [s, faces] : steps.pairs("flight_s", "faces_observed")) ct.xy.emplace_back(s, 100.0 * faces / std::max(1.0, denom));
      t.xy = CsvTable::read(d + "/replans.csv").pairs("step", "total_ms");
      cov.push_back(std::move(c));
      cov_time.push_back(std::move(ct));
      plan.push_back(std::move(t));
    }
  }
  const bool bound = !results.empty() && !results[0].runs.empty() && results[0].runs[0].observable_faces;
  tools::write_png(dir + "/coverage-vs-length.png",
                   line_plot({"Faces observed against path length, one curve per run", "path length (m)",
                              bound ? "% of observable faces" : "% of exposed faces"},
                             cov));
  written.emplace_back("coverage-vs-length.png", "Coverage against path length, one curve per run.");
  tools::write_png(dir + "/coverage-vs-time.png",
                   line_plot({"Faces observed against flight time, one curve per run", "flight time (s)",
                              bound ? "% of observable faces" : "% of exposed faces"},
                             cov_time));
  written.emplace_back("coverage-vs-time.png",
                       "Coverage against flight time (the lattice's move and turn costs), one curve per run.");
  tools::write_png(dir + "/planning-time.png",
                   line_plot({"Planning time per replan", "step (states flown)", "replan time (ms, log scale)", true}, plan));
  written.emplace_back("planning-time.png", "Planning time of each replan against the step it was made at, one curve per run.");
  return written;
}

const std::string& ResultsTable::cell(const std::vector<std::string>& row, const std::string& name) const {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end() || static_cast<std::size_t>(it - header.begin()) >= row.size())
    throw std::logic_error("results table: no column '" + name + "'");
  return row[static_cast<std::size_t>(it - header.begin())];
}

namespace {
// A column people read: its header, and the results.csv columns it shows
// (the mean, and the sample standard deviation after " ± " when there is one).
struct DisplayColumn {
  const char* header;
  const char* value;
  const char* sd;
  bool optional = false;  // left out when every row's cell is empty (the oracle's ratios without the oracle)
};
constexpr DisplayColumn kDisplay[] = {
    {"planner", "planner", nullptr},
    {"runs", "runs", nullptr},
    {"path length (m)", "path_m_mean", "path_m_std"},
    {"flight time (s)", "flight_s_mean", "flight_s_std"},
    {"% exposed faces observed", "exposed_pct_mean", "exposed_pct_std"},
    {"% observable faces observed", "observable_pct_mean", "observable_pct_std"},
    {"% reachable free space known", "known_free_pct_mean", "known_free_pct_std"},
    {"collisions", "collisions", nullptr},
    {"replans", "replans_mean", nullptr},
    {"plan ms/replan median", "plan_ms_median", nullptr},
    {"plan ms/replan p95", "plan_ms_p95", nullptr},
    {"compute s/run", "compute_s_mean", nullptr},
    {"run s", "run_s_mean", nullptr},
    {"flight / oracle's to the same faces", "oracle_ratio_mean", nullptr, true},
    {"flight / oracle's whole tour", "oracle_full_ratio", nullptr, true},
};
}  // namespace

ResultsTable results_display(const ResultsTable& csv) {
  std::vector<const DisplayColumn*> shown;
  for (const auto& c : kDisplay)
    if (!c.optional || std::any_of(csv.rows.begin(), csv.rows.end(), [&](const auto& r) { return !csv.cell(r, c.value).empty(); }))
      shown.push_back(&c);
  ResultsTable d;
  for (const auto* c : shown) d.header.push_back(c->header);
  for (const auto& row : csv.rows) {
    d.rows.emplace_back();
    for (const auto* c : shown) {
      std::string v = csv.cell(row, c->value);
      if (c->sd && !csv.cell(row, c->sd).empty()) v += " ± " + csv.cell(row, c->sd);
      d.rows.back().push_back(v);
    }
  }
  return d;
}

std::string results_markdown(const ResultsTable& t, const std::vector<PlannerResult>& results, const std::string& about,
                             const std::vector<std::pair<std::string, std::string>>& pictures) {
  std::ostringstream o;
  o << "# Exploration and coverage: Table I on our world\n\n" << about << "\n\n";
  for (const auto& h : t.header) o << "| " << h << " ";
  o << "|\n";
  for (std::size_t c = 0; c < t.header.size(); ++c) o << (c == 0 ? "| --- " : "| ---: ");
  o << "|\n";
  for (const auto& r : t.rows) {
    for (const auto& v : r) o << "| " << v << " ";
    o << "|\n";
  }
  o << "\nMean ± sample standard deviation over the runs (the mean alone for one run); planning time per replan pooled over all runs of a planner; compute: "
       "the planner's time per run; run: the whole simulated run (rendering, mapping, metric, planning) on one core.";
  if (std::any_of(t.rows.begin(), t.rows.end(), [&](const auto& r) { return t.cell(r, "% observable faces observed").empty(); }))
    o << " An empty % of observable faces: the upper bound was not computed (--no-bound).";
  if (std::find(t.header.begin(), t.header.end(), "flight / oracle's to the same faces") != t.header.end())
    o << " The oracle is the known-map reference (docs/sim.md, \"The oracle\"): it reads the truth, so it is no planner. "
         "Flight / oracle's to the same faces: a run's flight time over the time the oracle's flight took to observe as many "
         "faces (its whole tour when it never did), the mean over the runs; whole tour: the mean flight time over the "
         "oracle's.";
  o << "\n\n";
  o << "The paper's Table I, **measured on another world and simulator** (v-rep office, 10 runs each):\n\n"
       "| planner | path length (m) | % faces observed |\n| --- | ---: | ---: |\n"
       "| frontier | 98.4 | 74.1 |\n| gain (U1 goal, shortest path) | 112.0 | 79.0 |\n| coverage (U1 goal, coverage path) | 136.1 | "
       "89.9 |\n\n";
  o << "## Why the runs stopped\n\n";
  for (const auto& p : results) {
    std::map<std::string, int> why;
    for (const auto& r : p.runs) ++why[r.stop_reason];
    for (const auto& [reason, n] : why) o << "- " << p.planner << ", " << n << " run" << (n == 1 ? "" : "s") << ": " << reason << "\n";
  }
  o << "\n## Pictures\n\n";
  for (const auto& [file, caption] : pictures) o << "![" << file << "](" << file << ")\n\n" << caption << "\n\n";
  return o.str();
}

namespace {

// "a, b and c"-style lists for messages: the items with `sep` between.
std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (const auto& x : items) out += (out.empty() ? "" : sep) + x;
  return out;
}

// "- a\n- b `c`" to "<ul><li>a</li><li>b <code>c</code></li></ul>", escaped.
std::string markdown_list_to_html(const std::string& md) {
  std::string out = "<ul>";
  bool code = false;
  std::istringstream in(md);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("- ", 0) != 0) continue;
    out += "<li>";
    for (char c : line.substr(2)) {
      if (c == '`') out += (code = !code) ? "<code>" : "</code>";
      else if (c == '<') out += "&lt;";
      else if (c == '>') out += "&gt;";
      else if (c == '&') out += "&amp;";
      else out += c;
    }
    if (code) out += "</code>", code = false;
    out += "</li>";
  }
  return out + "</ul>";
}

std::string hex16(std::uint64_t v) {
  char b[32];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

// The lines of table-settings.txt: what the runs depend on (not the jobs or
// threads, which change only the times).
std::string settings_text(const TableSpec& spec, const TableSettings& t, const WorldGrid& w, const KeyBox& v, const gen::Config& c) {
  const auto& p = t.planner;
  std::ostringstream k;
  k << "world: " << w.name << " " << hex16(w.fingerprint()) << ", start voxel " << w.start.x << " " << w.start.y << " " << w.start.z
    << "\nflight volume: " << v.min.x << " " << v.min.y << " " << v.min.z << " to " << v.max.x << " " << v.max.y << " " << v.max.z
    << "\nconfig signature: " << hex16(gen::config_signature(c)) << "\ndepth: " << (t.noise ? "noisy" : "exact") << ", pixel step "
    << t.depth_step << "\nfirst seed: " << spec.first_seed << "\nstep limit: "
    << (t.step_limit ? std::to_string(t.step_limit) : std::string("the safety limit")) << "\nupper bound: " << (t.bound ? "yes" : "no")
    << "\nplanner: lambda " << p.goal.lambda_per_s << ", min_gain " << p.goal.min_gain << ", replan fraction " << p.replan_gain_fraction
    << ", kappa " << p.coverage.kappa << ", samples " << p.coverage.samples << ", solver " << t.solver << " (time limit "
    << t.time_limit_s << " s), finish " << p.finish_samples << " / " << p.finish_min_faces << ", far goals "
    << (p.far_goals ? "on" : "off") << " / " << p.far_min_gain << "\ncommit: " << EXCOV_SOURCE_COMMIT << "\n";
  return k.str();
}

// results.md's list of what the table is: world, config, seeds, commit,
// command, the metric's definition.
std::string about_text(const TableSpec& spec, const TableSettings& t, const WorldGrid& w, const gen::Config& c) {
  std::ostringstream about;
  about << "- World: " << w.name << " (fingerprint " << hex16(w.fingerprint()) << "), start voxel (" << w.start.x << ", " << w.start.y
        << ", " << w.start.z << ")\n"
        << "- Config: " << t.config_path << " (signature " << hex16(gen::config_signature(c)) << ")\n"
        << "- Seeds: " << spec.first_seed << " to " << spec.first_seed + spec.runs - 1
        << (t.noise ? "; Kinect-like depth noise on" : "; exact depth")
        << (t.depth_step > 1 ? ", measured at one pixel in " + std::to_string(t.depth_step) + " x " + std::to_string(t.depth_step) +
                                   " (--depth-step " + std::to_string(t.depth_step) + ")"
                             : std::string())
        << (spec.seedless.empty() || spec.runs == 1
                ? std::string()
                : ", so " + join(spec.seedless, " and ") +
                      (spec.seedless.size() == 1 ? ", which draws no random numbers, gives the same run for every seed: it is"
                                                 : ", which draw no random numbers, give the same run for every seed: they are") +
                      " flown once, with seed " + std::to_string(spec.first_seed))
        << "\n"
        << "- Commit: " << EXCOV_SOURCE_COMMIT << "\n"
        << "- Command: `" << t.command_line << "`\n"
        << "- Metric: the simulator's independent renderer (tools/sim/coverage_metric.hpp), never the planner's bookkeeping. "
           "Exposed faces: faces of occupied truth voxels whose neighbour is free and connected to the start. A face is "
           "observed from a flown pose when it is within the coverage range and beyond the near plane, faces the camera "
           "under the config's maximum viewing angle, projects onto at least the config's minimum pixel area, and is not "
           "hidden by nearer truth geometry in at least one of those pixels. Observable faces: the exposed faces some "
           "reachable lattice state in the flight volume observes (the upper bound).\n"
        << "- nbv is our re-implementation of the idea of NBVP (Bircher et al. 2016) on our lattice and queries, not its code.";
  return about.str();
}

}  // namespace

std::string run_experiment(const TableSpec& spec, const TableSettings& settings, const TruthLattice& lattice,
                           const gen::Config& config, unsigned threads, const std::string& bound_cache, bool quiet,
                           const std::function<int(const TableJob&, const std::string&)>& run_one, std::size_t& collisions) {
  const WorldGrid& world = lattice.truth();
  fs::create_directories(spec.out_dir);
  check_table_settings(spec, settings_text(spec, settings, world, lattice.volume(), config));
  fs::create_directories(spec.out_dir + "/runs");
  // One metric for the bound and the report's faces (its exposed faces are
  // the truth's; the runs' observations come from their own files).
  const CoverageMetric metric(world, config);
  if (settings.bound) {  // once, on every thread, before the runs share it
    tools::ProgressReporter reporter("excov-sim: upper bound", !quiet);
    (void)observable_bound(lattice, config, metric, threads, bound_cache, [&](std::size_t done, std::size_t total) {
      const std::string what = std::to_string(done) + " / " + std::to_string(total) + " lattice states rendered";
      if (done == total) reporter.done(what);
      else reporter.report(total ? static_cast<double>(done) / static_cast<double>(total) : -1, what);
    });
  }
  const std::size_t total = table_jobs(spec).size();
  if (!quiet) {
    std::cerr << "excov-sim: table of " << world.name << ": " << total << (total == 1 ? " run" : " runs") << " (" << spec.runs
              << " per planner";
    if (!spec.seedless.empty() && spec.runs > 1) std::cerr << "; one of " << join(spec.seedless, ", ") << ", which no seed changes";
    std::cerr << "), " << spec.jobs << " at once, into " << spec.out_dir << "\n";
  }
  auto done = [&](const TableJob& job, std::size_t finished, std::size_t all) {
    if (quiet) return;
    const std::string f = job_dir(spec, job) + "/run.csv";
    const auto r = parse_run_csv(read_text_file(f), f);
    std::fprintf(stderr, "excov-sim: [%zu/%zu] %s: %zu states, %.1f m, %.1f %% of exposed faces", finished, all, job.name().c_str(),
                 r.states, r.path_m, r.observed_percent());
    if (r.observable_faces) std::fprintf(stderr, ", %.1f %% of observable", r.observed_of_observable_percent());
    std::fprintf(stderr, ", %zu collisions, %.0f s (%s)\n", r.collisions, r.run_s, r.stop_reason.c_str());
  };
  tools::ProgressReporter reporter("excov-sim: table", !quiet && !::isatty(2));  // a terminal sees each run end
  const std::size_t kept = run_table_jobs(spec, run_one, done, [&](std::size_t finished, std::size_t all, std::size_t running) {
    reporter.report(all ? static_cast<double>(finished) / static_cast<double>(all) : -1,
                    std::to_string(finished) + " of " + std::to_string(all) + " runs finished, " + std::to_string(running) + " running");
  });
  if (kept && !quiet) std::cerr << "excov-sim: kept " << kept << (kept == 1 ? " finished run" : " finished runs") << " from before\n";
  const auto results = read_table_results(spec);
  const auto table = results_table(results);
  const std::string csv = to_csv(table);
  tools::write_file(spec.out_dir + "/results.csv", csv);
  const auto pictures = write_table_pictures(spec, results);
  const std::string about = about_text(spec, settings, world, config);
  const auto display = results_display(table);
  tools::write_file(spec.out_dir + "/results.md", results_markdown(display, results, about, pictures));
  // index.html: the table, the pictures, and a 3D view of the world with
  // each planner's first path and the faces coverage's first run observed.
  HtmlReport html;
  html.title = "excov: exploration and coverage on " + world.name;
  html.table = {display.header, display.rows};
  for (const auto& [file, caption] : pictures) html.pictures.push_back({spec.out_dir + "/" + file, caption});
  html.scene = scene_faces(metric, world.voxel_size());
  const std::string shown =
      std::find(spec.planners.begin(), spec.planners.end(), "coverage") != spec.planners.end() ? "coverage" : spec.planners.front();
  const auto seen = read_observed_faces(job_dir(spec, {shown, spec.first_seed}) + "/observed-faces.bin");
  for (std::size_t i = 0; i < html.scene.faces.size(); ++i)
    html.scene.observed[i] = std::binary_search(seen.begin(), seen.end(), CoverageMetric::key(html.scene.faces[i]));
  const double s = world.voxel_size();
  for (const auto& p : spec.planners) {
    const TableJob job{p, spec.first_seed};
    ScenePath path{job.name(), {}};
    for (const auto& k : read_steps_positions(job_dir(spec, job) + "/steps.csv"))
      path.points.push_back({(k.x + 0.5) * s, (k.y + 0.5) * s, (k.z + 0.5) * s});
    html.scene.paths.push_back(std::move(path));
  }
  html.notes_html = "<p>Faces in the 3D view: observed (green) and not (red) by " + shown + "'s run with seed " +
                    std::to_string(spec.first_seed) + ".</p>" + markdown_list_to_html(about);
  if (const auto written = write_html_report(spec.out_dir + "/index.html", html); written.missing && !quiet)
    std::cerr << "excov-sim: warning: " << spec.out_dir << "/index.html has no 3D view: " << *written.missing
              << "; `npm ci --prefix tools/report` in the source tree adds it (then run the same command again)\n";
  for (const auto& r : results) collisions += r.collisions();
  if (!quiet) {
    std::cerr << "excov-sim: wrote " << spec.out_dir << "/index.html, results.md, results.csv";
    for (const auto& [file, caption] : pictures) std::cerr << ", " << file;
    std::cerr << "\n";
  }
  return csv;
}

}  // namespace excov::sim
