// Depth images into an occupancy map with the paper's beam-based inverse
// sensor model: the one integrator the simulator and a robot share.
//
// Along each pixel's beam (exact voxel traversal): voxels the beam leaves at
// or before the measured depth -> free (log-odds += l_free); the voxel
// holding the return and those the beam enters less than band(z) behind it
// -> occupied (+= l_occ); the rest untouched. The band follows the depth
// noise: max(sigma, 3 sigma_noise(z)), so exact depth (sigma 0) marks only
// the return's voxel; with noise, the cells left less than 3 sigma_noise(z)
// before the return are untouched rather than free. (The paper's band
// reaches sigma in front of the return too; on cells larger than sigma that
// marks the free cell in front of every surface occupied: docs/sim.md, "The
// sensor model".) A pixel without a return clears free space up to the
// range; a pixel without information is skipped. Every voxel is updated at
// most once per image (occupied wins over free): a beam-per-pixel model
// would otherwise count the many beams through a near voxel many times.
//
// Pixels (DepthFrame): 32-bit float metres or 16-bit unsigned millimetres,
// as ROS's 32FC1 and 16UC1 (REP 118). A depth d > 0 and finite is a return
// when d <= max_range, and no return when beyond it; +inf is no return;
// NaN, -inf, 0 and d < min_range carry no information. No-return pixels
// clear only when DepthValidity::clear_no_return is set (a real sensor
// also reports no return on black or glancing surfaces).
//
// Frames: the camera is OpenCV's optical frame (x right, y down, z forward),
// the pose maps it into the map's world frame (metres). Standard library
// only; one integrator per thread (it keeps its scratch cube); the map is
// written only by the calling thread.
#pragma once

#include <array>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <vector>

#include "excov/runtime/result.hpp"
#include "excov/runtime/voxel_key.hpp"

namespace excov {

// A map the integrator can write: log-odds updates per voxel, in the
// VoxelMap's unit (log-odds * 256).
template <class M>
concept LogOddsMap = requires(const M& m, M& w, VoxelKey k, std::int16_t delta) {
  { m.voxel_size_um() } -> std::convertible_to<std::uint32_t>;
  w.integrate(k, delta);
};

// log-odds * 256 of probability p, rounded (the VoxelMap's unit).
std::int16_t log_odds_256(double p);

// Depth noise as a function of depth, for the band: sigma(z) = a + b (z - c)^2
// metres (Nguyen et al. 2012 for a Kinect).
struct DepthNoiseModel {
  bool enabled = false;
  double a = 0.0012, b = 0.0019, c = 0.4;
  [[nodiscard]] double sigma(double z) const { return a + b * (z - c) * (z - c); }
};

struct BeamModel {
  double sigma = 0;            // metres: the band's least depth behind a return
  std::int16_t l_occ = 217;    // log-odds * 256 of p_occupied = 0.7
  std::int16_t l_free = -104;  // log-odds * 256 of p_free = 0.4
  double max_range = 4.0;      // metres: returns beyond it are no returns, which clear up to it
  DepthNoiseModel noise;
  static constexpr double kNoiseSigmas = 3;  // a short return reaches back to its surface 99.7 % of the time

  // How far in front of a return at depth z (metres) the beam marks nothing:
  // 3 sigma_noise(z), 0 when the noise is off. A cell left that close to a
  // noisy return may hold the surface itself (the return came back long).
  [[nodiscard]] double front(double z) const { return noise.enabled ? kNoiseSigmas * noise.sigma(z) : 0; }
  // How far behind it the beam marks occupied: max(sigma, front(z)).
  [[nodiscard]] double band(double z) const {
    const double n = front(z);
    return n > sigma ? n : sigma;
  }
};

struct DepthValidity {
  double min_range = 0;         // metres: nearer returns carry no information
  bool clear_no_return = true;  // no-return pixels clear free space up to the range
};

// A rectified pinhole camera (ROS camera_info's K), pixel (u, v) sampled at
// its centre in OpenCV's convention (pixel (0, 0) spans [-0.5, 0.5)^2).
struct DepthIntrinsics {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

enum class DepthEncoding : std::uint8_t { kFloat32Metres, kUint16Millimetres };

// A depth image, not owned: `height` rows of `step_bytes` (at least width
// pixels each), row-major, host byte order.
struct DepthFrame {
  int width = 0, height = 0;
  DepthEncoding encoding = DepthEncoding::kFloat32Metres;
  const void* data = nullptr;
  std::size_t step_bytes = 0;
};

// The camera's pose: its centre in the world (metres) and the rotation
// world-from-camera, row-major (its columns the camera's x, y, z axes).
struct DepthPose {
  std::array<double, 3> centre{};
  std::array<double, 9> R_wc{1, 0, 0, 0, 1, 0, 0, 0, 1};
};

// Normalised camera coordinates (x/z, y/z) of the ray through a pixel.
struct PixelRay {
  double x = 0, y = 0;
};

namespace detail {
// A level camera's image column (the camera's y axis vertical in the
// world and the column's rays sharing x): every beam of the column has
// the same horizontal direction, so the same x and y crossings. They are
// stepped once a column; a beam then merges its own z crossings in, and
// takes the tie rule's exact path only where a z crossing comes within
// the tie limit of the next x-y step.
struct DepthColumnSteps {
  struct Step {
    double t, tie;         // exit depth of the step's cell by x and y alone, and its tie limit
    std::int64_t offset;   // that cell's x-y offset from the camera's cell in the marks cube
    std::uint32_t kx, ky;  // x and y crossings made before it
  };
  std::vector<double> x, y;  // crossing depths per axis, accumulated as a beam's traversal does
  std::vector<Step> steps;   // then a sentinel
  std::int64_t sx = 0, sy = 0;
};

}  // namespace detail

class DepthIntegrator {
 public:
  // Rays through the pixel centres of a pinhole camera: ((u - cx) / fx,
  // (v - cy) / fy). Refuses a size or focal length that is not positive
  // or an intrinsic that is not finite.
  static Result<DepthIntegrator> pinhole(const DepthIntrinsics& k, const BeamModel& model, const DepthValidity& v = {});
  // Any camera model: one undistorted ray a pixel, row-major.
  static Result<DepthIntegrator> from_rays(int width, int height, std::vector<PixelRay> rays, const BeamModel& model,
                                           const DepthValidity& v = {});

