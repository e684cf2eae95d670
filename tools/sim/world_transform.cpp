#include "world_transform.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace excov::sim {

namespace {

using P3 = WorldTransform::P3;

// The quarter or half turn that takes the file's up axis to +z (a proper
// rotation: a right-handed file stays right-handed).
P3 turn_up(const std::string& up, const P3& p) {
  const double x = p[0], y = p[1], z = p[2];
  if (up == "y") return {x, -z, y};    // +90 degrees about x
  if (up == "-y") return {x, z, -y};   // -90 degrees about x
  if (up == "x") return {-z, y, x};    // -90 degrees about y
  if (up == "-x") return {z, y, -x};   // +90 degrees about y
  if (up == "-z") return {x, -y, -z};  // 180 degrees about x
  return p;
}

bool quarter(double deg) { return std::fmod(std::fabs(deg), 90.0) == 0; }

// Rz(yaw) Ry(pitch) Rx(roll) p.
P3 rotate_rpy(const std::array<double, 3>& rpy_deg, const P3& p) {
  const double r = rpy_deg[0] * M_PI / 180, pi = rpy_deg[1] * M_PI / 180, y = rpy_deg[2] * M_PI / 180;
  const double cr = std::cos(r), sr = std::sin(r), cp = std::cos(pi), sp = std::sin(pi), cy = std::cos(y), sy = std::sin(y);
  // Exact quarter turns: cos(pi / 2) is 6e-17, not 0.
  auto snap = [](double v) { return std::fabs(v) < 1e-15 ? 0.0 : v; };
  const double a[3][3] = {{snap(cy * cp), snap(cy * sp * sr - sy * cr), snap(cy * sp * cr + sy * sr)},
                          {snap(sy * cp), snap(sy * sp * sr + cy * cr), snap(sy * sp * cr - cy * sr)},
                          {snap(-sp), snap(cp * sr), snap(cp * cr)}};
  return {a[0][0] * p[0] + a[0][1] * p[1] + a[0][2] * p[2], a[1][0] * p[0] + a[1][1] * p[1] + a[1][2] * p[2],
          a[2][0] * p[0] + a[2][1] * p[1] + a[2][2] * p[2]};
}

}  // namespace

bool WorldTransform::set_units(const std::string& name) {
  unit_scale = 1;
  unit_divisor = 1;
  if (name == "m") return true;
  if (name == "cm") return unit_divisor = 100, true;
  if (name == "mm") return unit_divisor = 1000, true;
  if (name == "in") return unit_scale = 0.0254, true;
  return false;
}

P3 WorldTransform::apply(const P3& p0) const {
  P3 p = turn_up(up, p0);
  if (unit_scale != 1 || unit_divisor != 1)
    for (double& v : p) v = v * unit_scale / unit_divisor;
  if (rotate_deg != std::array<double, 3>{}) p = rotate_rpy(rotate_deg, p);
  if (yaw_deg != 0) p = rotate_rpy({0, 0, yaw_deg}, p);
  return {p[0] + translate[0], p[1] + translate[1], p[2] + translate[2]};
}

bool WorldTransform::axis_aligned() const {
  return quarter(rotate_deg[0]) && quarter(rotate_deg[1]) && quarter(rotate_deg[2]) && quarter(yaw_deg);
}

bool WorldTransform::identity() const {
  return up == "z" && unit_scale == 1 && unit_divisor == 1 && rotate_deg == std::array<double, 3>{} && yaw_deg == 0 &&
         translate == P3{};
}

std::optional<std::string> unit_hint(const std::array<double, 3>& sizes) {
  const double extent = std::max({sizes[0], sizes[1], sizes[2]});
  char box[96];
  std::snprintf(box, sizeof box, "%.4g x %.4g x %.4g m", sizes[0], sizes[1], sizes[2]);
  char b[320];
  if (extent > 1000) {
    std::snprintf(b, sizeof b,
                  "the geometry spans %s, over 1 km: if the file is in millimetres, add --units mm (%.4g x %.4g x %.4g m), "
                  "or --units cm for centimetres; --up sets its up axis",
                  box, sizes[0] / 1000, sizes[1] / 1000, sizes[2] / 1000);
    return std::string(b);
  }
  if (extent < 0.5) {
    std::snprintf(b, sizeof b,
                  "the geometry spans only %s, under 0.5 m: if the file is not in metres, --units or --scale sets its unit", box);
    return std::string(b);
  }
  return std::nullopt;
}

}  // namespace excov::sim
