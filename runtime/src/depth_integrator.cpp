#include "excov/runtime/depth_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <thread>

namespace excov {

std::int16_t log_odds_256(double p) { return static_cast<std::int16_t>(std::lround(256.0 * std::log(p / (1 - p)))); }

namespace {

Error bad(std::string what) { return {ErrorCode::kBadArgument, "depth integrator: " + std::move(what)}; }

// Where a beam's free part ends: at its return, within the depth image's
// float rounding (a return on a cell boundary may come back up to 2^-24 z
// short of it, and the cell in front must not be taken for the surface).
inline double free_until(double z) { return z + 1e-6 * (1 + z); }

// A pixel's depth in metres: > 0 a return, +inf no return, 0 nothing.
inline double pixel_depth(const DepthFrame& f, const std::uint8_t* row, int u, const BeamModel& m, const DepthValidity& v) {
  double d;
  if (f.encoding == DepthEncoding::kFloat32Metres) {
    float x;
    std::memcpy(&x, row + static_cast<std::size_t>(u) * 4, 4);
    d = x;
  } else {
    std::uint16_t x;
    std::memcpy(&x, row + static_cast<std::size_t>(u) * 2, 2);
    d = x * 0.001;
  }
  if (!(d > 0) || d < v.min_range) return 0;  // NaN, -inf, 0, too near
  if (d > m.max_range) return v.clear_no_return ? std::numeric_limits<double>::infinity() : 0;
  return d;
}

// The camera and the cube in voxel units.
struct Beams {
  Beams(std::uint32_t voxel_um, const DepthPose& p, int r)
      : s(voxel_um / 1e6), o{p.centre[0] / s, p.centre[1] / s, p.centre[2] / s},
        c{static_cast<int>(std::floor(o[0])), static_cast<int>(std::floor(o[1])), static_cast<int>(std::floor(o[2]))},
        n(2 * r + 1), stride{1, n, std::int64_t{n} * n}, camera_cell((static_cast<std::int64_t>(r) * n + r) * n + r) {}
  // The beam's direction in the world: R_wc (x, y, 1).
  static void direction(const DepthPose& p, const PixelRay& ray, double d[3]) {
    for (int a = 0; a < 3; ++a) d[a] = p.R_wc[3 * a] * ray.x + p.R_wc[3 * a + 1] * ray.y + p.R_wc[3 * a + 2] * 1.0;
  }
  double s;
  double o[3];
  int c[3];
  int n;
  std::int64_t stride[3];
  std::int64_t camera_cell;
};

// The widest band behind a return of depth 0..max_range: the noise is a
// quadratic in depth, so at an end of the range or at its vertex.
double widest_band(const BeamModel& m) {
  const double vertex = std::clamp(m.noise.c, 0.0, m.max_range);
  return std::max({m.band(0), m.band(m.max_range), m.band(vertex)});
}

// The cube's half size: the farthest a beam goes, the range and the band
// beyond it along the longest ray (depth is along the optical axis, so a
// ray (x, y, 1) goes |(x, y, 1)| times as far), and two cells.
int cube_radius(std::uint32_t voxel_um, const BeamModel& m, double longest_ray) {
  const double s = voxel_um / 1e6;
  return static_cast<int>(std::ceil((m.max_range / s + widest_band(m) / s) * longest_ray)) + 2;
}

}  // namespace

Result<DepthIntegrator> DepthIntegrator::pinhole(const DepthIntrinsics& k, const BeamModel& model, const DepthValidity& v) {
  if (!(std::isfinite(k.fx) && std::isfinite(k.fy) && std::isfinite(k.cx) && std::isfinite(k.cy)) || !(k.fx > 0) ||
      !(k.fy > 0))
    return bad("intrinsics: expected finite fx, fy > 0 and finite cx, cy, got fx " + std::to_string(k.fx) + ", fy " +
               std::to_string(k.fy) + ", cx " + std::to_string(k.cx) + ", cy " + std::to_string(k.cy));
  if (k.width <= 0 || k.height <= 0 || k.width > 65535 || k.height > 65535)
    return bad("intrinsics: expected a size of 1..65535 pixels a side, got " + std::to_string(k.width) + " x " +
               std::to_string(k.height));
  std::vector<PixelRay> rays;
  rays.reserve(static_cast<std::size_t>(k.width) * k.height);
  for (int y = 0; y < k.height; ++y)
    for (int x = 0; x < k.width; ++x) rays.push_back({(x - k.cx) / k.fx, (y - k.cy) / k.fy});
  return from_rays(k.width, k.height, std::move(rays), model, v);
}

Result<DepthIntegrator> DepthIntegrator::from_rays(int width, int height, std::vector<PixelRay> rays, const BeamModel& model,
                                                   const DepthValidity& v) {
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535)
    return bad("expected a size of 1..65535 pixels a side, got " + std::to_string(width) + " x " + std::to_string(height));
  if (rays.size() != static_cast<std::size_t>(width) * height)
    return bad("expected one ray a pixel, " + std::to_string(static_cast<std::size_t>(width) * height) + ", got " +
               std::to_string(rays.size()));
  for (const PixelRay& r : rays)
    if (!std::isfinite(r.x) || !std::isfinite(r.y)) return bad("expected finite rays, got one that is not");
  if (!(model.max_range > 0) || !(model.max_range <= 1000) || !(model.sigma >= 0) || !(model.sigma <= 10) ||
      !(widest_band(model) <= 10))
    return bad("beam model: expected 0 < max_range <= 1000 m and a band of 0..10 m, got max_range " +
               std::to_string(model.max_range) + ", sigma " + std::to_string(model.sigma));
  if (model.noise.enabled && !(model.noise.a >= 0 && model.noise.b >= 0 && std::isfinite(model.noise.a) &&
                                std::isfinite(model.noise.b) && std::isfinite(model.noise.c)))
    return bad("depth noise: expected finite a, b >= 0 and a finite c (sigma(z) = a + b (z - c)^2 m), got a " +
               std::to_string(model.noise.a) + ", b " + std::to_string(model.noise.b) + ", c " +
               std::to_string(model.noise.c));
  if (!(v.min_range >= 0) || !std::isfinite(v.min_range))
    return bad("validity: expected a finite min_range >= 0, got " + std::to_string(v.min_range));
  double longest = 1;
  for (const PixelRay& r : rays) longest = std::max(longest, std::sqrt(r.x * r.x + r.y * r.y + 1));
  if (longest > 100) return bad("expected rays within 89.4 degrees of the optical axis (|(x, y)| <= 100), got one beyond");
  DepthIntegrator out(width, height, std::move(rays), model, v);
  out.longest_ray_ = longest;
  out.columns_share_x_ = true;
  for (std::size_t i = static_cast<std::size_t>(width); i < out.rays_.size() && out.columns_share_x_; ++i)
    out.columns_share_x_ = out.rays_[i].x == out.rays_[i % static_cast<std::size_t>(width)].x;
  return out;
}

