#include "excov/planner/lattice.hpp"

#include <algorithm>

namespace excov {

Lattice::Lattice(const Tables& tables) : tables_(&tables), prims_(tables.view().primitives()) {
  into_.resize(tables.yaw_count());
  for (std::uint32_t i = 0; i < prims_.size(); ++i) {
    const auto& p = prims_[i];
    into_[p.end_yaw].push_back(PrimitiveId(i));
    max_cost_ = std::max(max_cost_, p.cost_ms);
    if (p.kind == static_cast<std::uint8_t>(format::PrimitiveKind::kStraight) && p.cost_ms > 0)
      max_speed_ = std::max(max_speed_, static_cast<double>(p.length_um) / p.cost_ms);
    if (body_.empty() && p.kind == static_cast<std::uint8_t>(format::PrimitiveKind::kTurn)) body_ = view().swath_of(i);
  }
}

std::pair<PrimitiveId, PrimitiveId> Lattice::moves_from(YawBin yaw) const {
  return {PrimitiveId(view().primitive_begin(yaw.value())), PrimitiveId(view().yaws()[yaw.value()].primitive_end)};
}

std::span<const PrimitiveId> Lattice::moves_into(YawBin yaw) const { return into_[yaw.value()]; }

}  // namespace excov
