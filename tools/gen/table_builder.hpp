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
  // Progress lines ("frustum 2/4: occlusion 25%", every quarter of a
  // step), and the whole build's fraction done as it goes; empty: silent.
  std::function<void(const std::string&)> progress;
  std::function<void(double)> fraction;
  // The most memory the build may take (estimate_build's ram_bytes): a
  // larger one is refused before anything of its size is allocated
  // (excov-gen --max-memory).
  double max_bytes = 8.0 * 1024 * 1024 * 1024;
};

// What a config asks the generator for, worked out from its numbers before
// building (the pinhole frustum's volume in voxels, the occlusion pairs and
// spans that volume implies, the file, and the RAM of the build with
// `threads` workers). An estimate, within a factor of two of the real file
// for the configs the tests build; good for refusing a config that asks
// for terabytes within a second, not for sizing a machine.
struct BuildEstimate {
  double frustum_voxels = 0, occlusion_pairs = 0, spans = 0;  // per stored frustum
  double stored_frustums = 0;
  double file_bytes = 0, ram_bytes = 0;
};
BuildEstimate estimate_build(const Config& config, unsigned threads);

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

// Throws tools::LimitError when estimate_build's RAM exceeds
// options.max_bytes (or a count exceeds the format's 32-bit fields),
// naming the estimate and the options that change it.
BuildResult build_table(const Config& config, const BuildOptions& options = {});

}  // namespace excov::gen
