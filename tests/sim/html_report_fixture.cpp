// The HTML report's browser test, C++ half (tests/tools/html_report_test.sh
// drives it and headless Chromium):
//   html_report_fixture write DIR
//     a small real report: a two-room box world, its exposed faces from the
//     CoverageMetric with a few poses observed, two flown paths, a 3-row
//     table and a PNG, as DIR/index.html, with DIR/results.md holding the
//     same table; also checks that a missing picture is an error naming it.
//   html_report_fixture write-office DIR
//     the same on the default office (~100k faces), for the page's size and
//     speed at full scale.
//   html_report_fixture check DIR DOM SCREENSHOT 3d|no-3d
//     what Chromium made of DIR/index.html: DOM is its --dump-dom, SCREENSHOT
//     its --screenshot. With 3d the page drew (status, frames, lit pixels,
//     observed and unobserved faces on screen); with no-3d (three.js
//     missing) it says why it has no 3D view and how to add it. Either way it
//     logged no error, loaded nothing from outside, the screenshot is not one
//     flat colour, and every cell of the HTML table equals results.md's.
// Exit 0 when all holds, 1 otherwise (each check printed as ok:/FAIL:), 2 on
// usage.
#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "config.hpp"
#include "coverage_metric.hpp"
#include "depth_camera.hpp"
#include "html_report.hpp"
#include "office_world.hpp"
#include "support/reference_config.hpp"
#include "world_grid.hpp"
#include "world_view.hpp"

namespace fs = std::filesystem;
using excov::VoxelKey;
using namespace excov::sim;

namespace {

int failures = 0;
void check(bool ok, const std::string& what) {
  std::cout << (ok ? "ok: " : "FAIL: ") << what << "\n";
  failures += !ok;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot read");
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The first table of a markdown file: its header and rows, cell by cell
// (cells trimmed; the |---| line left out).
std::vector<std::vector<std::string>> markdown_table(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("|", 0) != 0) {
      if (!rows.empty()) break;
      continue;
    }
    if (line.find("---") != std::string::npos) continue;
    std::vector<std::string> cells;
    std::size_t b = 1;
    for (std::size_t e; (e = line.find('|', b)) != std::string::npos; b = e + 1) {
      std::string c = line.substr(b, e - b);
      c.erase(0, c.find_first_not_of(' '));
      c.erase(c.find_last_not_of(' ') + 1);
      cells.push_back(c);
    }
    rows.push_back(cells);
  }
  return rows;
}

WorldGrid two_rooms() {
  WorldGrid w(100000, {0, 0, 0}, 60, 40, 25);
  w.fill({0, 0, 0}, {59, 39, 0});     // floor
  w.fill({0, 0, 24}, {59, 39, 24});   // ceiling
  w.fill({0, 0, 0}, {0, 39, 24});     // walls
  w.fill({59, 0, 0}, {59, 39, 24});
  w.fill({0, 0, 0}, {59, 0, 24});
  w.fill({0, 39, 0}, {59, 39, 24});
  w.fill({30, 0, 0}, {30, 39, 24});   // the middle wall ...
  w.fill({30, 14, 1}, {30, 25, 20}, false);  // ... and its door
  w.fill({8, 26, 1}, {19, 33, 7});    // desk
  w.fill({44, 8, 1}, {46, 10, 23});   // pillar
  w.start = {15, 15, 10};
  w.name = "two rooms";
  return w;
}

VoxelKey centre_key(double x, double y, double z) {
  return {static_cast<int>(std::floor(x / 0.1)), static_cast<int>(std::floor(y / 0.1)), static_cast<int>(std::floor(z / 0.1))};
}
std::array<double, 3> centre_m(VoxelKey k) { return {(k.x + 0.5) * 0.1, (k.y + 0.5) * 0.1, (k.z + 0.5) * 0.1}; }