Result<bool> DepthIntegrator::check(std::uint32_t voxel_um, const DepthFrame& f, const DepthPose& pose) const {
  if (voxel_um == 0) return bad("the map's voxel size is 0");
  if (f.width != width_ || f.height != height_)
    return bad("frame: expected " + std::to_string(width_) + " x " + std::to_string(height_) + " pixels, got " +
               std::to_string(f.width) + " x " + std::to_string(f.height));
  if (!f.data) return bad("frame: no pixel data");
  const std::size_t px = f.encoding == DepthEncoding::kFloat32Metres ? 4 : 2;
  if (f.step_bytes < px * static_cast<std::size_t>(f.width))
    return bad("frame: expected a row step of at least " + std::to_string(px * f.width) + " bytes, got " +
               std::to_string(f.step_bytes));
  for (const double x : pose.centre)
    if (!std::isfinite(x)) return bad("pose: the camera centre is not finite");
  for (const double x : pose.R_wc)
    if (!std::isfinite(x)) return bad("pose: the rotation is not finite");
  // The cube must stay inside the keys a VoxelKey can hold.
  const double s = voxel_um / 1e6, lim = 1e9 - 1e4 - 2 * (model_.max_range / s) * longest_ray_;
  for (const double x : pose.centre)
    if (std::fabs(x / s) > lim) return bad("pose: the camera centre is out of the map's key range");
  return true;
}

