// A procedural two-storey office, for 3D exploration at the reference
// resolution: two of the classic office's floors (20 x 15 m, 3 m storeys:
// rooms off a corridor, doors, furniture), each with its own layout (seeds
// `seed` and `seed + 1`), stacked so that the ceiling of the lower is the
// floor of the upper, and an open atrium of atrium_m x atrium_m through
// both, in the middle of the building on the corridor, cleared from the
// ground floor to the roof: the only way between the storeys, flown with
// vertical moves (data/configs/reference-3d.yaml). Deterministic per seed.
#pragma once

#include <cstdint>

#include "world_grid.hpp"

namespace excov::sim {

struct StoreysParams {
  double atrium_m = 4;
  std::uint32_t voxel_size_um = 100000;
  std::uint32_t seed = 1;
  double max_bytes = kDefaultMaxWorldBytes;  // WorldGrid's size check
};

// Start: the ground floor's office start (its corridor at 1 m).
WorldGrid make_two_storey_office(const StoreysParams& p);

}  // namespace excov::sim
