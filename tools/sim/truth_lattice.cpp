#include "truth_lattice.hpp"
#include "tool_errors.hpp"

#include <algorithm>

#include "excov/planner/lattice_search.hpp"

namespace excov::sim {

TruthLattice::TruthLattice(const WorldGrid& truth, const Lattice& lattice, KeyBox volume)
    : truth_(truth), lattice_(lattice), volume_(volume), map_{truth} {
  if (lattice.voxel_size_um() != truth.voxel_size_um())
    throw tools::InputError("the table is for " + std::to_string(lattice.voxel_size_um()) + " um voxels, the world has " +
                                std::to_string(truth.voxel_size_um()) + " um");
}
TruthLattice::TruthLattice(const WorldGrid& truth, const Lattice& lattice) : TruthLattice(truth, lattice, world_volume(truth)) {}

bool TruthLattice::swath_free(VoxelKey from, PrimitiveId p) const {
  for (const auto& v : lattice_.swath(p))
    if (truth_.occupied(from + VoxelKey{v.dx, v.dy, v.dz})) return false;
  return true;
}

std::vector<LatticeState> TruthLattice::reachable(LatticeState start) const {
  std::vector<LatticeState> out;
  SearchScratch sc;
  dijkstra(space(), start, kUnreachable - 1, sc);
  out.reserve(sc.settled_order().size());
  for (const std::uint32_t n : sc.settled_order()) out.push_back(sc.node(n).state);
  return out;
}

bool TruthLattice::can_start_at(VoxelKey p) const {
  if (!volume_.contains(p) || truth_.occupied(p)) return false;
  bool away = false;
  for (std::uint32_t i = 0; i < lattice_.tables().view().primitives().size(); ++i) {
    const PrimitiveId id(i);
    const auto& m = lattice_.primitive(id);
    if (m.kind == static_cast<std::uint8_t>(format::PrimitiveKind::kTurn)) {
      if (!swath_free(p, id)) return false;
    } else if (m.start_yaw == 0 && !away) {
      away = usable({p, YawBin(0)}, id);
    }
  }
  return away;
}

std::optional<VoxelKey> TruthLattice::nearest_start(VoxelKey from) const {
  std::vector<std::pair<long, VoxelKey>> order;
  for (int y = volume_.min.y; y <= volume_.max.y; ++y)
    for (int x = volume_.min.x; x <= volume_.max.x; ++x) {
      const long dx = x - from.x, dy = y - from.y;
      order.push_back({dx * dx + dy * dy, {x, y, from.z}});
    }
  std::sort(order.begin(), order.end());
  for (const auto& [d, k] : order)
    if (can_start_at(k)) return k;
  return std::nullopt;
}

}  // namespace excov::sim