void DepthIntegrator::size_cube(std::uint32_t voxel_um, const DepthPose& pose) {
  const int r = cube_radius(voxel_um, model_, longest_ray_);
  const Beams b(voxel_um, pose, r);
  r_ = r, n_ = b.n;
  c_ = {b.c[0], b.c[1], b.c[2]};
  const std::size_t cells = static_cast<std::size_t>(n_) * n_ * n_, padded = (cells + 7) / 8 * 8;
  if (marks_.size() != padded) marks_.assign(padded, 0);
}

Result<bool> DepthIntegrator::trace_reference(std::uint32_t voxel_um, const DepthFrame& f, const DepthPose& pose) {
  if (auto e = check(voxel_um, f, pose); !e.ok()) return e.error();
  size_cube(voxel_um, pose);
  two_ = false;
  const Beams cube(voxel_um, pose, r_);
  const double* const o = cube.o;
  const double s = cube.s, range = model_.max_range / s;
  touched_.clear();
  const auto* const base = static_cast<const std::uint8_t*>(f.data);
  for (int v = 0; v < f.height; ++v) {
    const std::uint8_t* row = base + static_cast<std::size_t>(v) * f.step_bytes;
    for (int u = 0; u < f.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * f.width + u;
      const double depth = pixel_depth(f, row, u, model_, validity_);
      if (depth == 0) continue;  // no information along this beam
      const bool miss = std::isinf(depth);
      const double z = miss ? 0 : depth / s;  // 0 below: a miss clears to the range
      // Depths along the beam (voxel units), as in the fast path.
      const double free_end = miss ? 0 : free_until(z - model_.front(depth) / s), return_end = free_until(z),
                   occ_end = miss ? 0 : z + model_.band(depth) / s;
      double d[3];
      Beams::direction(pose, rays_[i], d);
      // Traversal with an incremental cell index into the marks cube and
      // accumulated crossings; crossings within 1e-9 of each other count as
      // one edge or corner crossing.
      std::int64_t step_idx[3], cell = cube.camera_cell;
      double t_next[3], t_delta[3];
      for (int a = 0; a < 3; ++a) {
        step_idx[a] = d[a] > 0 ? cube.stride[a] : -cube.stride[a];
        t_delta[a] = d[a] != 0 ? std::fabs(1.0 / d[a]) : INFINITY;
        t_next[a] = d[a] != 0 ? (cube.c[a] + (d[a] > 0 ? 1 : 0) - o[a]) / d[a] : INFINITY;
      }
      double t_in = 0;
      for (;;) {
        const double t_out = std::min({t_next[0], t_next[1], t_next[2]});
        // The voxel spans depths [t_in, t_out] along this beam: free when
        // left by free_end; untouched when left after that but before the
        // return; occupied when it holds the return (entered by return_end)
        // or is entered less than the band behind it.
        const std::uint8_t m = miss || t_out <= free_end               ? 1
                               : t_out <= return_end                   ? 0
                               : t_in <= return_end || t_in < occ_end ? 2
                                                                       : 0;
        if (m) {
          std::uint8_t& mc = marks_[static_cast<std::size_t>(cell)];
          if (mc == 0) touched_.push_back(static_cast<std::uint32_t>(cell));
          if (m > mc) mc = m;
        }
        if (miss ? t_out >= range : t_out > return_end && t_out >= occ_end) break;
        t_in = t_out;
        const double tie = t_out + 1e-9 * (1 + t_out);
        for (int a = 0; a < 3; ++a)
          if (t_next[a] <= tie) {
            cell += step_idx[a];
            t_next[a] += t_delta[a];
          }
      }
    }
  }
  return true;
}

