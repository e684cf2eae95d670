#include "truth_lattice.hpp"

#include <algorithm>
#include <queue>

#include "swath.hpp"
#include "yaw_set.hpp"

namespace excov::sim {

TruthLattice::TruthLattice(const gen::Config& config, const gen::CameraModel& camera) {
  const auto ys = gen::make_yaw_set(config.yaws);
  yaw_count_ = static_cast<int>(ys.yaws.size());
  prims_ = gen::make_primitives(config, camera, ys);
  for (auto& p : prims_) p.swath = gen::swath_voxels(config, ys.yaws[static_cast<std::size_t>(p.start_yaw)], p);
  by_yaw_.assign(static_cast<std::size_t>(yaw_count_), {0, 0});
  // make_primitives groups by start yaw in order.
  for (std::size_t i = 0; i < prims_.size();) {
    std::size_t j = i;
    while (j < prims_.size() && prims_[j].start_yaw == prims_[i].start_yaw) ++j;
    by_yaw_[static_cast<std::size_t>(prims_[i].start_yaw)] = {i, j};
    i = j;
  }
}

bool TruthLattice::swath_free(const WorldGrid& truth, VoxelKey from, const gen::MotionPrimitive& p) {
  for (const auto& v : p.swath)
    if (truth.occupied({from.x + v[0], from.y + v[1], from.z + v[2]})) return false;
  return true;
}

std::vector<LatticeState> TruthLattice::reachable(const WorldGrid& truth, LatticeState start) const {
  std::vector<LatticeState> out;
  if (!truth.inside(start.position) || start.yaw.value() >= yaw_count_) return out;
  auto id = [&](const LatticeState& s) { return truth.cell_index(s.position) * static_cast<std::size_t>(yaw_count_) + s.yaw.value(); };
  std::vector<bool> seen(truth.cell_count() * static_cast<std::size_t>(yaw_count_));
  seen[id(start)] = true;
  out.push_back(start);
  for (std::size_t head = 0; head < out.size(); ++head) {
    const LatticeState s = out[head];
    const auto [b, e] = moves_of_yaw(s.yaw);
    for (std::size_t i = b; i < e; ++i) {
      const auto& p = prims_[i];
      const LatticeState t{{s.position.x + p.offset[0], s.position.y + p.offset[1], s.position.z + p.offset[2]}, YawBin(static_cast<std::uint16_t>(p.end_yaw))};
      if (!truth.inside(t.position) || seen[id(t)] || !swath_free(truth, s.position, p)) continue;
      seen[id(t)] = true;
      out.push_back(t);
    }
  }
  return out;
}

bool TruthLattice::can_start_at(const WorldGrid& truth, VoxelKey p) const {
  if (!truth.inside(p) || truth.occupied(p)) return false;
  bool away = false;
  for (const auto& m : prims_) {
    if (m.kind == format::PrimitiveKind::kTurn) {
      if (!swath_free(truth, p, m)) return false;
    } else if (m.start_yaw == 0 && !away) {
      away = swath_free(truth, p, m);
    }
  }
  return away;
}

std::optional<VoxelKey> TruthLattice::nearest_start(const WorldGrid& truth, VoxelKey from) const {
  std::vector<std::pair<long, VoxelKey>> order;
  for (int y = truth.min().y; y <= truth.max().y; ++y)
    for (int x = truth.min().x; x <= truth.max().x; ++x) {
      const long dx = x - from.x, dy = y - from.y;
      order.push_back({dx * dx + dy * dy, {x, y, from.z}});
    }
  std::sort(order.begin(), order.end());
  for (const auto& [d, k] : order)
    if (can_start_at(truth, k)) return k;
  return std::nullopt;
}

}  // namespace excov::sim
