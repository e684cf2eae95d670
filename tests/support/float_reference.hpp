// Floating-point reference geometry shared by the tests (never by the code
// under test): a pinhole camera at a lattice state, voxel face projection,
// point-in-quad, and the z-overlap interval of a moving body.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

namespace excov::test {

using V3 = std::array<double, 3>;
using Quad = std::array<std::array<double, 2>, 4>;

inline double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double norm(const V3& a) { return std::sqrt(dot(a, a)); }

// Camera centre and axes (right, down, forward), voxel units.
struct Cam {
  V3 c, x, y, z;
};

// The tiny config's camera (see support/tiny_table.hpp): level, 1 voxel
// ahead of the MAV voxel centre (mx, my, mz) along the heading (hx, hy).
inline Cam tiny_camera(double mx, double my, double mz, int hx, int hy) {
  const double n = std::hypot(hx, hy), cs = hx / n, sn = hy / n;
  return {{mx + 0.5 + cs, my + 0.5 + sn, mz + 0.5}, {sn, -cs, 0}, {0, 0, -1}, {cs, sn, 0}};
}

// Image coordinates of the corners (cyclic order) of face `dir` (0..5 =
// -x,+x,-y,+y,-z,+z) of voxel `key`, pinhole f, (cx, cy). Corners must be in
// front of the camera.
inline Quad project_face(const Cam& cam, const std::array<int, 3>& key, int dir, double f, double cx, double cy) {
  const int a = dir / 2, b = (a + 1) % 3, c = (a + 2) % 3;
  const double plane = dir % 2 ? key[a] + 1 : key[a];
  const int bs[4] = {0, 1, 1, 0}, cs[4] = {0, 0, 1, 1};
  Quad q;
  for (int i = 0; i < 4; ++i) {
    V3 p;
    p[a] = plane;
    p[b] = key[b] + bs[i];
    p[c] = key[c] + cs[i];
    const V3 r = sub(p, cam.c);
    const double Z = dot(r, cam.z);
    q[i] = {f * dot(r, cam.x) / Z + cx, f * dot(r, cam.y) / Z + cy};
  }
  return q;
}

// The closed cube of voxel `key` holds the camera centre: the MAV stands
// there, so by definition (docs/format.md 8.1) the voxel neither is in V_psi
// nor hides anything.
inline bool holds_camera(const Cam& cam, const std::array<int, 3>& key) {
  for (int a = 0; a < 3; ++a)
    if (cam.c[a] < key[a] || cam.c[a] > key[a] + 1) return false;
  return true;
}

// All four corners of face `dir` of voxel `key` are in front of the camera.
inline bool face_in_front(const Cam& cam, const std::array<int, 3>& key, int dir) {
  const int a = dir / 2, b = (a + 1) % 3, c = (a + 2) % 3;
  const int bs[4] = {0, 1, 1, 0}, cs[4] = {0, 0, 1, 1};
  for (int i = 0; i < 4; ++i) {
    V3 p;
    p[a] = dir % 2 ? key[a] + 1 : key[a];
    p[b] = key[b] + bs[i];
    p[c] = key[c] + cs[i];
    if (!(dot(sub(p, cam.c), cam.z) > 1e-9)) return false;
  }
  return true;
}

// Whether the ray through pixel centre (px, py) (pinhole f, cx, cy) meets
// the closed face `dir` of voxel `key` in front of the camera, by a 3D
// ray-plane hit: works for a face reaching behind the camera plane, where
// projecting its corners does not. `t` gets the depth of the hit; `on_edge`
// is set when the hit is within `tol` of the square's border.
inline bool ray_hits_face(const Cam& cam, const std::array<int, 3>& key, int dir, double px, double py, double f, double cx,
                          double cy, double& t, bool* on_edge = nullptr, double tol = 1e-9) {
  const int a = dir / 2;
  const double x = (px - cx) / f, y = (py - cy) / f;
  const V3 d{x * cam.x[0] + y * cam.y[0] + cam.z[0], x * cam.x[1] + y * cam.y[1] + cam.z[1], x * cam.x[2] + y * cam.y[2] + cam.z[2]};
  if (on_edge) *on_edge = false;
  if (d[a] == 0) return false;
  const double plane = dir % 2 ? key[a] + 1 : key[a];
  t = (plane - cam.c[a]) / d[a];
  if (!(t > 0)) return false;
  bool edge = false;
  for (int b = 0; b < 3; ++b) {
    if (b == a) continue;
    const double q = cam.c[b] + t * d[b];
    if (q < key[b] - tol || q > key[b] + 1 + tol) return false;
    if (std::fabs(q - key[b]) <= tol || std::fabs(q - key[b] - 1) <= tol) edge = true;
  }
  if (on_edge) *on_edge = edge;
  return true;
}

// Closed point-in-convex-quad test; `on_edge` (optional) is set when the
// point is within `tol` pixels of an edge line.
inline bool in_quad(const Quad& q, double px, double py, bool* on_edge = nullptr, double tol = 1e-9) {
  double area2 = 0;
  for (int i = 0; i < 4; ++i) area2 += q[i][0] * q[(i + 1) % 4][1] - q[(i + 1) % 4][0] * q[i][1];
  const double sgn = area2 > 0 ? 1 : -1;
  bool in = true, edge = false;
  for (int i = 0; i < 4; ++i) {
    const auto& p0 = q[i];
    const auto& p1 = q[(i + 1) % 4];
    const double cr = sgn * ((p1[0] - p0[0]) * (py - p0[1]) - (p1[1] - p0[1]) * (px - p0[0]));
    const double len = std::hypot(p1[0] - p0[0], p1[1] - p0[1]);
    if (std::fabs(cr) <= tol * std::max(1.0, len)) edge = true;
    else if (cr < 0) in = false;
  }
  if (on_edge) *on_edge = in && edge;
  return in;
}

// Parameters t in [0,1] of a move by dz voxels where a body of half height hh
// centred at z = 0.5 + t dz meets voxel layer [k, k+1]: false if none.
inline bool z_overlap(int k, double hh, double dz, double& t0, double& t1) {
  t0 = 0;
  t1 = 1;
  const double lo = k - hh - 0.5, hi = k + 1 + hh - 0.5;
  if (dz == 0) return !(0 < lo || 0 > hi);
  double a = lo / dz, b = hi / dz;
  if (a > b) std::swap(a, b);
  t0 = std::max(t0, a);
  t1 = std::min(t1, b);
  return t0 <= t1;
}

}  // namespace excov::test
