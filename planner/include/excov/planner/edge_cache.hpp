// Edge usability kept between replans. Whether a state's edge is usable
// depends only on the map's labels in its swath (and on the flight volume,
// fixed per planner), so a search late in an exploration, which settles
// most of the known free space, would otherwise check the same swaths voxel
// by voxel every replan. Answers are dropped where the map's labels changed
// (the moves whose swath's box meets a changed box), but by what changed:
// near a free voxel that stopped being free every answer goes; near a voxel
// that became free (a 4^3 cell of it: most of a scan frees a few voxels of
// many blocks) only the unusable moves are checked again; any other change
// (unknown becomes occupied) changes no answer. The body exemption at the
// MAV's position (FreeSpace) is never cached: states near it are checked
// afresh. The planners set it only when it changes an answer
// (body_needs_exemption), which is rare: the MAV stands in known free space.
//
// Layout: two words per state id of the planner's StateIndex (known moves,
// usable moves: a bit per move of its yaw), so that a search asks for all
// moves of a state at once; an invalidation visits the ids of the index's
// blocks near the changed boxes. Dropping an answer clears its bits.
// Standard library only.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "excov/planner/lattice.hpp"
#include "excov/planner/state_index.hpp"
#include "excov/runtime/occupancy_map.hpp"

namespace excov {

class EdgeCache {
 public:
  EdgeCache(const Lattice& lattice, StateIndex& index);

  [[nodiscard]] StateIndex& index() const { return *index_; }
  // Caching needs at most 32 moves a yaw (a bit each in a word); with more
  // every answer is computed afresh.
  [[nodiscard]] bool enabled() const { return enabled_; }

  // Usable by `space` (FreeSpace::usable, without the cache), from the cache
  // when known there.
  template <class Space>
  bool usable(const Space& space, LatticeState s, PrimitiveId p) {
    if (bypass(space, s)) return space.usable_uncached(s, p);
    return usable_move(space, index_->id_of(s), s, p.value() - lattice_->moves_from(s.yaw).first.value());
  }
  // The same for move k of the yaw of state `id` (= s).
  template <class Space>
  bool usable_move(const Space& space, std::uint32_t id, LatticeState s, std::uint32_t k) {
    if (bypass(space, s)) return space.usable_uncached(s, PrimitiveId(lattice_->moves_from(s.yaw).first.value() + k));
    const std::uint32_t bit = 1u << k;
    Row& r = row(id);
    if (!(r.known & bit)) {
      if (!r.known) ++live_;
      r.known |= bit;
      if (space.usable_uncached(s, PrimitiveId(lattice_->moves_from(s.yaw).first.value() + k))) r.usable |= bit;
    }
    return (r.usable & bit) != 0;
  }

  // f(p) for each move p from s that `space` may use, in id order: what
  // usable() answers for each, with one lookup.
  template <class Space, class F>
  void for_each_usable(const Space& space, LatticeState s, F&& f) {
    const auto first = lattice_->moves_from(s.yaw).first.value();
    for (std::uint32_t m = usable_moves(space, index_->id_of(s), s); m; m &= m - 1)
      f(PrimitiveId(first + static_cast<std::uint32_t>(std::countr_zero(m))));
  }
  // The moves of state `id` (= s) that `space` may use, as a mask over its
  // yaw's moves (bit k: moves_from(yaw).first + k), computed where not known.
  template <class Space>
  std::uint32_t usable_moves(const Space& space, std::uint32_t id, LatticeState s) {
    if (bypass(space, s)) return uncached_moves(space, s);
    const auto [first, last] = lattice_->moves_from(s.yaw);
    const std::uint32_t count = last.value() - first.value();
    const std::uint32_t all = count == 32 ? ~0u : (1u << count) - 1u;
    Row& r = row(id);
    if (r.known != all) {
      if (!r.known) ++live_;
      for (std::uint32_t i = 0; i < count; ++i)
        if (!(r.known >> i & 1u) && space.usable_uncached(s, PrimitiveId(first.value() + i))) r.usable |= 1u << i;
      r.known = all;
    }
    return r.usable;
  }

  // The map's labels may have changed inside these boxes, any way.
  void invalidate(std::span<const KeyBox> changed) { drop(changed, false); }
  // What a LabelChangeTrackingMap reports: where a voxel left free
  // (`left_free`), every answer goes; where one became free (`freed`), only
  // the unusable ones. A move is usable when its whole swath is free, so no
  // other change can alter an answer.
  void invalidate(std::span<const KeyBox> left_free, std::span<const KeyBox> freed) {
    drop(left_free, false);
    drop(freed, true);
  }
  void invalidate(const LabelChanges& c) { invalidate(c.left_free, c.freed); }

  // States with something cached, and (a pass over them) the moves whose answer is.
  [[nodiscard]] std::size_t size() const { return live_; }
  [[nodiscard]] std::size_t known_moves() const {
    std::size_t n = 0;
    for (const Row& r : rows_) n += static_cast<std::size_t>(std::popcount(r.known));
    return n;
  }
  [[nodiscard]] std::size_t bytes() const { return rows_.capacity() * sizeof(Row); }

 private:
  struct Row {
    std::uint32_t known = 0, usable = 0;  // a bit per move of the state's yaw
  };
  Row& row(std::uint32_t id) {
    if (id >= rows_.size()) rows_.resize(std::max<std::size_t>(std::size_t{id} + 1, index_->size()));
    return rows_[id];
  }
  // Forgets what is known of the moves whose swath box meets a changed box:
  // everything, or with `keep_usable` only the unusable ones. (A move's
  // answer depends only on the labels in its swath.)
  void drop(std::span<const KeyBox> changed, bool keep_usable);

  template <class Space>
  [[nodiscard]] bool bypass(const Space& space, LatticeState s) const {
    return !enabled_ || (space.exempt && near(s.position, space.exempt_position));
  }
  [[nodiscard]] bool near(VoxelKey a, VoxelKey b) const {
    return std::abs(a.x - b.x) <= exempt_reach_ && std::abs(a.y - b.y) <= exempt_reach_ && std::abs(a.z - b.z) <= exempt_reach_;
  }
  // The mask usable_moves answers, from the map (the states near the
  // exemption; at most 32 moves, as enabled() requires).
  template <class Space>
  [[nodiscard]] std::uint32_t uncached_moves(const Space& space, LatticeState s) const {
    const auto [first, last] = lattice_->moves_from(s.yaw);
    std::uint32_t mask = 0;
    for (std::uint32_t p = first.value(); p < last.value(); ++p)
      if (space.usable_uncached(s, PrimitiveId(p))) mask |= 1u << (p - first.value());
    return mask;
  }

  const Lattice* lattice_;
  StateIndex* index_;
  std::vector<KeyBox> boxes_;       // per yaw: the box of its moves' swath offsets
  std::vector<KeyBox> move_boxes_;  // per move: the box of its swath offsets
  KeyBox reach_{};                  // their hull over every yaw
  std::int32_t exempt_reach_ = 0;
  bool enabled_ = true;
  std::vector<Row> rows_;  // by state id (the index's), grown as ids are asked about
  std::size_t live_ = 0;   // rows with some bit known
};

}  // namespace excov
