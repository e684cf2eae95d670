#include "beam_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <thread>

namespace excov::sim {

std::int16_t log_odds_256(double p) { return static_cast<std::int16_t>(std::lround(256.0 * std::log(p / (1 - p)))); }

BeamModel BeamModel::from_config(const gen::Config& c, const DepthNoise& noise) {
  BeamModel m;
  m.noise = noise;
  m.sigma = c.sensor.sigma;
  m.l_occ = log_odds_256(c.sensor.p_occupied);
  m.l_free = log_odds_256(c.sensor.p_free);
  m.max_range = c.camera.depth_far;
  return m;
}

VoxelMap::LogOddsLimits map_limits(const gen::Config& c) {
  return {log_odds_256(c.sensor.clamp_min), log_odds_256(c.sensor.clamp_max)};
}

namespace {
// Where a beam's free part ends: at its return, within the depth image's
// float rounding (a return on a cell boundary may come back up to 2^-24 z
// short of it, and the cell in front must not be taken for the surface).
inline double free_until(double z) { return z + 1e-6 * (1 + z); }

// What both paths share: the camera and the model in voxel units, and the
// dense cube of marks the beams can reach, (2R+1)^3 cells centred on the
// camera's voxel, x fastest.
struct MarkCube {
  MarkCube(const VoxelMap& map, const CameraPose& pose, const BeamModel& m)
      : s(map.voxel_size_um() / 1e6), o(pose.centre / s), range(m.max_range / s),
        R(static_cast<int>(std::ceil(range + m.band(m.max_range) / s)) + 2), n(2 * R + 1),
        c{static_cast<int>(std::floor(o.x())), static_cast<int>(std::floor(o.y())), static_cast<int>(std::floor(o.z()))},
        cxyz{c.x, c.y, c.z}, stride{1, n, std::int64_t{n} * n},
        camera_cell((static_cast<std::int64_t>(R) * n + R) * n + R) {}
  [[nodiscard]] std::size_t cells() const { return static_cast<std::size_t>(n) * n * n; }
  [[nodiscard]] VoxelKey key(std::size_t i) const {
    const int x = static_cast<int>(i % n), y = static_cast<int>(i / n % n), z = static_cast<int>(i / n / n);
    return {c.x + x - R, c.y + y - R, c.z + z - R};
  }
  double s;                  // voxel size, metres
  Eigen::Vector3d o;         // camera centre, voxel units
  double range;              // voxel units
  int R, n;
  VoxelKey c;                // the camera's voxel: the cube's centre cell
  int cxyz[3];               // the same, by axis
  std::int64_t stride[3];    // cell index steps per axis
  std::int64_t camera_cell;  // index of c in the cube
};
}  // namespace

std::size_t BeamIntegrator::integrate_reference(VoxelMap& map, const DepthImage& img, const CameraPose& pose) {
  const MarkCube cube(map, pose, model_);
  const Eigen::Vector3d& o = cube.o;
  const double range = cube.range, s = cube.s;
  // Dense marks over the cube the beams can reach: 1 free, 2 occupied.
  // Marks stay zero between images: only the touched cells are reset at the end.
  if (marks_.size() != cube.cells()) marks_.assign(cube.cells(), 0);
  touched_.clear();
  const auto& rays = camera_.pixel_rays();
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * img.width + u;
      if (img.depth[i] == kTooClose) continue;  // no information along this beam
      const bool miss = std::isinf(img.depth[i]);
      const double z = miss ? 0 : img.depth[i] / s;  // 0 below: a miss clears to the range
      // Depths along the beam (voxel units), as in the fast path.
      const double free_end = miss ? 0 : free_until(z - model_.front(img.depth[i]) / s), return_end = free_until(z),
                   occ_end = miss ? 0 : z + model_.band(img.depth[i]) / s;
      const Eigen::Vector3d d = pose.R_wc * Eigen::Vector3d(rays[i].x(), rays[i].y(), 1.0);
      // Traversal with an incremental cell index into the marks cube and
      // accumulated crossings (fast); crossings within 1e-9 of each other
      // count as one edge or corner crossing.
      std::int64_t step_idx[3], cell = cube.camera_cell;
      double t_next[3], t_delta[3];
      for (int a = 0; a < 3; ++a) {
        step_idx[a] = d[a] > 0 ? cube.stride[a] : -cube.stride[a];
        t_delta[a] = d[a] != 0 ? std::fabs(1.0 / d[a]) : INFINITY;
        t_next[a] = d[a] != 0 ? (cube.cxyz[a] + (d[a] > 0 ? 1 : 0) - o[a]) / d[a] : INFINITY;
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
  for (const std::uint32_t i : touched_) {
    map.integrate(cube.key(i), marks_[i] == 2 ? model_.l_occ : model_.l_free);
    marks_[i] = 0;
  }
  return touched_.size();
}

// The fast path. Same traversal and the same tie rule as the reference, so
// the same cells (the test compares maps); less work per step:
//  - a beam's zones are loops, free cells (left at or before z - front;
//    for a miss, every cell short of the range), untouched ones (left before
//    the return) and then occupied cells (up to the one left at or after
//    z + band), so no per-cell decision;
//  - marks are bits OR-ed in (1 free, 2 occupied: occupied wins, as in the
//    reference), with no "first touch" branch: the touched cells are found
//    afterwards by one scan of the cube, 8 bytes at a time.
// Tried and dropped (bench_mapping, docs/benchmarks.md): branch-free axis
// steps, alone (one long dependency chain per beam) and with four beams
// interleaved, were slower; the branchy step is well predicted because
// neighbouring beams step alike.
std::size_t BeamIntegrator::integrate(VoxelMap& map, const DepthImage& img, const CameraPose& pose, unsigned threads) {
  const MarkCube cube(map, pose, model_);
  const Eigen::Vector3d& o = cube.o;
  const double s = cube.s, range = cube.range;
  // Padded to whole 8-byte words for the scan; zero between images. With two
  // threads, each marks its half of the beams in its own cube (no sharing),
  // and the scan ORs the two.
  const std::size_t padded = (cube.cells() + 7) / 8 * 8;
  const bool two = threads > 1;
  if (marks_.size() != padded) marks_.assign(padded, 0);
  if (two && marks2_.size() != padded) marks2_.assign(padded, 0);
  const auto& rays = camera_.pixel_rays();
  const std::size_t npx = static_cast<std::size_t>(img.width) * img.height;
  auto trace = [&](std::size_t first, std::size_t last, std::uint8_t* const marks) {
    for (std::size_t i = first; i < last; ++i) {
      const float zi = img.depth[i];
      if (zi == kTooClose) continue;  // no information along this beam
      const Eigen::Vector3d d = pose.R_wc * Eigen::Vector3d(rays[i].x(), rays[i].y(), 1.0);
      std::int64_t step[3];
      double tn[3], td[3];
      for (int a = 0; a < 3; ++a) {
        step[a] = d[a] > 0 ? cube.stride[a] : -cube.stride[a];
        td[a] = d[a] != 0 ? std::fabs(1.0 / d[a]) : INFINITY;
        tn[a] = d[a] != 0 ? (cube.cxyz[a] + (d[a] > 0 ? 1 : 0) - o[a]) / d[a] : INFINITY;
      }
      std::int64_t cell = cube.camera_cell;
      double t_out = std::min({tn[0], tn[1], tn[2]});
      auto advance = [&] {
        const double tie = t_out + 1e-9 * (1 + t_out);
        for (int a = 0; a < 3; ++a)
          if (tn[a] <= tie) {
            cell += step[a];
            tn[a] += td[a];
          }
        t_out = std::min({tn[0], tn[1], tn[2]});
      };
      // Loop bounds in locals: the byte stores may alias anything, so bounds
      // read through the captures would be reloaded on every step.
      if (std::isinf(zi)) {  // a miss: free up to and including the cell the range ends in
        const double end = range;
        for (; t_out < end; advance()) marks[cell] |= 1;
        marks[cell] |= 1;
        continue;
      }
      const double z = zi / s, free_end = free_until(z - model_.front(zi) / s), return_end = free_until(z),
                   occ_end = z + model_.band(zi) / s;
      for (; t_out <= free_end; advance()) marks[cell] |= 1;
      for (; t_out <= return_end; advance()) {}  // close in front of a noisy return: untouched
      for (; t_out < occ_end; advance()) marks[cell] |= 2;
      marks[cell] |= 2;
    }
  };
  if (two) {
    std::thread helper(trace, npx / 2, npx, marks2_.data());
    trace(0, npx / 2, marks_.data());
    helper.join();
  } else {
    trace(0, npx, marks_.data());
  }
  std::uint8_t* const m1 = marks_.data();
  std::uint8_t* const m2 = two ? marks2_.data() : nullptr;
  std::size_t updated = 0;
  for (std::size_t w = 0; w < padded; w += 8) {
    std::uint64_t a, b = 0;
    std::memcpy(&a, m1 + w, 8);
    if (two) std::memcpy(&b, m2 + w, 8);
    if (!(a | b)) continue;
    for (std::size_t i = w; i < w + 8; ++i) {
      const std::uint8_t m = m1[i] | (two ? m2[i] : 0);
      if (!m) continue;
      map.integrate(cube.key(i), m & 2 ? model_.l_occ : model_.l_free);
      m1[i] = 0;
      if (two) m2[i] = 0;
      ++updated;
    }
  }
  return updated;
}

}  // namespace excov::sim
