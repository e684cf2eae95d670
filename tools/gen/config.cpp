#include "config.hpp"

#include "tool_errors.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>

namespace excov::gen {

int Config::lattice_voxels() const { return static_cast<int>(std::lround(lattice_spacing / voxel_size)); }

namespace {
// Shortest round-trip decimal of v as mantissa * 10^exp10, if it fits.
bool as_decimal(double v, long long& mant, int& exp10) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  std::string s(buf, r.ptr);
  const auto e = s.find('e');
  exp10 = std::stoi(s.substr(e + 1));
  std::string digits;
  for (char ch : s.substr(0, e))
    if (ch != '.') digits += ch;
  const bool neg = !digits.empty() && digits[0] == '-';
  if (neg) digits.erase(0, 1);
  if (digits.size() > 17) return false;
  exp10 -= static_cast<int>(digits.size()) - 1;
  mant = std::stoll(digits) * (neg ? -1 : 1);
  return true;
}
}  // namespace

double decimal_ratio(double a, double b) {
  long long ma, mb;
  int ea, eb;
  if (!as_decimal(a, ma, ea) || !as_decimal(b, mb, eb) || mb == 0) return a / b;
  // (ma / mb) * 10^(ea - eb) with both operands exact integers below 2^53:
  // IEEE division of exact operands is correctly rounded.
  int d = ea - eb;
  long double num = static_cast<long double>(ma), den = static_cast<long double>(mb);
  for (; d > 0; --d) num *= 10;
  for (; d < 0; ++d) den *= 10;
  if (std::fabs(num) >= 9007199254740992.0L || std::fabs(den) >= 9007199254740992.0L) return a / b;
  return static_cast<double>(num) / static_cast<double>(den);
}

namespace {

std::string where(const std::string& origin, const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  if (m.line < 0) return origin;
  return origin + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

std::string show(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list of " + std::to_string(n.size());
  return "a map";
}

class Reader {
 public:
  explicit Reader(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& field, const std::string& expected,
                         const std::string& got) const {
    throw ConfigError(where(origin_, at) + ": field '" + field + "': expected " + expected + ", got " + got);
  }

  // A map with exactly the allowed keys (unknown keys are typos, not extensions).
  void check_map(const YAML::Node& n, const std::string& field, std::initializer_list<const char*> allowed) const {
    if (!n.IsMap()) fail(n, field.empty() ? "(top level)" : field, "a map", show(n));
    std::set<std::string> ok(allowed.begin(), allowed.end());
    std::map<std::string, YAML::Mark> seen;  // a key given twice: YAML readers disagree on which wins
    for (const auto& kv : n) {
      const std::string key = kv.first.Scalar();
      if (!ok.count(key)) {
        std::string list;
        for (const auto* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(kv.first, join(field, key), "one of the known fields (" + list + ")", "unknown field '" + key + "'");
      }
      if (const auto [it, fresh] = seen.emplace(key, kv.first.Mark()); !fresh)
        fail(kv.first, join(field, key), "each field once", "a second '" + key + "' (the first is on line " +
                                                                 std::to_string(it->second.line + 1) + ")");
    }
  }

  YAML::Node get(const YAML::Node& map, const std::string& field, const char* key, bool required = true) const {
    YAML::Node n = map[key];
    if (required && !n.IsDefined()) fail(map, join(field, key), "this required field", "nothing (missing)");
    return n;
  }

  double number(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) fail(n, field, "a number", show(n));
    try {
      std::size_t used = 0;
      const std::string s = n.Scalar();
      const double v = std::stod(s, &used);
      if (used != s.size() || !std::isfinite(v)) throw std::invalid_argument(s);
      return v;
    } catch (const std::exception&) {
      fail(n, field, "a number", show(n));
    }
  }

  int integer(const YAML::Node& n, const std::string& field) const {
    const double v = number(n, field);
    if (v != std::floor(v) || std::fabs(v) > 1e9) fail(n, field, "a whole number", show(n));
    return static_cast<int>(v);
  }

  bool boolean(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) fail(n, field, "true or false", show(n));
    const std::string s = n.Scalar();
    if (s == "true") return true;
    if (s == "false") return false;
    fail(n, field, "true or false", show(n));
  }

  std::vector<double> numbers(const YAML::Node& n, const std::string& field, std::size_t min_n, std::size_t max_n) const {
    const std::string want = min_n == max_n ? "a list of " + std::to_string(min_n) + " numbers"
                                            : "a list of " + std::to_string(min_n) + " to " + std::to_string(max_n) + " numbers";
    if (!n.IsSequence() || n.size() < min_n || n.size() > max_n) fail(n, field, want, show(n));
    std::vector<double> out;
    for (std::size_t i = 0; i < n.size(); ++i) out.push_back(number(n[i], field + "[" + std::to_string(i) + "]"));
    return out;
  }

  double positive(const YAML::Node& map, const std::string& field, const char* key) const {
    const YAML::Node n = get(map, field, key);
    const double v = number(n, join(field, key));
    if (!(v > 0)) fail(n, join(field, key), "a number > 0", show(n));
    return v;
  }

  static std::string join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }

