#include "pilot.hpp"

#include <utility>

namespace excov::sim {

std::optional<PrimitiveId> RandomWalkPilot::next(VoxelMap& /*map*/, LatticeState state) {
  std::vector<PrimitiveId> ok;
  const Lattice& lat = truth_.lattice();
  const auto [first, last] = lat.moves_from(state.yaw);
  for (std::uint32_t i = first.value(); i < last.value(); ++i) {
    const PrimitiveId p(i);
    if (!truth_.usable(state, p)) continue;
    ok.push_back(p);
    if (lat.primitive(p).kind == static_cast<std::uint8_t>(format::PrimitiveKind::kStraight)) ok.push_back(p);
  }
  if (ok.empty()) {
    reason_ = "boxed in: no collision-free move";
    return std::nullopt;
  }
  return ok[rng_() % ok.size()];
}

std::optional<PrimitiveId> PlannerPilot::next(VoxelMap& map, LatticeState state) {
  planner_->observe(map, state);
  const auto step = planner_->next(std::as_const(map), state);
  const ReplanTrace* tr = planner_->trace();
  if (!tr) return step;
  const ReplanTrace& t = *tr;
  if (t.replan && t.replan != traced_.replan && t.goal) {
    // A new replan: keep it when it is the one asked for, or tells more.
    auto telling = [](const ReplanTrace& r) {
      return std::pair{r.coverage.waypoints.size(), r.goal_cost_ms};
    };
    const bool keep = picture_replan_ ? t.replan == picture_replan_ : !traced_.replan || telling(t) > telling(traced_);
    if (keep) {
      traced_ = t;
      traced_map_ = MapSlice::of(map, volume_, state.position.z);
    }
  }
  return step;
}

}  // namespace excov::sim
