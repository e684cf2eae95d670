#include "html_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "json_string.hpp"
#include "report_assets.hpp"
#include "report_file.hpp"

#ifndef EXCOV_THREE_DIR
#define EXCOV_THREE_DIR ""
#endif

namespace excov::sim {

namespace {

// The three.js files copied into the page: the core, the WebGL build that
// imports it, and the orbit controls that import "three".
constexpr const char* kThreeCore = "build/three.core.js";
constexpr const char* kThreeModule = "build/three.module.js";
constexpr const char* kOrbitControls = "examples/jsm/controls/OrbitControls.js";

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw std::runtime_error(path + ": " + what); }

std::string read_whole(const std::string& report, const std::string& file, const std::string& what) {
  std::ifstream f(file, std::ios::binary);
  if (!f) fail(report, "cannot read " + what + " " + file);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// three.js's folder: $EXCOV_THREE_DIR, else the build's.
std::string three_dir() {
  const char* env = std::getenv("EXCOV_THREE_DIR");
  return env && *env ? env : EXCOV_THREE_DIR;
}

std::string base64(const unsigned char* p, std::size_t n) {
  static const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string o;
  o.reserve((n + 2) / 3 * 4);
  for (std::size_t i = 0; i < n; i += 3) {
    const std::uint32_t v = (std::uint32_t(p[i]) << 16) | (i + 1 < n ? std::uint32_t(p[i + 1]) << 8 : 0) |
                            (i + 2 < n ? std::uint32_t(p[i + 2]) : 0);
    o += a[(v >> 18) & 63];
    o += a[(v >> 12) & 63];
    o += i + 1 < n ? a[(v >> 6) & 63] : '=';
    o += i + 2 < n ? a[v & 63] : '=';
  }
  return o;
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&') o += "&amp;";
    else if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

// Text that goes inside <script>: the HTML parser ends a script at "</script"
// and changes state at "<!--", so neither may appear (a JavaScript or JSON
// string written "<\/script" or "\u003c!--" means the same).
std::string script_safe_js(const std::string& s) {
  std::string o;
  o.reserve(s.size() + 64);
  for (std::size_t i = 0; i < s.size(); ++i) {
    o += s[i];
    if (s[i] != '<') continue;
    if (s.compare(i + 1, 3, "!--") == 0) {
      o += '\\';
    } else if (i + 8 <= s.size() && s[i + 1] == '/') {
      std::string t = s.substr(i + 2, 6);
      std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (t == "script") o += '\\';
    }
  }
  return o;
}
std::string script_safe_json(const std::string& s) {  // '<' occurs only inside JSON strings
  std::string o;
  for (char c : s) o += c == '<' ? std::string("\\u003c") : std::string(1, c);
  return o;
}

// A number, a percentage, or "mean ± sd": right-aligned in the table.
bool is_number(const std::string& s) {
  if (s.empty()) return false;
  const char* b = s.c_str();
  char* end = nullptr;
  std::strtod(b, &end);
  if (end == b) return false;
  if (*end == 0 || (end[0] == '%' && end[1] == 0)) return true;
  const std::string pm = " \u00b1 ";
  return s.compare(static_cast<std::size_t>(end - b), pm.size(), pm) == 0 &&
         is_number(s.substr(static_cast<std::size_t>(end - b) + pm.size()));
}

std::string fmt_m(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  std::string s = b;
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  return s == "-0" ? "0" : s;
}

// The scene as JSON: faces relative to `origin` (the least voxel key), four
// little-endian integers a face (x, y, z, dir | observed << 3), 16-bit when
// the scene spans less than 32768 voxels on every axis, else 32-bit.
std::string scene_json(const std::string& path, const Scene& scene) {
  if (scene.observed.size() != scene.faces.size())
    fail(path, "scene: " + std::to_string(scene.faces.size()) + " faces but " + std::to_string(scene.observed.size()) +
                   " observed flags");
  if (!(scene.voxel_size > 0)) fail(path, "scene: voxel size must be > 0");
  std::array<std::int64_t, 3> lo{0, 0, 0}, hi{0, 0, 0};
  for (std::size_t i = 0; i < scene.faces.size(); ++i) {
    const Face& f = scene.faces[i];
    const std::array<std::int64_t, 3> k{f.voxel.x, f.voxel.y, f.voxel.z};
    if (f.dir < 0 || f.dir > 5) fail(path, "scene: face " + std::to_string(i) + " has direction " + std::to_string(f.dir));
    for (int a = 0; a < 3; ++a) {
      lo[a] = i == 0 ? k[a] : std::min(lo[a], k[a]);
      hi[a] = i == 0 ? k[a] : std::max(hi[a], k[a]);
    }
  }
  const bool narrow = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]}) < 32768;
  const int width = narrow ? 2 : 4;
  std::vector<unsigned char> bytes;
  bytes.reserve(scene.faces.size() * 4 * width);
  auto put = [&](std::int64_t v) {
    const auto u = static_cast<std::uint32_t>(static_cast<std::int32_t>(v));
    for (int b = 0; b < width; ++b) bytes.push_back(static_cast<unsigned char>(u >> (8 * b)));
  };
  std::size_t observed = 0;
  for (std::size_t i = 0; i < scene.faces.size(); ++i) {
    const Face& f = scene.faces[i];
    put(f.voxel.x - lo[0]);
    put(f.voxel.y - lo[1]);
    put(f.voxel.z - lo[2]);
    put(f.dir | (scene.observed[i] ? 8 : 0));
    observed += scene.observed[i];
  }
  std::string j = "{\"voxel_size\":" + std::to_string(scene.voxel_size) + ",\"origin\":[" + std::to_string(lo[0]) + "," +
                  std::to_string(lo[1]) + "," + std::to_string(lo[2]) + "],\"bits\":" + std::to_string(8 * width) +
                  ",\"count\":" + std::to_string(scene.faces.size()) + ",\"observed\":" + std::to_string(observed) +
                  ",\"faces\":\"" + base64(bytes.data(), bytes.size()) + "\",\"paths\":[";
  for (std::size_t p = 0; p < scene.paths.size(); ++p) {
    const ScenePath& sp = scene.paths[p];
    j += (p ? ",{" : "{") + std::string("\"name\":") + tools::json_str(sp.name) + ",\"points\":[";
    for (std::size_t i = 0; i < sp.points.size(); ++i) {
      for (double v : sp.points[i])
        if (!std::isfinite(v)) fail(path, "scene: path '" + sp.name + "' point " + std::to_string(i) + " is not finite");
      for (int a = 0; a < 3; ++a) {
        if (i || a) j += ',';
        j += fmt_m(sp.points[i][a]);
      }
    }
    j += "]}";
  }
  return j + "]}";
}

}  // namespace