 private:
  std::string origin_;
};

std::array<double, 3> triple(const Reader& r, const YAML::Node& n, const std::string& field) {
  const auto v = r.numbers(n, field, 3, 3);
  return {v[0], v[1], v[2]};
}

}  // namespace

Config parse_config(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                      ": not valid YAML: " + e.msg);
  }
  const Reader r(origin);
  if (!root.IsMap()) r.fail(root, "(top level)", "a map of fields", show(root));
  r.check_map(root, "", {"name", "camera", "camera_to_body", "voxel_size", "lattice_spacing", "yaws", "body",
                         "motion", "coverage", "sensor_model", "planner"});
  Config c;
  if (const auto n = r.get(root, "", "name", false); n.IsDefined()) {
    if (!n.IsScalar()) r.fail(n, "name", "a string", show(n));
    c.name = n.Scalar();
  }

  // camera
  const YAML::Node cam = r.get(root, "", "camera");
  r.check_map(cam, "camera", {"width", "height", "fx", "fy", "cx", "cy", "distortion", "depth_range", "coverage_range"});
  for (auto [key, out] : {std::pair{"width", &c.camera.width}, std::pair{"height", &c.camera.height}}) {
    const YAML::Node n = r.get(cam, "camera", key);
    *out = r.integer(n, std::string("camera.") + key);
    if (*out < 1 || *out > 16384) r.fail(n, std::string("camera.") + key, "a pixel count in [1, 16384]", show(n));
  }
  c.camera.fx = r.positive(cam, "camera", "fx");
  c.camera.fy = r.positive(cam, "camera", "fy");
  c.camera.cx = r.number(r.get(cam, "camera", "cx"), "camera.cx");
  c.camera.cy = r.number(r.get(cam, "camera", "cy"), "camera.cy");
  {
    // The field of view must be under 180 degrees: the principal point inside
    // the image keeps every image corner in front of the camera.
    const YAML::Node ncx = cam["cx"], ncy = cam["cy"];
    if (c.camera.cx < -0.5 || c.camera.cx > c.camera.width - 0.5)
      r.fail(ncx, "camera.cx", "a principal point inside the image, [-0.5, width-0.5]", show(ncx));
    if (c.camera.cy < -0.5 || c.camera.cy > c.camera.height - 0.5)
      r.fail(ncy, "camera.cy", "a principal point inside the image, [-0.5, height-0.5]", show(ncy));
  }
  if (const auto n = r.get(cam, "camera", "distortion", false); n.IsDefined()) {
    c.camera.distortion = r.numbers(n, "camera.distortion", 4, 8);
    if (c.camera.distortion.size() == 6 || c.camera.distortion.size() == 7)
      r.fail(n, "camera.distortion", "4, 5 or 8 coefficients (OpenCV k1 k2 p1 p2 [k3 [k4 k5 k6]])", show(n));
    bool any = false;
    for (double d : c.camera.distortion) any |= d != 0;
    if (!any) c.camera.distortion.clear();
  }
  {
    const YAML::Node n = r.get(cam, "camera", "depth_range");
    const auto v = r.numbers(n, "camera.depth_range", 2, 2);
    if (!(v[0] > 0)) r.fail(n, "camera.depth_range", "near > 0", show(n[0]));
    if (!(v[0] < v[1])) r.fail(n, "camera.depth_range", "near < far", "[" + n[0].Scalar() + ", " + n[1].Scalar() + "]");
    if (v[1] > 100) r.fail(n, "camera.depth_range", "far <= 100 m", n[1].Scalar());
    // Every corner of a frustum voxel must be in front of the camera; checked
    // against voxel_size below.
    c.camera.depth_near = v[0];
    c.camera.depth_far = v[1];
  }
  c.camera.coverage_far = c.camera.depth_far;
  if (const auto n = r.get(cam, "camera", "coverage_range", false); n.IsDefined()) {
    c.camera.coverage_far = r.number(n, "camera.coverage_range");
    if (!(c.camera.coverage_far > c.camera.depth_near && c.camera.coverage_far <= c.camera.depth_far))
      r.fail(n, "camera.coverage_range", "a distance in (near, far] of camera.depth_range", show(n));
  }

  // camera mount
  if (const auto m = r.get(root, "", "camera_to_body", false); m.IsDefined()) {
    r.check_map(m, "camera_to_body", {"translation", "rotation_rpy_deg"});
    if (const auto n = r.get(m, "camera_to_body", "translation", false); n.IsDefined())
      c.camera_to_body.translation = triple(r, n, "camera_to_body.translation");
    if (const auto n = r.get(m, "camera_to_body", "rotation_rpy_deg", false); n.IsDefined()) {
      c.camera_to_body.rotation_rpy_deg = triple(r, n, "camera_to_body.rotation_rpy_deg");
      for (double a : c.camera_to_body.rotation_rpy_deg)
        if (std::fabs(a) > 90) r.fail(n, "camera_to_body.rotation_rpy_deg", "angles in [-90, 90] degrees", show(n));
    }
  }

  // grid and lattice
  c.voxel_size = r.positive(root, "", "voxel_size");
  {
    const YAML::Node n = r.get(root, "", "lattice_spacing");
    c.lattice_spacing = r.positive(root, "", "lattice_spacing");
    const double k = c.lattice_spacing / c.voxel_size;
    if (std::fabs(k - std::round(k)) > 1e-9 * k || std::round(k) < 1)
      r.fail(n, "lattice_spacing", "an integer multiple of voxel_size " + root["voxel_size"].Scalar() + " m",
             show(n) + " (" + std::to_string(k) + " voxels)");
  }
  if (c.camera.depth_near < c.voxel_size)
    r.fail(cam["depth_range"], "camera.depth_range", "near >= voxel_size (" + root["voxel_size"].Scalar() +
           " m), so that every face of a frustum voxel lies in front of the camera", cam["depth_range"][0].Scalar());
  if (c.camera.depth_far / c.voxel_size > 2000)
    r.fail(root["voxel_size"], "voxel_size", "at most 2000 voxels across the depth range", show(root["voxel_size"]));

  // yaws
  {
    const YAML::Node y = r.get(root, "", "yaws");
    r.check_map(y, "yaws", {"count", "angles_deg"});
    const YAML::Node cnt = y["count"], ang = y["angles_deg"];
    if (cnt.IsDefined() == ang.IsDefined())
      r.fail(y, "yaws", "exactly one of yaws.count or yaws.angles_deg", cnt.IsDefined() ? "both" : "neither");
    if (cnt.IsDefined()) {
      c.yaws.count = r.integer(cnt, "yaws.count");
      if (c.yaws.count != 4 && c.yaws.count != 8 && c.yaws.count != 16)
        r.fail(cnt, "yaws.count", "4, 8 or 16 (integer-vector headings)", show(cnt));
    } else {
      if (!ang.IsSequence() || ang.size() == 0) r.fail(ang, "yaws.angles_deg", "a non-empty list of angles", show(ang));
      c.yaws.angles_deg = r.numbers(ang, "yaws.angles_deg", 1, 720);
      for (std::size_t i = 0; i < c.yaws.angles_deg.size(); ++i) {
        const double a = c.yaws.angles_deg[i];
        // The file stores integer micro-degrees: angles must stay distinct and below 360 there.
        if (a < 0 || std::llround(a * 1e6) >= 360'000'000)
          r.fail(ang[i], "yaws.angles_deg[" + std::to_string(i) + "]", "an angle in [0, 360)", show(ang[i]));
        if (i > 0 && std::llround(a * 1e6) <= std::llround(c.yaws.angles_deg[i - 1] * 1e6))
          r.fail(ang[i], "yaws.angles_deg[" + std::to_string(i) + "]",
                 "angles in increasing order, at least 1e-6 degrees apart", show(ang[i]));
      }
    }
  }

  // body
  {
    const YAML::Node b = r.get(root, "", "body");
    r.check_map(b, "body", {"shape", "radius", "height", "size"});
    const YAML::Node s = r.get(b, "body", "shape");
    if (!s.IsScalar() || (s.Scalar() != "cylinder" && s.Scalar() != "box"))
      r.fail(s, "body.shape", "'cylinder' or 'box'", show(s));
    if (s.Scalar() == "cylinder") {
      c.body.shape = BodyShape::kCylinder;
      if (b["size"].IsDefined()) r.fail(b["size"], "body.size", "no size for a cylinder (use radius, height)", show(b["size"]));
      c.body.radius = r.positive(b, "body", "radius");
      c.body.height = r.positive(b, "body", "height");
    } else {
      c.body.shape = BodyShape::kBox;
      if (b["radius"].IsDefined()) r.fail(b["radius"], "body.radius", "no radius for a box (use size)", show(b["radius"]));
      if (b["height"].IsDefined()) r.fail(b["height"], "body.height", "no height for a box (size is length, width, height)", show(b["height"]));
      const YAML::Node n = r.get(b, "body", "size");
      c.body.box_size = triple(r, n, "body.size");
      for (double v : c.body.box_size)
        if (!(v > 0)) r.fail(n, "body.size", "three lengths > 0", show(n));
      c.body.height = c.body.box_size[2];
    }
  }

  // motion
  {
    const YAML::Node m = r.get(root, "", "motion");
    r.check_map(m, "motion", {"speed", "yaw_rate_deg", "vertical_moves", "max_step"});
    c.motion.speed = r.positive(m, "motion", "speed");
    c.motion.yaw_rate_deg = r.positive(m, "motion", "yaw_rate_deg");
    if (const auto n = r.get(m, "motion", "vertical_moves", false); n.IsDefined())
      c.motion.vertical_moves = r.boolean(n, "motion.vertical_moves");
    if (const auto n = r.get(m, "motion", "max_step", false); n.IsDefined()) {
      c.motion.max_step = r.integer(n, "motion.max_step");
      if (c.motion.max_step < 1 || c.motion.max_step > 8) r.fail(n, "motion.max_step", "a step count in [1, 8]", show(n));
    }
  }

  // coverage rules
  {
    const YAML::Node cv = r.get(root, "", "coverage");
    r.check_map(cv, "coverage", {"theta_max_deg", "min_pixels"});
    const YAML::Node t = r.get(cv, "coverage", "theta_max_deg");
    c.theta_max_deg = r.number(t, "coverage.theta_max_deg");
    if (!(c.theta_max_deg > 0 && std::llround(c.theta_max_deg * 1e6) < 90'000'000)) r.fail(t, "coverage.theta_max_deg", "an angle in (0, 90) degrees", show(t));
    const YAML::Node p = r.get(cv, "coverage", "min_pixels");
    c.min_face_pixels = r.integer(p, "coverage.min_pixels");
    if (c.min_face_pixels < 1) r.fail(p, "coverage.min_pixels", "a pixel count >= 1", show(p));
  }

  // sensor model (optional; the simulator's mapping)
  if (const auto sm = r.get(root, "", "sensor_model", false); sm.IsDefined()) {
    r.check_map(sm, "sensor_model", {"sigma", "p_occupied", "p_free", "clamp"});
    if (const auto n = r.get(sm, "sensor_model", "sigma", false); n.IsDefined()) {
      c.sensor.sigma = r.number(n, "sensor_model.sigma");
      if (!(c.sensor.sigma >= 0 && c.sensor.sigma < c.camera.depth_far))
        r.fail(n, "sensor_model.sigma", "a distance in [0, far of camera.depth_range) metres", show(n));
    }
    if (const auto n = r.get(sm, "sensor_model", "p_occupied", false); n.IsDefined()) {
      c.sensor.p_occupied = r.number(n, "sensor_model.p_occupied");
      if (!(c.sensor.p_occupied > 0.5 && c.sensor.p_occupied < 1))
        r.fail(n, "sensor_model.p_occupied", "a probability in (0.5, 1)", show(n));
    }
    if (const auto n = r.get(sm, "sensor_model", "p_free", false); n.IsDefined()) {
      c.sensor.p_free = r.number(n, "sensor_model.p_free");
      if (!(c.sensor.p_free > 0 && c.sensor.p_free < 0.5)) r.fail(n, "sensor_model.p_free", "a probability in (0, 0.5)", show(n));
    }
    if (const auto n = r.get(sm, "sensor_model", "clamp", false); n.IsDefined()) {
      const auto v = r.numbers(n, "sensor_model.clamp", 2, 2);
      if (!(v[0] > 0 && v[0] < 0.5 && v[1] > 0.5 && v[1] < 1))
        r.fail(n, "sensor_model.clamp", "[min, max] probabilities with 0 < min < 0.5 < max < 1", show(n));
      c.sensor.clamp_min = v[0];
      c.sensor.clamp_max = v[1];
    }
  }

  // planner (optional; excov-sim's planner, not table geometry)
  if (const auto pl = r.get(root, "", "planner", false); pl.IsDefined()) {
    r.check_map(pl, "planner", {"lambda", "kappa", "samples", "solver", "time_limit_s", "replan_fraction", "min_gain", "seed",
                                "finish_samples", "finish_min_faces", "far_goals", "far_min_gain"});
    auto& p = c.planner;
    if (const auto n = r.get(pl, "planner", "lambda", false); n.IsDefined()) {
      p.lambda_per_s = r.number(n, "planner.lambda");
      if (!(p.lambda_per_s >= 0)) r.fail(n, "planner.lambda", "a rate >= 0 per second", show(n));
    }
    if (const auto n = r.get(pl, "planner", "kappa", false); n.IsDefined()) {
      p.kappa = r.number(n, "planner.kappa");
      if (!(p.kappa >= 1)) r.fail(n, "planner.kappa", "a budget factor >= 1", show(n));
    }
    if (const auto n = r.get(pl, "planner", "samples", false); n.IsDefined()) {
      p.samples = r.integer(n, "planner.samples");
      if (p.samples < 1 || p.samples > 1000) r.fail(n, "planner.samples", "a state count in [1, 1000]", show(n));
    }
    if (const auto n = r.get(pl, "planner", "solver", false); n.IsDefined()) {
      if (!n.IsScalar() || (n.Scalar() != "heuristic" && n.Scalar() != "cbc"))
        r.fail(n, "planner.solver", "'heuristic' or 'cbc'", show(n));
      p.solver = n.Scalar();
    }
    if (const auto n = r.get(pl, "planner", "time_limit_s", false); n.IsDefined()) {
      p.time_limit_s = r.number(n, "planner.time_limit_s");
      if (!(p.time_limit_s > 0)) r.fail(n, "planner.time_limit_s", "a time > 0 seconds", show(n));
    }
    if (const auto n = r.get(pl, "planner", "replan_fraction", false); n.IsDefined()) {
      p.replan_fraction = r.number(n, "planner.replan_fraction");
      if (!(p.replan_fraction >= 0 && p.replan_fraction <= 1))
        r.fail(n, "planner.replan_fraction", "a fraction in [0, 1]", show(n));
    }
    if (const auto n = r.get(pl, "planner", "finish_samples", false); n.IsDefined()) {
      p.finish_samples = r.integer(n, "planner.finish_samples");
      if (p.finish_samples < 0 || p.finish_samples > 100000)
        r.fail(n, "planner.finish_samples", "a state count in [0, 100000] (0: stop when exploration is done)", show(n));
    }
    if (const auto n = r.get(pl, "planner", "finish_min_faces", false); n.IsDefined()) {
      p.finish_min_faces = r.integer(n, "planner.finish_min_faces");
      if (p.finish_min_faces < 1) r.fail(n, "planner.finish_min_faces", "a face count >= 1", show(n));
    }
    if (const auto n = r.get(pl, "planner", "far_goals", false); n.IsDefined())
      p.far_goals = r.boolean(n, "planner.far_goals");
    if (const auto n = r.get(pl, "planner", "far_min_gain", false); n.IsDefined()) {
      p.far_min_gain = r.integer(n, "planner.far_min_gain");
      if (p.far_min_gain < 0) r.fail(n, "planner.far_min_gain", "a voxel count >= 0", show(n));
    }
    if (const auto n = r.get(pl, "planner", "min_gain", false); n.IsDefined()) {
      p.min_gain = r.integer(n, "planner.min_gain");
      if (p.min_gain < 0) r.fail(n, "planner.min_gain", "a voxel count >= 0", show(n));
    }
    if (const auto n = r.get(pl, "planner", "seed", false); n.IsDefined()) {
      // Not r.integer: a 32-bit seed goes past its 1e9 bound.
      const double v = r.number(n, "planner.seed");
      if (v != std::floor(v) || v < 0 || v > 4294967295.0)
        r.fail(n, "planner.seed", "a whole number in [0, 4294967295]", show(n));
      p.seed = static_cast<std::uint32_t>(v);
    }
  }
  return c;
}

Config load_config(const std::filesystem::path& path) {
  std::ifstream f = tools::open_input(path.string(), "config file");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_config(ss.str(), path.string());
}

}  // namespace excov::gen