int write(const std::string& dir, bool office) {
  fs::create_directories(dir);
  const auto config = excov::test::reference_config();
  const WorldGrid world = office ? make_office({}) : two_rooms();
  CoverageMetric metric(world, config);
  // Path A loops in the west room looking around; path B goes through the
  // door into the east room. Observed: what path A's poses see. In the
  // office (20 x 15 m, the corridor along y = 7.5 m): A along the corridor,
  // B back along it higher up.
  std::vector<VoxelKey> a_keys, b_keys;
  if (office) {
    for (int i = 0; i <= 60; ++i) a_keys.push_back(centre_key(1.5 + 0.28 * i, 7.5 + 0.3 * std::sin(i / 5.0), 1.0));
    for (int i = 0; i <= 60; ++i) b_keys.push_back(centre_key(18.5 - 0.28 * i, 7.2, 1.6));
  } else {
    for (int i = 0; i <= 12; ++i) a_keys.push_back(centre_key(0.8 + 0.15 * i, 0.9 + 0.05 * i, 1.0));
    for (int i = 0; i <= 8; ++i) a_keys.push_back(centre_key(2.6, 1.5 + 0.1 * i, 1.0 + 0.02 * i));
    for (int i = 0; i <= 25; ++i) b_keys.push_back(centre_key(1.5 + 0.13 * i, 2.0 - 0.02 * i, 1.4));
    for (int i = 0; i <= 12; ++i) b_keys.push_back(centre_key(4.8, 1.5 + 0.15 * i, 1.4));
  }
  for (std::size_t i = 0; i < a_keys.size(); i += 3) metric.observe(lattice_camera_pose(config, a_keys[i], (i * 5) % 16));
  Scene scene = scene_faces(metric, world.voxel_size());
  ScenePath a{"gain, seed 1", {}}, b{"coverage, seed 1 <b>&amp;</b>", {}};
  for (auto k : a_keys) a.points.push_back(centre_m(k));
  for (auto k : b_keys) b.points.push_back(centre_m(k));
  scene.paths = {a, b};
  std::size_t observed = 0;
  for (bool o : scene.observed) observed += o;
  check(scene.faces.size() == metric.exposed_count() && observed == metric.observed_count() && observed > 0 &&
            observed < scene.faces.size(),
        "scene_faces: " + std::to_string(scene.faces.size()) + " exposed faces, " + std::to_string(observed) + " observed");

  const std::string picture = dir + "/top-view.png";
  write_top_view_png(world, picture, 6);

  HtmlReport report;
  report.title = "excov fixture report: " + world.name + " <test>";
  report.notes_html = "<p>A synthetic report for the browser test: <code>" + world.name + "</code>, " +
                      std::to_string(world.size_x()) + " x " + std::to_string(world.size_y()) + " x " +
                      std::to_string(world.size_z()) + " voxels of 0.1 m; the faces observed are what path A's poses see.</p>";
  report.table.header = {"planner", "runs", "% observed", "path length (m)", "replan ms (median)", "stop"};
  report.table.rows = {{"frontier", "3", "41.27 ± 2.05", "112.4", "12", "no reachable goal, \"I(s) > 0\" <&>"},
                       {"gain", "3", "55.80 ± 1.10", "98.6", "15", "no reachable goal"},
                       {"coverage", "3", "71.03 ± 0.40", "104.9", "310", "finished"}};
  report.pictures = {{picture, "Top view of the world (occupied columns, darker is taller)"}};
  report.scene = scene;

  // A missing picture is an error that names it, and writes nothing.
  HtmlReport bad = report;
  bad.pictures.push_back({dir + "/no-such.png", "missing"});
  try {
    write_html_report(dir + "/bad.html", bad);
    check(false, "a missing picture is an error");
  } catch (const std::runtime_error& e) {
    check(std::string(e.what()).find("no-such.png") != std::string::npos && !fs::exists(dir + "/bad.html"),
          std::string("a missing picture is an error naming it: ") + e.what());
  }

  write_html_report(dir + "/index.html", report);
  // The table as results.md holds it (the page's table must equal it).
  std::string md = "# fixture\n\n";
  for (const auto& c : report.table.header) md += "| " + c + " ";
  md += "|\n";
  for (std::size_t c = 0; c < report.table.header.size(); ++c) md += "| --- ";
  md += "|\n";
  for (const auto& r : report.table.rows) {
    for (const auto& c : r) md += "| " + c + " ";
    md += "|\n";
  }
  std::ofstream(dir + "/results.md", std::ios::binary) << md;
  const auto bytes = fs::file_size(dir + "/index.html");
  std::cout << "wrote " << dir << "/index.html (" << bytes << " bytes, " << scene.faces.size() << " faces)\n";
  return failures ? 1 : 0;
}

