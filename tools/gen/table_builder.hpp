// excov-gen's pipeline: config -> yaw set -> per stored frustum (voxels,
// exact occlusion lists, face footprints) -> primitives and swaths
// -> the table file image. Deterministic: the same config gives the same
// bytes whatever the thread count.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "config.hpp"

namespace excov::gen {

struct BuildOptions {
  unsigned threads = 0;  // 0: all cores
  // Progress lines ("frustum 2/4: occlusion 40%"); empty: silent.
  std::function<void(const std::string&)> progress;
};

struct FrustumStats {
  std::uint32_t voxels = 0, coverage_voxels = 0;  // V_psi and occluders together
  std::uint32_t occluders = 0;                     // of those, not in V_psi
  std::uint32_t dropped_candidates = 0;            // occluder candidates that hide nothing and show no pixel
  std::uint64_t occlusion_pairs = 0;  // (v hides u) pairs: entries of the O(v) lists
  std::uint64_t faces = 0, good_faces = 0, spans = 0, pixels = 0;
};

struct BuildResult {
  std::vector<std::uint64_t> image;  // the whole file, 8-byte aligned
  std::vector<FrustumStats> frustums;
  std::size_t primitives = 0, swath_voxels = 0;
};

BuildResult build_table(const Config& config, const BuildOptions& options = {});

}  // namespace excov::gen
