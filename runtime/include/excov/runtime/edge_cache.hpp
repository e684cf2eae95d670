// Edge usability kept between replans. Whether a state's edge is usable
// depends only on the map's labels in its swath (and on the flight volume,
// fixed per planner), so a search late in an exploration, which settles
// most of the known free space, would otherwise check the same swaths voxel
// by voxel every replan. Like GainCache, entries are dropped where the map's
// labels changed; the body exemption at the MAV's position (FreeSpace) is
// never cached: states near it are checked afresh. Standard library only.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <unordered_map>
#include <vector>

#include "excov/runtime/detail/erase_meeting.hpp"
#include "excov/runtime/detail/hashed_bytes.hpp"
#include "excov/runtime/lattice.hpp"

namespace excov {

class EdgeCache {
 public:
  explicit EdgeCache(const Lattice& lattice) : lattice_(&lattice), boxes_(lattice.yaw_count()) {
    std::int32_t body = 0;
    for (const auto& b : lattice.body()) body = std::max({body, std::abs(int{b.dx}), std::abs(int{b.dy}), std::abs(int{b.dz})});
    std::int32_t swath = 0;
    for (std::size_t y = 0; y < lattice.yaw_count(); ++y) {
      const auto [first, last] = lattice.moves_from(YawBin(static_cast<std::uint16_t>(y)));
      if (last.value() - first.value() > 32) enabled_ = false;  // one bit per move in a 32-bit mask
      KeyBox box{{0, 0, 0}, {0, 0, 0}};
      for (std::uint32_t p = first.value(); p < last.value(); ++p)
        for (const auto& v : lattice.swath(PrimitiveId(p))) {
          box = box.hull(VoxelKey{v.dx, v.dy, v.dz});
          swath = std::max({swath, std::abs(int{v.dx}), std::abs(int{v.dy}), std::abs(int{v.dz})});
        }
      boxes_[y] = box;
    }
    exempt_reach_ = body + swath + 1;
  }

  // Usable by `space` (FreeSpace::usable, without the cache), from the cache
  // when known there.
  template <class Space>
  bool usable(const Space& space, LatticeState s, PrimitiveId p) {
    if (!enabled_ || (space.exempt && near(s.position, space.exempt_position))) return space.usable_uncached(s, p);
    const std::uint32_t bit = 1u << (p.value() - lattice_->moves_from(s.yaw).first.value());
    Entry& e = entries_[s];
    if (!(e.known & bit)) {
      e.known |= bit;
      if (space.usable_uncached(s, p)) e.usable |= bit;
    }
    return (e.usable & bit) != 0;
  }

  // The map's labels may have changed inside these boxes.
  void invalidate(std::span<const KeyBox> changed) {
    detail::erase_meeting(entries_, changed, [&](LatticeState st) {
      const KeyBox& b = boxes_[st.yaw.value()];
      return KeyBox{st.position + b.min, st.position + b.max};
    });
  }
  void clear() { entries_.clear(); }

  [[nodiscard]] std::size_t size() const { return entries_.size(); }
  [[nodiscard]] std::size_t bytes() const {
    return detail::hashed_bytes(entries_, sizeof(LatticeState) + sizeof(Entry));
  }

 private:
  struct Entry {
    std::uint32_t known = 0, usable = 0;  // per move of the state's yaw
  };
  [[nodiscard]] bool near(VoxelKey a, VoxelKey b) const {
    return std::abs(a.x - b.x) <= exempt_reach_ && std::abs(a.y - b.y) <= exempt_reach_ && std::abs(a.z - b.z) <= exempt_reach_;
  }
  const Lattice* lattice_;
  std::vector<KeyBox> boxes_;  // per yaw: the box of its moves' swath offsets
  std::int32_t exempt_reach_ = 0;
  bool enabled_ = true;
  std::unordered_map<LatticeState, Entry> entries_;
};

template <class Space>
bool cached_usable(EdgeCache& cache, const Space& space, LatticeState s, PrimitiveId p) {
  return cache.usable(space, s, p);
}

}  // namespace excov