std::string attr(const std::string& dom, const std::string& name) {
  const std::regex re("<body[^>]*\\s" + name + "=\"([^\"]*)\"");
  std::smatch m;
  return std::regex_search(dom, m, re) ? m[1].str() : std::string("(absent)");
}
std::string unescape(std::string s) {
  const std::pair<const char*, const char*> ents[] = {{"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&#39;", "'"}, {"&nbsp;", "\xc2\xa0"}, {"&amp;", "&"}};
  for (const auto& [from, to] : ents)
    for (std::size_t i = 0; (i = s.find(from, i)) != std::string::npos; i += std::strlen(to)) s.replace(i, std::strlen(from), to);
  return s;
}

// `view_3d`: whether the page must have its 3D view (three.js installed)
// or must say why it has none.
int check_page(const std::string& dir, const std::string& dom_path, const std::string& shot_path, bool view_3d) {
  const std::string dom = slurp(dom_path);
  if (view_3d) {
    check(attr(dom, "data-report-status") == "drawn", "page status: " + attr(dom, "data-report-status"));
    const std::string frames = attr(dom, "data-frames-drawn"), lit = attr(dom, "data-lit-percent");
    check(std::atoi(frames.c_str()) > 0, "3D frames drawn: " + frames);
    check(std::atof(lit.c_str()) > 10, "the first frame drew on " + lit + " % of the view");
    check(attr(dom, "data-external-requests") == "0", "external requests: " + attr(dom, "data-external-requests"));
  } else {
    check(attr(dom, "data-report-status") == "no-3d", "page status without three.js: " + attr(dom, "data-report-status"));
    check(dom.find("<div id=\"view-missing\"") != std::string::npos && dom.find("npm ci --prefix tools/report") != std::string::npos,
          "the page says why it has no 3D view and how to add it");
    check(dom.find("id=\"three-module\"") == std::string::npos && dom.find("<canvas") == std::string::npos,
          "no 3D view and no three.js in the page");
  }
  {
    std::smatch m;
    const bool found = std::regex_search(dom, m, std::regex("<pre id=\"report-log\"[^>]*data-errors=\"([0-9]+)\"[^>]*>([^<]*)</pre>"));
    check(found && m[1] == "0", "errors in the page's log: " + (found ? m[1].str() + " " + m[2].str() : std::string("no log")));
  }
  // No element loads anything from elsewhere (the scripts' text mentions
  // URLs in comments; attributes are what a browser would fetch).
  check(!std::regex_search(dom, std::regex("(src|href)\\s*=\\s*\"(https?:|//)", std::regex::icase)),
        "no src or href points outside the page");

  // The table, cell for cell, against results.md's (human headers, "mean ± sd").
  const auto csv = markdown_table(slurp(dir + "/results.md"));
  std::smatch tm;
  const bool has_table = std::regex_search(dom, tm, std::regex("<table id=\"results\">([\\s\\S]*?)</table>"));
  check(has_table, "the page has table#results");
  std::vector<std::vector<std::string>> html;
  if (has_table) {
    const std::string t = tm[1].str();
    const std::regex row("<tr>([\\s\\S]*?)</tr>"), cell("<t[hd][^>]*>([\\s\\S]*?)</t[hd]>");
    for (auto r = std::sregex_iterator(t.begin(), t.end(), row); r != std::sregex_iterator(); ++r) {
      html.emplace_back();
      const std::string rs = (*r)[1].str();
      for (auto c = std::sregex_iterator(rs.begin(), rs.end(), cell); c != std::sregex_iterator(); ++c)
        html.back().push_back(unescape((*c)[1].str()));
    }
  }
  std::size_t numbers = 0, cells = 0, mismatches = 0;
  for (std::size_t r = 0; r < std::max(csv.size(), html.size()); ++r)
    for (std::size_t c = 0; c < std::max(r < csv.size() ? csv[r].size() : 0, r < html.size() ? html[r].size() : 0); ++c) {
      const bool in_csv = r < csv.size() && c < csv[r].size(), in_html = r < html.size() && c < html[r].size();
      const std::string a = in_csv ? csv[r][c] : "(none)", b = in_html ? html[r][c] : "(none)";
      ++cells;
      char* end = nullptr;
      const double v = std::strtod(a.c_str(), &end);
      const bool number = !a.empty() && *end == 0;
      if (number) {
        ++numbers;
        const double w = std::strtod(b.c_str(), &end);
        if (!(in_html && *end == 0 && w == v && a == b)) ++mismatches, std::cout << "  row " << r << " col " << c << ": csv " << a << ", html " << b << "\n";
      } else if (a != b) {
        ++mismatches, std::cout << "  row " << r << " col " << c << ": csv '" << a << "', html '" << b << "'\n";
      }
    }
  // Not vacuous: a header and rows, and a number in every row (any report:
  // the fixture's 3 rows, or a table's row per planner).
  check(mismatches == 0 && csv.size() >= 2 && numbers >= csv.size() - 1,
        "the HTML table equals results.md's: " + std::to_string(cells) + " cells, " + std::to_string(numbers) + " numbers, " +
            std::to_string(mismatches) + " differ");

  // The screenshot: not one flat colour, and the 3D view's area has many.
  const cv::Mat shot = cv::imread(shot_path, cv::IMREAD_COLOR);
  check(!shot.empty(), "screenshot readable: " + shot_path);
  if (!shot.empty()) {
    std::set<int> colours;
    for (int y = 0; y < shot.rows; y += 2)
      for (int x = 0; x < shot.cols; x += 2) {
        const auto p = shot.at<cv::Vec3b>(y, x);
        colours.insert((p[0] << 16) | (p[1] << 8) | p[2]);
      }
    cv::Scalar mean, sd;
    cv::meanStdDev(shot, mean, sd);
    check(colours.size() > 50 && sd[0] + sd[1] + sd[2] > 10,
          "screenshot is not blank: " + std::to_string(colours.size()) + " colours, sd " + std::to_string(sd[0] + sd[1] + sd[2]));
    // Green (observed) and red (unobserved) faces are both on screen.
    if (!view_3d) return failures ? 1 : 0;
    std::size_t green = 0, red = 0;
    for (int y = 0; y < shot.rows; ++y)
      for (int x = 0; x < shot.cols; ++x) {
        const auto p = shot.at<cv::Vec3b>(y, x);  // BGR
        green += p[1] > p[2] + 40 && p[1] > p[0] + 30;
        red += p[2] > p[1] + 60 && p[2] > p[0] + 60;
      }
    check(green > 2000 && red > 2000, "screenshot shows observed and unobserved faces: " + std::to_string(green) +
                                          " green, " + std::to_string(red) + " red pixels");
  }
  return failures ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if ((mode == "write" || mode == "write-office") && argc == 3) return write(argv[2], mode == "write-office");
    if (mode == "check" && argc == 6 && (std::string(argv[5]) == "3d" || std::string(argv[5]) == "no-3d"))
      return check_page(argv[2], argv[3], argv[4], std::string(argv[5]) == "3d");
  } catch (const std::exception& e) {
    std::cerr << "html_report_fixture: " << e.what() << "\n";
    return 1;
  }
  std::cerr << "usage: html_report_fixture write|write-office DIR | check DIR DOM SCREENSHOT 3d|no-3d\n";
  return 2;
}
