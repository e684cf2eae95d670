#include "excov/planner/gain_cache.hpp"

namespace excov {

GainCache::GainCache(const Tables& tables, StateIndex& index) : tables_(&tables), index_(&index), footprints_(tables) {
  for (std::size_t k = 0; k < tables.yaw_count(); ++k) {
    const KeyBox& b = tables.yaw(YawBin(static_cast<std::uint16_t>(k))).box;
    reach_ = k == 0 ? b : reach_.hull(b);
  }
}

template <class Act>
void GainCache::visit_reading(std::span<const KeyBox> changed, Act act) {
  if (changed.empty() || live_ == 0) return;
  KeyBox hull = changed.front();
  for (const KeyBox& c : changed) hull = hull.hull(c);
  // A state's frustum box meets the hull only when its position lies here.
  index_->for_each_near({hull.min - reach_.max, hull.max - reach_.min}, [&](std::uint32_t id) {
    if (id >= values_.size() || values_[id] == kNone) return;
    const LatticeState s = index_->state(id);
    const KeyBox& b = tables_->yaw(s.yaw).box;
    const KeyBox f{s.position + b.min, s.position + b.max};
    if (!f.meets(hull)) return;
    if (!std::any_of(changed.begin(), changed.end(), [&](const KeyBox& c) { return f.meets(c) && footprints_.may_meet(s, c); }))
      return;
    if (act(id, s, f)) {
      values_[id] = kNone;
      --live_;
    }
  });
}

void GainCache::invalidate(std::span<const KeyBox> changed, std::span<const VoxelKey> opened) {
  visit_reading(changed, [&](std::uint32_t id, LatticeState s, const KeyBox& f) {
    const auto first = std::lower_bound(opened.begin(), opened.end(), VoxelKey{f.min.x, kKeyRange.min.y, kKeyRange.min.z});
    for (auto v = first; v != opened.end() && v->x <= f.max.x; ++v)
      if (f.contains(*v) && footprints_.reads(s, *v)) return true;  // drop
    values_[id] |= kAtMost;
    return false;
  });
}

void GainCache::invalidate(std::span<const KeyBox> changed) {
  visit_reading(changed, [](std::uint32_t, LatticeState, const KeyBox&) { return true; });
}

}  // namespace excov
