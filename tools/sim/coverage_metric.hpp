// The independent coverage metric: "% voxel faces observed", computed from
// the ground truth and the poses actually flown, with its own floating-point
// renderer. It shares no code with the tables or the runtime queries.
//
// Exposed faces: faces of occupied truth voxels whose neighbour across the
// face is free and connected through free space to the start (6-connected).
// A face is observed from a pose when (1) the angle between its outward
// normal and the ray from its voxel centre to the camera is under theta_max,
// (2) its projected area, as pixel centres inside the projected quad and the
// image, is at least p pixels, (3) at least one of those pixels is not hidden
// by nearer truth geometry (a per-pixel depth test over the faces of every
// surface voxel within the coverage range, those nearer than the near plane
// included: they hide what is behind them), and (4) its voxel centre is
// within the coverage range and beyond the near plane (gen::DepthRange, the
// rule the tables and the depth camera share).
#pragma once

#include <algorithm>
#include <cstdint>
#include <unordered_set>
#include <vector>

#include "camera_model.hpp"
#include "config.hpp"
#include "depth_camera.hpp"
#include "depth_range.hpp"
#include "world_grid.hpp"

namespace excov::sim {

// A voxel face: voxel key and direction 0..5 (-x, +x, -y, +y, -z, +z).
struct Face {
  VoxelKey voxel;
  int dir;
};

class CoverageMetric {
 public:
  CoverageMetric(const WorldGrid& truth, const gen::Config& config);

  [[nodiscard]] std::size_t exposed_count() const { return exposed_.size(); }
  [[nodiscard]] std::size_t observed_count() const { return observed_.size(); }
  [[nodiscard]] double observed_percent() const {
    return exposed_.empty() ? 0.0 : 100.0 * static_cast<double>(observed_.size()) / static_cast<double>(exposed_.size());
  }
  [[nodiscard]] bool exposed(const Face& f) const { return exposed_.count(key(f)) != 0; }
  [[nodiscard]] bool observed(const Face& f) const { return observed_.count(key(f)) != 0; }
  // Every exposed face as its key() (unordered), e.g. to draw them all.
  [[nodiscard]] const std::unordered_set<std::uint64_t>& exposed_keys() const { return exposed_; }
  // How many observed faces are in `keys` (a set of key()s).
  [[nodiscard]] std::size_t observed_in(const std::unordered_set<std::uint64_t>& keys) const {
    std::size_t n = 0;
    for (auto k : observed_) n += keys.count(k);
    return n;
  }
  // The observed faces' key()s, ascending.
  [[nodiscard]] std::vector<std::uint64_t> observed_keys() const {
    std::vector<std::uint64_t> v(observed_.begin(), observed_.end());
    std::sort(v.begin(), v.end());
    return v;
  }
  // Free voxels reachable from the start.
  [[nodiscard]] std::size_t reachable_free_count() const { return reachable_count_; }
  // Whether `k` is one of them.
  [[nodiscard]] bool reachable_free(VoxelKey k) const { return truth_.inside(k) && reachable_[truth_.cell_index(k)] != 0; }

  // Renders the truth from `pose` and marks the exposed faces it observes.
  // Returns how many were new.
  std::size_t observe(const CameraPose& pose);
  // The faces `pose` observes (exposed or not), without marking anything.
  std::vector<Face> faces_seen(const CameraPose& pose) const;

  // A face as one integer (20 bits per axis: worlds stay within +-2^19
  // voxels; 3 bits for the direction), for sets of faces.
  static std::uint64_t key(const Face& f) {
    constexpr std::uint64_t m = (1u << 20) - 1, off = 1u << 19;
    return (((std::uint64_t(f.voxel.x) + off) & m) << 43) | (((std::uint64_t(f.voxel.y) + off) & m) << 23) |
           (((std::uint64_t(f.voxel.z) + off) & m) << 3) | static_cast<std::uint64_t>(f.dir);
  }
  // Its inverse.
  static Face face_of(std::uint64_t k) {
    constexpr std::uint64_t m = (1u << 20) - 1;
    constexpr int off = 1 << 19;
    return {{static_cast<int>((k >> 43) & m) - off, static_cast<int>((k >> 23) & m) - off, static_cast<int>((k >> 3) & m) - off},
            static_cast<int>(k & 7)};
  }

 private:
  const WorldGrid& truth_;
  gen::Config config_;
  gen::CameraModel model_;  // pixel rays and distortion: built once, not per pose
  gen::DepthRange range_;   // the one near-plane rule, in voxel units: also once
  std::vector<char> reachable_;  // per truth cell
  std::size_t reachable_count_ = 0;
  std::unordered_set<std::uint64_t> exposed_, observed_;
  // Occupied voxels with a free 6-neighbour (the only ones with faces to
  // draw), bucketed in kChunk^3 chunks of the grid, so a pose visits the
  // surface near it instead of every cell of its range cube.
  static constexpr int kChunk = 8;
  std::int32_t chunks_x_ = 0, chunks_y_ = 0, chunks_z_ = 0;
  std::vector<std::vector<VoxelKey>> surface_;
};

}  // namespace excov::sim
