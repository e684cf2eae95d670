// A tiny configuration (64x48 camera, 1 m range, 0.1 m voxels) small enough
// to check every table entry against brute force, and helpers to build it.
//
// With EXCOV_PREBUILT_TABLES (the aarch64 build under qemu, which has no
// generator), build() instead reads the table excov-gen wrote on the host
// from $EXCOV_TEST_TABLES: tiny.excov, or tiny-pN.excov for min_pixels N.
// That is also the format-portability check: x86-64 bytes, aarch64 reader.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "excov/format/verify.hpp"
#ifdef EXCOV_PREBUILT_TABLES
#include <cstdlib>
#include <fstream>
#else
#include "config.hpp"
#include "table_builder.hpp"
#endif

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

struct BuiltTable {
  std::vector<std::uint64_t> image;
  format::TableView view;
  [[nodiscard]] std::span<const std::byte> bytes() const {
    return {reinterpret_cast<const std::byte*>(image.data()), image.size() * 8};
  }
};

inline void open_built(BuiltTable& t) {
  if (auto err = format::TableView::open(t.bytes(), t.view)) throw std::runtime_error(err->to_string());
}

#ifdef EXCOV_PREBUILT_TABLES
// The config knobs the runtime and format tests vary.
struct TinyConfig {
  std::uint32_t min_face_pixels = 4;
};
inline TinyConfig tiny_config() { return {}; }

inline BuiltTable build(const TinyConfig& c, unsigned /*threads*/ = 0) {
  const char* dir = std::getenv("EXCOV_TEST_TABLES");
  if (!dir) throw std::runtime_error("EXCOV_TEST_TABLES is not set (the folder of the host-generated tiny tables)");
  const std::string path = std::string(dir) + "/tiny" + (c.min_face_pixels == 4 ? "" : "-p" + std::to_string(c.min_face_pixels)) + ".excov";
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw std::runtime_error(path + ": cannot open");
  BuiltTable t;
  t.image.resize((static_cast<std::size_t>(in.tellg()) + 7) / 8);
  in.seekg(0);
  in.read(reinterpret_cast<char*>(t.image.data()), static_cast<std::streamsize>(t.image.size() * 8));
  open_built(t);
  return t;
}
#else
inline gen::Config tiny_config() { return gen::parse_config(kTinyYaml, "tiny.yaml"); }

// Builds and opens a table; aborts the test binary if it does not verify.
inline BuiltTable build(const gen::Config& c, unsigned threads = 0) {
  BuiltTable t;
  gen::BuildOptions o;
  o.threads = threads;
  t.image = gen::build_table(c, o).image;
  open_built(t);
  return t;
}
#endif

}  // namespace excov::test
