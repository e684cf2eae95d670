// The experiment's report as one self-contained HTML page: the
// results table, the PNG pictures and an interactive 3D view of the world's
// exposed faces (observed green, unobserved red) with the flown paths.
//
// The page works offline and makes no network request when viewed: the
// pictures are data: URIs, the faces and paths are inline (faces as a base64
// Int16/Int32 array, 8 or 16 bytes a face), and three.js (npm package
// `three`, pinned in tools/report/package.json) is copied into the page when
// it is written and loaded from Blob URLs. The three.js folder is baked in at
// build time (EXCOV_THREE_DIR, tools/report/node_modules/three by default;
// the environment variable EXCOV_THREE_DIR overrides it when the page is
// written); `npm ci --prefix tools/report` (or scripts/deps.sh) fills it.
// Without it the page is written without the 3D view and says why and how
// to add it. The page's style, scripts and 3D view's markup are the files
// in tools/report/, embedded at build time.
//
// The page reports on itself for tests: <body data-report-status> is
// "loading", then "drawn" (or "blank", or "error"), or "no-3d" from the
// start when three.js was missing; data-frames-drawn counts
// the 3D frames drawn, data-lit-percent how much of the first frame is not
// background, data-external-requests the resources loaded that were not
// data: or blob: URLs; uncaught errors, failed loads and console.error calls
// go into <pre id="report-log" data-errors="N">. The table is
// <table id="results">, a cell per string, in order.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "coverage_metric.hpp"

namespace excov::sim {

// The table as written to results.csv: the same strings, cell for cell.
struct ReportTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  // each as long as header
};

// A PNG file, embedded in the page as a data: URI, and its caption (text).
struct ReportPicture {
  std::string file;
  std::string caption;
};

// A flown path: its name (the legend's) and its positions in metres, in
// flight order.
struct ScenePath {
  std::string name;
  std::vector<std::array<double, 3>> points;
};

// The 3D view. A face is the square on side `dir` of its voxel's cube
// [k s, (k+1) s]^3 (Face: dir 0..5 = -x, +x, -y, +y, -z, +z), facing out of
// the voxel; observed[i] says whether faces[i] was observed.
struct Scene {
  double voxel_size = 0.1;  // s, metres
  std::vector<Face> faces;
  std::vector<bool> observed;  // as long as faces
  std::vector<ScenePath> paths;
};

struct HtmlReport {
  std::string title;       // text
  std::string notes_html;  // HTML, inserted as given: metric definition, config, seeds, commit
  ReportTable table;
  std::vector<ReportPicture> pictures;
  Scene scene;
};

// Every exposed face of `metric`, observed or not, in key order, with
// observed set from the metric; `paths` empty.
Scene scene_faces(const CoverageMetric& metric, double voxel_size);

// Why the 3D view cannot be drawn (three.js not configured or not
// installed), or nothing when it can.
std::optional<std::string> three_js_missing();

struct HtmlReportWritten {
  std::optional<std::string> missing;  // set: written without the 3D view, and why
};

// Writes the page to `path` atomically (tools/common/report_file.hpp).
// Throws std::runtime_error naming the file on any error: a picture that is
// missing or not a PNG, a table row of the wrong length, faces and observed
// of different lengths, the page not writable. Without three.js it writes
// the page without the 3D view and says so in the result.
HtmlReportWritten write_html_report(const std::string& path, const HtmlReport& report);

}  // namespace excov::sim
