#include "html_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "json_string.hpp"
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

std::string three_file(const std::string& report, const char* rel) {
  const std::string dir = EXCOV_THREE_DIR;
  const std::string advice = ": run `npm ci --prefix tools/report` in the source tree (or scripts/deps.sh)";
  if (dir.empty()) fail(report, "three.js was not configured into this build" + advice + " and re-run cmake");
  const std::string file = dir + "/" + rel;
  if (!std::ifstream(file, std::ios::binary)) fail(report, "three.js is not installed (no " + file + ")" + advice);
  return read_whole(report, file, "three.js file");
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

bool is_number(const std::string& s) {
  if (s.empty()) return false;
  const char* b = s.c_str();
  char* end = nullptr;
  std::strtod(b, &end);
  return end != b && (*end == 0 || (end[0] == '%' && end[1] == 0));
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

const char* kStyle = R"css(
:root { --fg: #1d2330; --muted: #5b6475; --line: #d8dde6; --bg: #f6f7f9; }
* { box-sizing: border-box; }
body { margin: 0; font: 15px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; color: var(--fg); background: var(--bg); }
header, main { max-width: 1280px; margin: 0 auto; padding: 0 20px; }
header h1 { font-size: 22px; margin: 18px 0 10px; }
h2 { font-size: 17px; margin: 26px 0 8px; }
#view { position: relative; height: 68vh; min-height: 420px; border: 1px solid var(--line); border-radius: 6px; overflow: hidden; background: #eef1f5; }
#view canvas { display: block; width: 100%; height: 100%; }
.panel { position: absolute; background: rgba(255,255,255,0.88); border: 1px solid var(--line); border-radius: 6px; padding: 8px 10px; font-size: 13px; line-height: 1.6; }
#controls { left: 10px; top: 10px; }
#legend { right: 10px; top: 10px; max-width: 40%; }
#hint { left: 10px; bottom: 10px; color: var(--muted); font-size: 12px; padding: 4px 8px; }
.panel label { display: block; white-space: nowrap; cursor: pointer; }
.panel button { font: inherit; font-size: 12px; margin: 2px 4px 2px 0; padding: 1px 8px; }
.sw { display: inline-block; width: 12px; height: 12px; border-radius: 2px; vertical-align: -1px; margin-right: 5px; }
input[type=range] { vertical-align: middle; width: 130px; }
table#results { border-collapse: collapse; background: #fff; font-size: 14px; margin: 4px 0; }
#results th, #results td { border: 1px solid var(--line); padding: 4px 10px; text-align: left; }
#results th { background: #eef1f5; }
#results td.num { text-align: right; font-variant-numeric: tabular-nums; }
.table-wrap { overflow-x: auto; }
figure { display: inline-block; vertical-align: top; margin: 0 16px 16px 0; background: #fff; border: 1px solid var(--line); border-radius: 6px; padding: 8px; max-width: 100%; }
figure img { display: block; max-width: 100%; height: auto; image-rendering: pixelated; }
figcaption { color: var(--muted); font-size: 13px; margin-top: 6px; max-width: 600px; }
#report-log { display: none; margin: 10px 20px; color: #a40000; background: #fff0f0; border: 1px solid #e0a0a0; padding: 8px; white-space: pre-wrap; }
#report-log.has { display: block; }
.notes { max-width: 900px; }
footer { color: var(--muted); font-size: 12px; margin: 30px 0 20px; }
)css";

// Runs first (a classic script): records uncaught errors and console.error
// calls in #report-log, for people and for the browser test.
const char* kErrorCapture = R"js(
(function () {
  var n = 0;
  function record(msg) {
    var log = document.getElementById('report-log');
    n += 1;
    log.textContent += msg + '\n';
    log.className = 'has';
    log.setAttribute('data-errors', String(n));
    document.body.setAttribute('data-report-status', 'error');
  }
  window.excovRecordError = record;
  window.addEventListener('error', function (e) {
    record('error: ' + (e.message || (e.target && (e.target.src || e.target.href)) || 'unknown') + (e.filename ? ' (' + e.filename.slice(0, 60) + ':' + e.lineno + ')' : ''));
  }, true);
  window.addEventListener('unhandledrejection', function (e) {
    record('unhandled rejection: ' + (e.reason && e.reason.stack ? e.reason.stack : e.reason));
  });
  var original = console.error;
  console.error = function () {
    record('console.error: ' + Array.prototype.map.call(arguments, String).join(' '));
    return original.apply(console, arguments);
  };
})();
)js";

// The 3D view: loads the vendored three.js from Blob URLs (its relative and
// bare imports rewritten to those URLs), decodes the scene and draws it.
const char* kViewer = R"js(
const body = document.body;
const text = (id) => document.getElementById(id).textContent;
const blobUrl = (src) => URL.createObjectURL(new Blob([src], { type: 'text/javascript' }));
function rewriteImport(src, re, url, what) {
  let n = 0;
  const out = src.replace(re, (m, q) => { n += 1; return 'from ' + q + url + q; });
  if (n === 0) throw new Error('vendored three.js: no import of ' + what + ' to rewrite');
  return out;
}
const coreUrl = blobUrl(text('three-core'));
const threeUrl = blobUrl(rewriteImport(text('three-module'), /from\s*(['"])\.\/three\.core\.js\1/g, coreUrl, './three.core.js'));
const orbitUrl = blobUrl(rewriteImport(text('three-orbit'), /from\s*(['"])three\1/g, threeUrl, 'three'));
const THREE = await import(threeUrl);
const { OrbitControls } = await import(orbitUrl);

const data = JSON.parse(text('scene-data'));
const view = document.getElementById('view');
const s = data.voxel_size;

function decode(b64) {
  const bin = atob(b64);
  const u = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) u[i] = bin.charCodeAt(i);
  return u.buffer;
}
const raw = data.bits === 16 ? new Int16Array(decode(data.faces)) : new Int32Array(decode(data.faces));
const count = data.count;

// Corners of each face direction (-x, +x, -y, +y, -z, +z) on the unit cube,
// counter-clockwise seen from outside, so the free side is the front side.
const CORNERS = [
  [[0,0,0],[0,0,1],[0,1,1],[0,1,0]], [[1,0,0],[1,1,0],[1,1,1],[1,0,1]],
  [[0,0,0],[1,0,0],[1,0,1],[0,0,1]], [[0,1,0],[0,1,1],[1,1,1],[1,1,0]],
  [[0,0,0],[0,1,0],[1,1,0],[1,0,0]], [[0,0,1],[1,0,1],[1,1,1],[0,1,1]],
];
const SHADE = [0.80, 0.88, 0.72, 0.95, 0.62, 1.0];  // per direction, a fixed light
// Observed faces first, then unobserved: one geometry, two groups, two materials.
const order = new Uint32Array(count);
let nObs = 0;
for (let i = 0; i < count; i++) if (raw[4 * i + 3] & 8) order[nObs++] = i;
for (let i = 0, k = nObs; i < count; i++) if (!(raw[4 * i + 3] & 8)) order[k++] = i;
const pos = new Float32Array(count * 12), col = new Float32Array(count * 12);
const idx = count * 4 > 65535 ? new Uint32Array(count * 6) : new Uint16Array(count * 6);
const ox = data.origin[0], oy = data.origin[1], oz = data.origin[2];
let zMin = Infinity, zMax = -Infinity;
const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
for (let n = 0; n < count; n++) {
  const i = order[n], x = raw[4 * i], y = raw[4 * i + 1], z = raw[4 * i + 2], d = raw[4 * i + 3] & 7;
  const shade = SHADE[d] * (((x + y + z) & 1) ? 0.93 : 1.0);
  const c = CORNERS[d];
  for (let v = 0; v < 4; v++) {
    const p = 12 * n + 3 * v;
    pos[p] = (ox + x + c[v][0]) * s; pos[p + 1] = (oy + y + c[v][1]) * s; pos[p + 2] = (oz + z + c[v][2]) * s;
    col[p] = col[p + 1] = col[p + 2] = shade;
    for (let a = 0; a < 3; a++) { lo[a] = Math.min(lo[a], pos[p + a]); hi[a] = Math.max(hi[a], pos[p + a]); }
  }
  const q = 6 * n, b = 4 * n;
  idx[q] = b; idx[q + 1] = b + 1; idx[q + 2] = b + 2; idx[q + 3] = b; idx[q + 4] = b + 2; idx[q + 5] = b + 3;
}
const geometry = new THREE.BufferGeometry();
geometry.setAttribute('position', new THREE.BufferAttribute(pos, 3));
geometry.setAttribute('color', new THREE.BufferAttribute(col, 3));
geometry.setIndex(new THREE.BufferAttribute(idx, 1));
geometry.addGroup(0, nObs * 6, 0);
geometry.addGroup(nObs * 6, (count - nObs) * 6, 1);
geometry.computeBoundingSphere();

const cut = new THREE.Plane(new THREE.Vector3(0, 0, -1), Infinity);  // keeps z <= cut
const faceMaterial = (hex) => new THREE.MeshBasicMaterial({ color: hex, vertexColors: true, side: THREE.FrontSide, clippingPlanes: [cut] });
const observedMat = faceMaterial(0x3faa5c), unobservedMat = faceMaterial(0xd4574a);
const scene = new THREE.Scene();
scene.background = new THREE.Color().setRGB(0xee / 255, 0xf1 / 255, 0xf5 / 255, THREE.SRGBColorSpace);
const faces = new THREE.Mesh(geometry, [observedMat, unobservedMat]);
scene.add(faces);
scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(-0.4, -0.7, 1.0);
scene.add(sun);

// Paths: a tube of cylinders per path, a ball at the start, a cube at the end.
const PALETTE = ['#1f5fd6', '#ff8c00', '#8e44ad', '#00a5b8', '#e84393', '#6d6a00', '#7b4a2a', '#3d3d3d'];
if (!(count > 0)) { for (let a = 0; a < 3; a++) { lo[a] = 0; hi[a] = 1; } }
for (const p of data.paths)
  for (let i = 0; i + 2 < p.points.length; i += 3)
    for (let a = 0; a < 3; a++) { lo[a] = Math.min(lo[a], p.points[i + a]); hi[a] = Math.max(hi[a], p.points[i + a]); }
zMin = lo[2]; zMax = hi[2];
const radius = Math.max(s * 0.35, 0.025, 0.003 * Math.hypot(hi[0] - lo[0], hi[1] - lo[1]));
const unitCylinder = new THREE.CylinderGeometry(1, 1, 1, 10, 1, true);
const pathGroups = [];
const legendPaths = document.getElementById('legend-paths');
data.paths.forEach((p, k) => {
  const colour = PALETTE[k % PALETTE.length];
  const material = new THREE.MeshLambertMaterial({ color: colour });
  // Where walls hide it, the path still shows faintly (drawn last, no depth test).
  const ghost = new THREE.MeshBasicMaterial({ color: colour, transparent: true, opacity: 0.3, depthTest: false, depthWrite: false });
  const group = new THREE.Group();
  const pts = [];
  for (let i = 0; i + 2 < p.points.length; i += 3) pts.push(new THREE.Vector3(p.points[i], p.points[i + 1], p.points[i + 2]));
  const segs = [];
  let length = 0;
  for (let i = 1; i < pts.length; i++) {
    const l = pts[i].distanceTo(pts[i - 1]);
    if (l > 1e-9) { segs.push([pts[i - 1], pts[i], l]); length += l; }
  }
  if (segs.length > 0) {
    const tubes = new THREE.InstancedMesh(unitCylinder, material, segs.length);
    const m = new THREE.Matrix4(), qt = new THREE.Quaternion(), up = new THREE.Vector3(0, 1, 0);
    segs.forEach(([a, b, l], i) => {
      const dir = new THREE.Vector3().subVectors(b, a).divideScalar(l);
      qt.setFromUnitVectors(up, dir);
      m.compose(new THREE.Vector3().addVectors(a, b).multiplyScalar(0.5), qt, new THREE.Vector3(radius, l, radius));
      tubes.setMatrixAt(i, m);
    });
    const hidden = new THREE.InstancedMesh(unitCylinder, ghost, segs.length);
    hidden.instanceMatrix = tubes.instanceMatrix;
    hidden.renderOrder = 1;
    group.add(tubes, hidden);
  }
  if (pts.length > 0) {
    const start = new THREE.Mesh(new THREE.SphereGeometry(radius * 3, 16, 12), material);
    start.position.copy(pts[0]);
    const end = new THREE.Mesh(new THREE.BoxGeometry(radius * 5, radius * 5, radius * 5), material);
    end.position.copy(pts[pts.length - 1]);
    group.add(start, end);
  }
  scene.add(group);
  pathGroups.push(group);
  const label = document.createElement('label');
  const box = document.createElement('input');
  box.type = 'checkbox'; box.checked = true;
  box.addEventListener('change', () => { group.visible = box.checked; render(); });
  const sw = document.createElement('span');
  sw.className = 'sw'; sw.style.background = colour;
  label.append(box, sw, document.createTextNode(p.name + ' (' + length.toFixed(1) + ' m, ' + pts.length + ' states)'));
  legendPaths.append(label);
});

// Camera: oblique, from the south-west and above, the whole world in view.
const centre = new THREE.Vector3((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2);
const span = Math.max(0.5, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2);
const camera = new THREE.PerspectiveCamera(40, 1, span / 200, span * 20);
camera.up.set(0, 0, 1);
const renderer = new THREE.WebGLRenderer({ antialias: true });
renderer.localClippingEnabled = true;
renderer.setPixelRatio(window.devicePixelRatio || 1);
view.prepend(renderer.domElement);
const controls = new OrbitControls(camera, renderer.domElement);
// Fits the box lo..hi in the view: moves the camera along its direction
// until the corners' projections span 85 % of the view.
// A world taller than half its width (a statue, a tower) is seen from
// lower down, so that its sides and not its floor fill the view.
const tall = hi[2] - lo[2] > 0.5 * Math.max(hi[0] - lo[0], hi[1] - lo[1]);
function home(top) {
  const oblique = tall ? new THREE.Vector3(-0.3, -0.9, 0.45) : new THREE.Vector3(-0.3, -0.75, 1.25);
  const dir = (top ? new THREE.Vector3(0, -0.001, 1) : oblique).normalize();
  const corners = [];
  for (let k = 0; k < 8; k++) corners.push(new THREE.Vector3(k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]));
  let dist = span / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2));
  controls.target.copy(centre);
  for (let it = 0; it < 8; it++) {
    camera.position.copy(centre).addScaledVector(dir, dist);
    camera.lookAt(centre);
    camera.updateMatrixWorld();
    let extent = 0;
    for (const c of corners) {
      const v = c.clone().project(camera);
      extent = Math.max(extent, Math.abs(v.x), Math.abs(v.y));
    }
    dist *= Math.min(2, Math.max(0.5, extent / 0.85));
  }
  camera.position.copy(centre).addScaledVector(dir, dist);
  controls.update();
  render();
}
let frames = 0;
function render() {
  renderer.render(scene, camera);
  frames += 1;
  body.setAttribute('data-frames-drawn', String(frames));
}
function resize() {
  const w = Math.max(1, view.clientWidth), h = Math.max(1, view.clientHeight);
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  render();
}
controls.addEventListener('change', render);
new ResizeObserver(resize).observe(view);

// Controls panel.
const pct = count ? (100 * nObs / count).toFixed(1) : '0.0';
document.getElementById('n-observed').textContent = nObs.toLocaleString('en') + ' (' + pct + ' %)';
document.getElementById('n-unobserved').textContent = (count - nObs).toLocaleString('en');
const bind = (id, f) => document.getElementById(id).addEventListener('change', (e) => { f(e.target); render(); });
bind('show-observed', (e) => { observedMat.visible = e.checked; });
bind('show-unobserved', (e) => { unobservedMat.visible = e.checked; });
bind('cull', (e) => { observedMat.side = unobservedMat.side = e.checked ? THREE.FrontSide : THREE.DoubleSide; observedMat.needsUpdate = unobservedMat.needsUpdate = true; });
const slider = document.getElementById('cut');
const cutLabel = document.getElementById('cut-value');
slider.min = String(zMin); slider.max = String(zMax + s); slider.step = String(s); slider.value = slider.max;
function setCut(z) {
  slider.value = String(z);
  const top = Number(slider.value) >= Number(slider.max) - 1e-9;
  cut.constant = top ? Infinity : Number(slider.value) - 1e-4;
  cutLabel.textContent = top ? 'none' : Number(slider.value).toFixed(2) + ' m';
  render();
}
slider.addEventListener('input', () => setCut(Number(slider.value)));
document.getElementById('hide-ceiling').addEventListener('click', () => setCut(zMax - 2 * s));
document.getElementById('show-all').addEventListener('click', () => setCut(zMax + s));
document.getElementById('view-home').addEventListener('click', () => home(false));
document.getElementById('view-top').addEventListener('click', () => home(true));

resize();
home(false);

// Self-check for people and tests: how much of the first frame differs
// from the background (a small copy through a 2D canvas: no WebGL readback).
const probe = document.createElement('canvas');
probe.width = 256;
probe.height = Math.max(1, Math.round(256 * renderer.domElement.height / renderer.domElement.width));
const ctx = probe.getContext('2d', { willReadFrequently: true });
ctx.drawImage(renderer.domElement, 0, 0, probe.width, probe.height);
const px = ctx.getImageData(0, 0, probe.width, probe.height).data;
const bg = [0xee, 0xf1, 0xf5];
let lit = 0;
for (let i = 0; i < px.length; i += 4)
  if (Math.abs(px[i] - bg[0]) + Math.abs(px[i + 1] - bg[1]) + Math.abs(px[i + 2] - bg[2]) > 24) lit += 1;
body.setAttribute('data-lit-percent', (100 * lit / (probe.width * probe.height)).toFixed(1));
const external = () => performance.getEntriesByType('resource').filter((r) => !/^(data|blob):/.test(r.name)).map((r) => r.name);
body.setAttribute('data-external-requests', String(external().length));
if (body.getAttribute('data-report-status') !== 'error') body.setAttribute('data-report-status', lit > 0 ? 'drawn' : 'blank');
setTimeout(() => body.setAttribute('data-external-requests', String(external().length)), 500);
)js";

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

void write_html_report(const std::string& path, const HtmlReport& report) {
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
  const std::string core = three_file(path, kThreeCore), module = three_file(path, kThreeModule),
                    orbit = three_file(path, kOrbitControls);

  std::string h;
  h.reserve(core.size() + module.size() + orbit.size() + scene.size() + 1024 * 64);
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
       "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" +
       html_escape(report.title) + "</title>\n<style>" + kStyle + "</style>\n</head>\n";
  h += "<body data-report-status=\"loading\" data-frames-drawn=\"0\">\n<pre id=\"report-log\" data-errors=\"0\"></pre>\n<script>" +
       std::string(kErrorCapture) + "</script>\n";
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
  h += R"(<h2>The world in 3D</h2>
<div id="view">
<div id="controls" class="panel">
<label><input type="checkbox" id="show-observed" checked><span class="sw" style="background:#3faa5c"></span>observed <span id="n-observed"></span></label>
<label><input type="checkbox" id="show-unobserved" checked><span class="sw" style="background:#d4574a"></span>not observed <span id="n-unobserved"></span></label>
<label title="Faces are drawn from their free side only, so near walls do not hide the rooms behind them"><input type="checkbox" id="cull" checked>see into rooms</label>
<label>cut above <input type="range" id="cut"> <span id="cut-value">none</span></label>
<button id="hide-ceiling">hide ceiling</button><button id="show-all">show all</button><br>
<button id="view-home">oblique view</button><button id="view-top">top view</button>
</div>
<div id="legend" class="panel"><b>flown paths</b> (ball: start, cube: end)<div id="legend-paths"></div></div>
<div id="hint" class="panel">drag: orbit &middot; right-drag or shift-drag: pan &middot; wheel: zoom</div>
</div>
)";
  if (!report.notes_html.empty()) h += "<h2>Notes</h2>\n<div class=\"notes\">" + report.notes_html + "</div>\n";
  if (!pictures.empty()) {
    h += "<h2>Pictures</h2>\n";
    for (std::size_t i = 0; i < pictures.size(); ++i) {
      const std::string cap = html_escape(report.pictures[i].caption);
      h += "<figure><img alt=\"" + cap + "\" src=\"data:image/png;base64," + pictures[i] + "\"><figcaption>" + cap +
           "</figcaption></figure>\n";
    }
  }
  h += "<footer>Written by excov-sim. Self-contained: the 3D view uses three.js (MIT licence), copied into this page.</footer>\n</main>\n";
  h += "<script type=\"application/json\" id=\"scene-data\">" + scene + "</script>\n";
  h += "<script type=\"text/plain\" id=\"three-core\">" + script_safe_js(core) + "</script>\n";
  h += "<script type=\"text/plain\" id=\"three-module\">" + script_safe_js(module) + "</script>\n";
  h += "<script type=\"text/plain\" id=\"three-orbit\">" + script_safe_js(orbit) + "</script>\n";
  h += "<script type=\"module\">" + std::string(kViewer) + "</script>\n</body>\n</html>\n";
  tools::write_file(path, h);
}

}  // namespace excov::sim