  // Integrates one frame. Returns the number of voxels updated; an error
  // (nothing written) for a frame of another size, no data, a row step
  // under the width, a pose that is not finite, or a map whose voxel size
  // is 0. threads: 1, or 2 to trace the two halves of the image in parallel
  // (the same map either way).
  template <LogOddsMap M>
  Result<std::size_t> integrate(M& map, const DepthFrame& frame, const DepthPose& pose, unsigned threads = 1) {
    if (auto e = trace(map.voxel_size_um(), frame, pose, threads); !e.ok()) return e.error();
    std::size_t updated = 0;
    const std::size_t padded = marks_.size();
    std::uint8_t* const m1 = marks_.data();
    std::uint8_t* const m2 = two_ ? marks2_.data() : nullptr;
    for (std::size_t w = 0; w < padded; w += 8) {
      std::uint64_t a, b = 0;
      std::memcpy(&a, m1 + w, 8);
      if (m2) std::memcpy(&b, m2 + w, 8);
      if (!(a | b)) continue;
      for (std::size_t i = w; i < w + 8; ++i) {
        const std::uint8_t m = m1[i] | (m2 ? m2[i] : 0);
        if (!m) continue;
        map.integrate(key(i), m & 2 ? model_.l_occ : model_.l_free);
        m1[i] = 0;
        if (m2) m2[i] = 0;
        ++updated;
      }
    }
    return updated;
  }

  // The same updates, written as the model reads: one traversal per beam
  // that decides each cell's mark from its depth span. The baseline of the
  // tests (the maps must be identical) and of bench_mapping.
  template <LogOddsMap M>
  Result<std::size_t> integrate_reference(M& map, const DepthFrame& frame, const DepthPose& pose) {
    if (auto e = trace_reference(map.voxel_size_um(), frame, pose); !e.ok()) return e.error();
    for (const std::uint32_t i : touched_) {
      map.integrate(key(i), marks_[i] == 2 ? model_.l_occ : model_.l_free);
      marks_[i] = 0;
    }
    return touched_.size();
  }

  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  [[nodiscard]] const BeamModel& model() const { return model_; }
  [[nodiscard]] const DepthValidity& validity() const { return validity_; }
  [[nodiscard]] const std::vector<PixelRay>& rays() const { return rays_; }

 private:
  DepthIntegrator(int width, int height, std::vector<PixelRay> rays, const BeamModel& model, const DepthValidity& v)
      : width_(width), height_(height), rays_(std::move(rays)), model_(model), validity_(v) {}
  // The beams' marks into the cube around the camera (1 free, 2 occupied).
  Result<bool> trace(std::uint32_t voxel_um, const DepthFrame& frame, const DepthPose& pose, unsigned threads);
  Result<bool> trace_reference(std::uint32_t voxel_um, const DepthFrame& frame, const DepthPose& pose);
  Result<bool> check(std::uint32_t voxel_um, const DepthFrame& frame, const DepthPose& pose) const;
  void size_cube(std::uint32_t voxel_um, const DepthPose& pose);
  [[nodiscard]] VoxelKey key(std::size_t i) const {
    const int x = static_cast<int>(i % n_), y = static_cast<int>(i / n_ % n_), z = static_cast<int>(i / n_ / n_);
    return {c_.x + x - r_, c_.y + y - r_, c_.z + z - r_};
  }

  int width_, height_;
  std::vector<PixelRay> rays_;
  bool columns_share_x_ = false;  // every ray of a column has the same x (a pinhole camera)
  BeamModel model_;
  DepthValidity validity_;
  double longest_ray_ = 1;  // the largest |(x, y, 1)| of the rays
  // The dense cube of marks the beams can reach: (2r+1)^3 cells centred on
  // the camera's voxel c, x fastest; zero between frames.
  int r_ = 0, n_ = 0;
  VoxelKey c_{};
  bool two_ = false;
  std::vector<std::uint8_t> marks_, marks2_;         // per thread, padded to whole 8-byte words
  std::array<detail::DepthColumnSteps, 2> columns_;  // per thread (level cameras)
  std::vector<std::uint32_t> touched_;               // cells marked in this frame (reference path)
};

}  // namespace excov
