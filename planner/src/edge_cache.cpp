#include "excov/planner/edge_cache.hpp"

namespace excov {

EdgeCache::EdgeCache(const Lattice& lattice, StateIndex& index) : lattice_(&lattice), index_(&index), boxes_(lattice.yaw_count()) {
  move_boxes_.resize(lattice.tables().view().primitives().size());
  std::int32_t body = 0;
  for (const auto& b : lattice.body()) body = std::max({body, std::abs(int{b.dx}), std::abs(int{b.dy}), std::abs(int{b.dz})});
  std::int32_t swath = 0;
  for (std::size_t y = 0; y < lattice.yaw_count(); ++y) {
    const auto [first, last] = lattice.moves_from(YawBin(static_cast<std::uint16_t>(y)));
    if (last.value() - first.value() > 32) enabled_ = false;  // one bit per move in a 32-bit mask
    KeyBox box{{0, 0, 0}, {0, 0, 0}};
    for (std::uint32_t p = first.value(); p < last.value(); ++p) {
      KeyBox move{{0, 0, 0}, {0, 0, 0}};
      for (const auto& v : lattice.swath(PrimitiveId(p))) {
        move = move.hull(VoxelKey{v.dx, v.dy, v.dz});
        swath = std::max({swath, std::abs(int{v.dx}), std::abs(int{v.dy}), std::abs(int{v.dz})});
      }
      move_boxes_[p] = move;
      box = box.hull(move);
    }
    boxes_[y] = box;
    reach_ = y == 0 ? box : reach_.hull(box);
  }
  exempt_reach_ = body + swath + 1;
}

void EdgeCache::drop(std::span<const KeyBox> changed, bool keep_usable) {
  for (const KeyBox& c : changed) {
    // A state's swath box meets c only when its position lies here.
    const KeyBox at{c.min - reach_.max, c.max - reach_.min};
    index_->for_each_near(at, [&](std::uint32_t id) {
      if (id >= rows_.size()) return;
      Row& r = rows_[id];
      if (!r.known) return;
      const LatticeState s = index_->state(id);
      const KeyBox& b = boxes_[s.yaw.value()];
      if (!KeyBox{s.position + b.min, s.position + b.max}.meets(c)) return;
      const std::uint32_t first = lattice_->moves_from(s.yaw).first.value();
      std::uint32_t hit = 0;
      for (std::uint32_t m = r.known; m; m &= m - 1) {
        const auto k = static_cast<std::uint32_t>(std::countr_zero(m));
        const KeyBox& mb = move_boxes_[first + k];
        hit |= std::uint32_t{KeyBox{s.position + mb.min, s.position + mb.max}.meets(c)} << k;
      }
      if (keep_usable) hit &= ~r.usable;
      r.known &= ~hit;
      r.usable &= ~hit;
      if (hit && !r.known) --live_;
    });
  }
}

}  // namespace excov