Scene scene_faces(const CoverageMetric& metric, double voxel_size) {
  std::vector<std::uint64_t> keys(metric.exposed_keys().begin(), metric.exposed_keys().end());
  std::sort(keys.begin(), keys.end());
  Scene scene;
  scene.voxel_size = voxel_size;
  scene.faces.reserve(keys.size());
  scene.observed.reserve(keys.size());
  for (auto k : keys) {
    scene.faces.push_back(CoverageMetric::face_of(k));
    scene.observed.push_back(metric.observed(scene.faces.back()));
  }
  return scene;
}

std::optional<std::string> three_js_missing() {
  const std::string dir = three_dir();
  if (dir.empty()) return "three.js was not configured into this build";
  for (const char* rel : {kThreeCore, kThreeModule, kOrbitControls})
    if (!std::ifstream(dir + "/" + rel, std::ios::binary)) return "three.js is not installed (no " + dir + "/" + rel + ")";
  return std::nullopt;
}

HtmlReportWritten write_html_report(const std::string& path, const HtmlReport& report) {
  const ReportTable& t = report.table;
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    if (t.rows[r].size() != t.header.size())
      fail(path, "table row " + std::to_string(r + 1) + " has " + std::to_string(t.rows[r].size()) + " cells, the header " +
                     std::to_string(t.header.size()));
  const std::string scene = script_safe_json(scene_json(path, report.scene));
  std::vector<std::string> pictures;
  for (const auto& p : report.pictures) {
    const std::string png = read_whole(path, p.file, "picture");
    if (png.size() < 8 || png.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) fail(path, "picture " + p.file + " is not a PNG file");
    pictures.push_back(base64(reinterpret_cast<const unsigned char*>(png.data()), png.size()));
  }
  HtmlReportWritten written;
  written.missing = three_js_missing();
  std::string core, module, orbit;
  if (!written.missing) {
    const std::string dir = three_dir();
    core = read_whole(path, dir + "/" + kThreeCore, "three.js file");
    module = read_whole(path, dir + "/" + kThreeModule, "three.js file");
    orbit = read_whole(path, dir + "/" + kOrbitControls, "three.js file");
  }
  namespace a = report_assets;
  std::string h;
  h.reserve(core.size() + module.size() + orbit.size() + scene.size() + 1024 * 64);
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
       "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" +
       html_escape(report.title) + "</title>\n<style>" + a::kStyle + "</style>\n</head>\n";
  // Without three.js the page says so and its status is final at once.
  h += std::string("<body data-report-status=\"") + (written.missing ? "no-3d" : "loading") +
       "\" data-frames-drawn=\"0\">\n<pre id=\"report-log\" data-errors=\"0\"></pre>\n<script>" + a::kErrorCapture + "</script>\n";
  h += "<header><h1>" + html_escape(report.title) + "</h1></header>\n<main>\n";
  h += "<h2>Results</h2>\n<div class=\"table-wrap\"><table id=\"results\">\n<thead><tr>";
  for (const auto& c : t.header) h += "<th>" + html_escape(c) + "</th>";
  h += "</tr></thead>\n<tbody>\n";
  for (const auto& row : t.rows) {
    h += "<tr>";
    for (const auto& c : row) h += (is_number(c) ? "<td class=\"num\">" : "<td>") + html_escape(c) + "</td>";
    h += "</tr>\n";
  }
  h += "</tbody></table></div>\n";
  if (written.missing)
    h += "<h2>The world in 3D</h2>\n<div id=\"view-missing\" class=\"notes\"><p>The 3D view of the world is not in this page: " +
         html_escape(*written.missing) +
         ". It needs the npm package three: run <code>npm ci --prefix tools/report</code> in excov's source tree (or "
         "<code>scripts/deps.sh</code>), then the same command that wrote this page again (a table resumes and only rewrites "
         "its report).</p></div>\n";
  else
    h += a::kViewHtml;
  if (!report.notes_html.empty()) h += "<h2>Notes</h2>\n<div class=\"notes\">" + report.notes_html + "</div>\n";
  if (!pictures.empty()) {
    h += "<h2>Pictures</h2>\n";
    for (std::size_t i = 0; i < pictures.size(); ++i) {
      const std::string cap = html_escape(report.pictures[i].caption);
      h += "<figure><img alt=\"" + cap + "\" src=\"data:image/png;base64," + pictures[i] + "\"><figcaption>" + cap +
           "</figcaption></figure>\n";
    }
  }
  if (written.missing) {
    h += "<footer>Written by excov-sim. Self-contained.</footer>\n</main>\n</body>\n</html>\n";
  } else {
    h += "<footer>Written by excov-sim. Self-contained: the 3D view uses three.js (MIT licence), copied into this page.</footer>\n</main>\n";
    h += "<script type=\"application/json\" id=\"scene-data\">" + scene + "</script>\n";
    h += "<script type=\"text/plain\" id=\"three-core\">" + script_safe_js(core) + "</script>\n";
    h += "<script type=\"text/plain\" id=\"three-module\">" + script_safe_js(module) + "</script>\n";
    h += "<script type=\"text/plain\" id=\"three-orbit\">" + script_safe_js(orbit) + "</script>\n";
    h += "<script type=\"module\">" + std::string(a::kViewer) + "</script>\n</body>\n</html>\n";
  }
  tools::write_file(path, h);
  return written;
}

}  // namespace excov::sim
