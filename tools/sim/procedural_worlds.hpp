// The procedural worlds by name: what --world and --load accept besides a
// file. One list, so that the tools' help, their checks and the builder
// never disagree.
#pragma once

#include <cstdint>
#include <string>

#include "world_grid.hpp"

namespace excov::sim {

struct ProceduralWorld {
  const char* name;
  const char* about;
};
inline constexpr ProceduralWorld kProceduralWorlds[] = {
    {"office", "the default: a 20 x 15 m office, or with --rooms NxM a larger one"},
    {"two-rooms", "two rooms joined by a door, 10 x 4 m: for quick runs and the tests"},
    {"maze", "35 x 35 m of corridors and two open halls, with loops"},
    {"two-storey", "two 20 x 15 m office floors joined by a 4 x 4 m atrium: for vertical moves (reference-3d.yaml)"},
};

// "office, two-rooms, maze or two-storey", for help texts and messages.
std::string procedural_world_names();
// Whether `name` is a procedural world ("" is the office).
bool is_procedural_world(const std::string& name);

struct ProceduralSpec {
  std::string name;  // "" or a kProceduralWorlds name
  std::uint32_t seed = 1;
  std::uint32_t rooms_x = 0, rooms_y = 0;  // the office only (OfficeParams)
  std::uint32_t voxel_size_um = 100000;
  double max_bytes = kDefaultMaxWorldBytes;
};

// Throws tools::UsageError for an unknown name or --rooms with another
// world than the office, tools::InputError for rooms out of range.
WorldGrid make_procedural_world(const ProceduralSpec& spec);

}  // namespace excov::sim