namespace {

// Axis a of a beam of direction d from the camera: the step in the marks
// cube, the depth between two crossings of the axis's planes, and the depth
// of the first crossing (as the reference starts them).
struct Axis {
  std::int64_t step;
  double td, tn;
  Axis(const Beams& cube, const double d[3], int a)
      : step(d[a] > 0 ? cube.stride[a] : -cube.stride[a]), td(d[a] != 0 ? std::fabs(1.0 / d[a]) : INFINITY),
        tn(d[a] != 0 ? (cube.c[a] + (d[a] > 0 ? 1 : 0) - cube.o[a]) / d[a] : INFINITY) {}
};

// The traversal of one beam, as the reference steps it: the cell it is in,
// the depth at which it leaves it, and the step to the next cell (the axes
// whose crossings lie within 1e-9 of the first).
struct AnyBeam {
  std::int64_t step[3];
  double tn[3], td[3];
  std::int64_t at;
  double t;
  AnyBeam(const Beams& cube, const double d[3]) : at(cube.camera_cell) {
    for (int a = 0; a < 3; ++a) {
      const Axis x(cube, d, a);
      step[a] = x.step, td[a] = x.td, tn[a] = x.tn;
    }
    t = std::min({tn[0], tn[1], tn[2]});
  }
  [[nodiscard]] double t_out() const { return t; }
  [[nodiscard]] std::int64_t cell() const { return at; }
  void advance() {
    const double tie = t + 1e-9 * (1 + t);
    for (int a = 0; a < 3; ++a)
      if (tn[a] <= tie) {
        at += step[a];
        tn[a] += td[a];
      }
    t = std::min({tn[0], tn[1], tn[2]});
  }
};

using Column = detail::DepthColumnSteps;

// A beam of a level camera's column: the column's x-y steps merged with the
// beam's own z crossings. While synced, the beam is at the column's step j
// and a z crossing beyond that step's tie limit leaves it alone, so the step
// is the column's; otherwise the reference's rule on the three crossing
// depths, until the x-y crossings made are a column step's again.
struct LevelBeam {
  const Column::Step* s;
  const double *xs, *ys;
  std::int64_t sx, sy, sz, zbase;
  double z, tdz;
  std::size_t j = 0;
  std::uint32_t kx = 0, ky = 0;
  bool synced = true;
  LevelBeam(const Beams& cube, const Column& col, const double d[3])
      : s(col.steps.data()), xs(col.x.data()), ys(col.y.data()), sx(col.sx), sy(col.sy), zbase(cube.camera_cell) {
    const Axis az(cube, d, 2);
    sz = az.step, z = az.tn, tdz = az.td;
  }
  [[nodiscard]] double t_out() const { return synced ? std::min(s[j].t, z) : std::min({xs[kx], ys[ky], z}); }
  [[nodiscard]] std::int64_t cell() const {
    return zbase + (synced ? s[j].offset : std::int64_t{kx} * sx + std::int64_t{ky} * sy);
  }
  void advance() {
    if (synced) {
      const Column::Step& q = s[j];
      if (z > q.tie) {  // the column's step: z is not within the tie limit
        ++j;
        return;
      }
      kx = q.kx, ky = q.ky;
    }
    const double x = xs[kx], y = ys[ky];
    const double t = std::min({x, y, z}), tie = t + 1e-9 * (1 + t);
    const bool ax = x <= tie, ay = y <= tie;
    if (z <= tie) {
      zbase += sz;
      z += tdz;
    }
    if (!(ax | ay)) return;  // z alone: the x-y crossings made are what they were
    kx += ax, ky += ay;
    while (s[j].kx + s[j].ky < kx + ky) ++j;
    synced = ((s[j].kx ^ kx) | (s[j].ky ^ ky)) == 0;
  }
};

// The column's x and y crossings, stepped up to the depth t_stop (voxel
// units) that no beam's traversal passes.
void step_column(const Beams& cube, const double d[3], double t_stop, Column& col) {
  for (int a = 0; a < 2; ++a) {
    const Axis axis(cube, d, a);
    (a == 0 ? col.sx : col.sy) = axis.step;
    std::vector<double>& v = a == 0 ? col.x : col.y;
    v.clear();
    v.push_back(axis.tn);
    while (v.back() <= t_stop) v.push_back(v.back() + axis.td);
    v.push_back(v.back() + axis.td);
  }
  col.steps.clear();
  std::uint32_t kx = 0, ky = 0;
  for (;;) {
    const double x = col.x[kx], y = col.y[ky], t = std::min(x, y), tie = t + 1e-9 * (1 + t);
    col.steps.push_back({t, tie, std::int64_t{kx} * col.sx + std::int64_t{ky} * col.sy, kx, ky});
    if (t > t_stop) break;
    if (x <= tie) ++kx;
    if (y <= tie) ++ky;
  }
  constexpr std::uint32_t kEnd = 1u << 30;
  col.steps.push_back({INFINITY, INFINITY, 0, kEnd, kEnd});
}

}  // namespace

