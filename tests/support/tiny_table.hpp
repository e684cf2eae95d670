// A tiny configuration (64x48 camera, 1 m range, 0.1 m voxels) small enough
// to check every table entry against brute force, and helpers to build it.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "config.hpp"
#include "excov/format/verify.hpp"
#include "table_builder.hpp"

namespace excov::test {

inline const char* kTinyYaml = R"(name: tiny
camera:
  width: 64
  height: 48
  fx: 40
  fy: 40
  cx: 31.5
  cy: 23.5
  depth_range: [0.15, 1.0]
  coverage_range: 0.8
camera_to_body:
  translation: [0.1, 0, 0]
voxel_size: 0.1
lattice_spacing: 0.1
yaws:
  count: 16
body:
  shape: cylinder
  radius: 0.15
  height: 0.1
motion:
  speed: 1.0
  yaw_rate_deg: 90
  vertical_moves: true
  max_step: 2
coverage:
  theta_max_deg: 70
  min_pixels: 4
)";

inline gen::Config tiny_config() { return gen::parse_config(kTinyYaml, "tiny.yaml"); }

struct BuiltTable {
  std::vector<std::uint64_t> image;
  format::TableView view;
  [[nodiscard]] std::span<const std::byte> bytes() const {
    return {reinterpret_cast<const std::byte*>(image.data()), image.size() * 8};
  }
};

// Builds and opens a table; aborts the test binary if it does not verify.
inline BuiltTable build(const gen::Config& c, unsigned threads = 0) {
  BuiltTable t;
  gen::BuildOptions o;
  o.threads = threads;
  t.image = gen::build_table(c, o).image;
  if (auto err = format::TableView::open(t.bytes(), t.view)) throw std::runtime_error(err->to_string());
  return t;
}

}  // namespace excov::test
