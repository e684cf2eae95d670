// libFuzzer target: the world loaders (PCD, PLY, STL, OBJ, .bt) on arbitrary
// bytes, through the world transform and the size checks. The first byte
// picks the format, the second the transform (up axis, unit, a rotation);
// the rest is the file. Loaders may throw WorldError and tools::LimitError
// (their contract for bad input), never anything else.
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <string>

#include "tool_errors.hpp"
#include "world_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  static const char* kExt[] = {".pcd", ".ply", ".stl", ".obj", ".bt"};
  static const std::string base = "/tmp/excov-fuzz-world-" + std::to_string(::getpid());
  const std::string path = base + kExt[data[0] % 5];
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data + 2), static_cast<std::streamsize>(size - 2));
  }
  excov::sim::LoadOptions o;
  o.voxel_size_um = 500000;  // coarse, and a small memory limit: bounded work per input
  o.max_bytes = 8e5;
  const std::uint8_t t = data[1];
  o.transform.up = excov::sim::kUpAxes[t % 6];
  o.transform.set_units(excov::sim::kLengthUnits[(t / 6) % 4]);
  if (t & 0x80) o.transform.rotate_deg = {30, -45, 10};
  o.warn = [](const std::string&) {};
  try {
    (void)excov::sim::load_world(path, o);
  } catch (const excov::sim::WorldError&) {
  } catch (const excov::tools::LimitError&) {
  }
  ::unlink(path.c_str());
  return 0;
}