// The fast path. Same traversal and the same tie rule as the reference, so
// the same cells (the tests compare maps); less work per step:
//  - a beam's zones are loops, free cells (left at or before z - front;
//    for a miss, every cell short of the range), untouched ones (left before
//    the return) and then occupied cells (up to the one left at or after
//    z + band), so no per-cell decision;
//  - marks are bits OR-ed in (1 free, 2 occupied: occupied wins, as in the
//    reference), with no "first touch" branch: the touched cells are found
//    afterwards by one scan of the cube, 8 bytes at a time;
//  - a level camera's beams take their x and y steps from their column's
//    (LevelBeam), column by column.
// Tried and dropped (docs/benchmarks-history.md): branch-free axis steps,
// alone and with four beams interleaved, were slower; the branchy step is
// well predicted because neighbouring beams step alike.
Result<bool> DepthIntegrator::trace(std::uint32_t voxel_um, const DepthFrame& f, const DepthPose& pose, unsigned threads) {
  if (auto e = check(voxel_um, f, pose); !e.ok()) return e.error();
  size_cube(voxel_um, pose);
  two_ = threads > 1;
  if (two_ && marks2_.size() != marks_.size()) marks2_.assign(marks_.size(), 0);
  const Beams cube(voxel_um, pose, r_);
  const double s = cube.s, range = model_.max_range / s;
  const auto* const base = static_cast<const std::uint8_t*>(f.data);
  // One beam's marks, by the zones of its depth.
  const auto beam = [&](auto& b, int u, int v, std::uint8_t* const marks) {
    const double depth = pixel_depth(f, base + static_cast<std::size_t>(v) * f.step_bytes, u, model_, validity_);
    if (depth == 0) return;  // no information along this beam
    // Loop bounds in locals: the byte stores may alias anything, so bounds
    // read through the captures would be reloaded on every step.
    if (std::isinf(depth)) {  // a miss: free up to and including the cell the range ends in
      const double end = range;
      for (; b.t_out() < end; b.advance()) marks[b.cell()] |= 1;
      marks[b.cell()] |= 1;
      return;
    }
    const double z = depth / s, free_end = free_until(z - model_.front(depth) / s), return_end = free_until(z),
                 occ_end = z + model_.band(depth) / s;
    for (; b.t_out() <= free_end; b.advance()) marks[b.cell()] |= 1;
    for (; b.t_out() <= return_end; b.advance()) {}  // close in front of a noisy return: untouched
    for (; b.t_out() < occ_end; b.advance()) marks[b.cell()] |= 2;
    marks[b.cell()] |= 2;
  };
  const bool level = columns_share_x_ && pose.R_wc[1] == 0 && pose.R_wc[4] == 0;
  const double t_stop = range + widest_band(model_) / s + 2;  // no beam's traversal goes this deep
  // Level: columns [first, last), each beam of a column after the column's
  // steps; else pixels [first, last), row-major.
  const auto go = [&](std::size_t first, std::size_t last, std::uint8_t* const marks, Column& col) {
    double d[3];
    if (level) {
      for (std::size_t u = first; u < last; ++u) {
        Beams::direction(pose, rays_[u], d);  // row 0: the column's x and y
        step_column(cube, d, t_stop, col);
        for (int v = 0; v < f.height; ++v) {
          Beams::direction(pose, rays_[static_cast<std::size_t>(v) * f.width + u], d);
          LevelBeam b(cube, col, d);
          beam(b, static_cast<int>(u), v, marks);
        }
      }
    } else {
      for (std::size_t i = first; i < last; ++i) {
        Beams::direction(pose, rays_[i], d);
        AnyBeam b(cube, d);
        beam(b, static_cast<int>(i % f.width), static_cast<int>(i / static_cast<std::size_t>(f.width)), marks);
      }
    }
  };
  const std::size_t n = level ? static_cast<std::size_t>(f.width) : static_cast<std::size_t>(f.width) * f.height;
  if (two_) {
    std::thread helper(go, n / 2, n, marks2_.data(), std::ref(columns_[1]));
    go(0, n / 2, marks_.data(), columns_[0]);
    helper.join();
  } else {
    go(0, n, marks_.data(), columns_[0]);
  }
  return true;
}

}  // namespace excov
