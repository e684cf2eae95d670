// libFuzzer target: the world loaders (PCD, PLY, STL, OBJ, .bt) on arbitrary
// bytes. The first byte picks the format; the rest is the file. Loaders may
// throw WorldError (their contract for bad input), never anything else.
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <string>

#include "world_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* kExt[] = {".pcd", ".ply", ".stl", ".obj", ".bt"};
  static const std::string base = "/tmp/excov-fuzz-world-" + std::to_string(::getpid());
  const std::string path = base + kExt[data[0] % 5];
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  excov::sim::LoadOptions o;
  o.voxel_size_um = 500000;  // coarse, and a small box limit: bounded work per input
  o.max_voxels = 2e5;
  try {
    (void)excov::sim::load_world(path, o);
  } catch (const excov::sim::WorldError&) {
  }
  ::unlink(path.c_str());
  return 0;
}
