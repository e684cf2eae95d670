// Runtime-only check that runs on any target (no GoogleTest, no generator):
// maps a table, runs a fixed set of queries on seeded maps, and writes the
// answers (--write) or compares them with a golden file written on another
// machine. Used to show that a table generated on x86-64 gives the same
// answers on aarch64 (tests/cross/run_aarch64.sh).
//   runtime_golden TABLE GOLDEN [--write]
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "excov/runtime/queries.hpp"
#include "excov/runtime/voxel_map.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s TABLE GOLDEN [--write]\n", argv[0]);
    return 2;
  }
  const bool write = argc > 3 && std::strcmp(argv[3], "--write") == 0;
  auto t = excov::Tables::open(argv[1]);
  if (!t) {
    std::fprintf(stderr, "%s\n", t.error().message.c_str());
    return 4;
  }
  std::ostringstream out;
  excov::QueryScratch scratch(*t);
  for (std::uint32_t seed = 1; seed <= 6; ++seed) {
    // Integer-only map generation: std::mt19937 is specified bit for bit.
    std::mt19937 rng(seed);
    excov::VoxelMap map(t->voxel_size_um());
    for (int z = -12; z <= 12; ++z)
      for (int y = -24; y <= 24; ++y)
        for (int x = -24; x <= 24; ++x) {
          const auto r = rng() % 100;
          if (r < seed * 2) map.set_label({x, y, z}, excov::Label::kOccupied);
          else if (r < 50) map.set_label({x, y, z}, excov::Label::kFree);
        }
    for (std::uint16_t y = 0; y < t->yaw_count(); ++y) {
      const excov::LatticeState s{{static_cast<int>(seed % 3) - 1, 1, 0}, excov::YawBin(y)};
      const auto i = excov::information_gain(map, *t, s, scratch);
      const auto c = excov::coverage_gain(map, *t, s, scratch);
      const auto m = excov::mark_observed(map, *t, s, scratch);
      const auto c2 = excov::coverage_gain(map, *t, s, scratch);
      if (!i || !c || !m || !c2) {
        std::fprintf(stderr, "query failed\n");
        return 1;
      }
      out << seed << " " << y << " " << i.value() << " " << c.value() << " " << m.value() << " " << c2.value() << "\n";
    }
  }
  if (write) {
    std::ofstream(argv[2]) << out.str();
    return 0;
  }
  std::ifstream in(argv[2]);
  std::stringstream golden;
  golden << in.rdbuf();
  if (golden.str() != out.str()) {
    std::fprintf(stderr, "answers differ from %s\n--- golden\n%s--- here\n%s", argv[2], golden.str().c_str(), out.str().c_str());
    return 1;
  }
  const std::string text = out.str();
  std::printf("%zu answers match %s\n", static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')), argv[2]);
  return 0;
}
