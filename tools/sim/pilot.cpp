#include "pilot.hpp"

#include <stdexcept>

namespace excov::sim {

std::optional<std::size_t> RandomWalkPilot::next(const VoxelMap& /*map*/, LatticeState state) {
  std::vector<std::size_t> ok;
  const auto [first, last] = lattice_.moves_of_yaw(state.yaw);
  for (std::size_t i = first; i < last; ++i) {
    const auto& p = lattice_.primitives()[i];
    const VoxelKey end{state.position.x + p.offset[0], state.position.y + p.offset[1], state.position.z + p.offset[2]};
    if (!volume_.contains(end) || !TruthLattice::swath_free(truth_, state.position, p)) continue;
    ok.push_back(i);
    if (p.kind == format::PrimitiveKind::kStraight) ok.push_back(i);
  }
  if (ok.empty()) {
    reason_ = "boxed in: no collision-free move";
    return std::nullopt;
  }
  return ok[rng_() % ok.size()];
}

PlannerPilot::PlannerPilot(std::string name, const Lattice& lattice, const TruthLattice& truth_lattice, PlannerOptions options)
    : name_(std::move(name)), planner_(lattice, options) {
  // One move, two views of it: the table's record and the truth lattice's.
  const auto& prims = truth_lattice.primitives();
  const auto n = lattice.tables().view().primitives().size();
  bool same = prims.size() == n;
  for (std::size_t i = 0; same && i < n; ++i) {
    const auto& r = lattice.primitive(PrimitiveId(static_cast<std::uint32_t>(i)));
    same = r.start_yaw == prims[i].start_yaw && r.end_yaw == prims[i].end_yaw && r.dx == prims[i].offset[0] &&
           r.dy == prims[i].offset[1] && r.dz == prims[i].offset[2];
  }
  if (!same) throw std::invalid_argument("the table's motion primitives are not the config's (a table made from another config?)");
}

std::optional<std::size_t> PlannerPilot::next(const VoxelMap& map, LatticeState state) {
  const auto p = planner_.next(map, state);
  if (!p) return std::nullopt;
  return p->value();
}

}  // namespace excov::sim
