// Edge usability kept between replans. Whether a state's edge is usable
// depends only on the map's labels in its swath (and on the flight volume,
// fixed per planner), so a search late in an exploration, which settles
// most of the known free space, would otherwise check the same swaths voxel
// by voxel every replan. Like GainCache, answers are dropped where the map's
// labels changed (the moves whose swath's box meets a changed box), but by
// what changed: near a free voxel that stopped being free every answer
// goes; near a voxel that became free (a 4^3 cell of it: most of a scan
// frees a few voxels of many blocks) only the unusable moves are checked
// again; any other change (unknown becomes occupied) changes no answer. The body
// exemption at the MAV's position (FreeSpace) is never cached: states near
// it are checked afresh. The planners set it only when it changes an answer
// (body_needs_exemption), which is rare: the MAV stands in known free space.
// Standard library only.
//
// Layout, because a late search asks it about 60,000 states a replan and
// every scan invalidates it: one entry per state holding a bit per move of
// its yaw (known, usable), found by one probe of an open-addressing table
// (a search asks for all moves of a state at once: for_each_usable), and
// listed per 16^3 block of its position, so an invalidation visits only the
// entries near the changed boxes. Dropping an entry clears its bits; the
// slot stays, so the memory is bounded by the states ever asked about. An
// entry's index is the state's id, and beside it the ids its moves lead
// to: a search on ids (lattice_search.hpp) expands a state and reaches its
// successors' nodes without a probe.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <unordered_map>
#include <vector>

#include "excov/planner/detail/block_id.hpp"
#include "excov/planner/detail/hashed_bytes.hpp"
#include "excov/planner/lattice.hpp"

namespace excov {

class EdgeCache {
 public:
  explicit EdgeCache(const Lattice& lattice) : lattice_(&lattice), boxes_(lattice.yaw_count()) {
    move_boxes_.resize(lattice.tables().view().primitives().size());
    std::int32_t body = 0;
    for (const auto& b : lattice.body()) body = std::max({body, std::abs(int{b.dx}), std::abs(int{b.dy}), std::abs(int{b.dz})});
    std::int32_t swath = 0;
    for (std::size_t y = 0; y < lattice.yaw_count(); ++y) {
      const auto [first, last] = lattice.moves_from(YawBin(static_cast<std::uint16_t>(y)));
      if (last.value() - first.value() > 32) enabled_ = false;  // one bit per move in a 32-bit mask
      stride_ = std::max(stride_, last.value() - first.value());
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

  // Usable by `space` (FreeSpace::usable, without the cache), from the cache
  // when known there.
  template <class Space>
  bool usable(const Space& space, LatticeState s, PrimitiveId p) {
    if (bypass(space, s)) return space.usable_uncached(s, p);
    const std::uint32_t bit = 1u << (p.value() - lattice_->moves_from(s.yaw).first.value());
    std::uint32_t* r = row(id_of(s));
    if (!(r[kKnown] & bit)) {
      if (!r[kKnown]) ++live_;
      r[kKnown] |= bit;
      if (space.usable_uncached(s, p)) r[kUsable] |= bit;
    }
    return (r[kUsable] & bit) != 0;
  }

  // f(p) for each move p from s that `space` may use, in id order: what
  // usable() answers for each, with one lookup.
  template <class Space, class F>
  void for_each_usable(const Space& space, LatticeState s, F&& f) {
    const auto [first, last] = lattice_->moves_from(s.yaw);
    if (bypass(space, s)) {
      for (std::uint32_t p = first.value(); p < last.value(); ++p)
        if (space.usable_uncached(s, PrimitiveId(p))) f(PrimitiveId(p));
      return;
    }
    for (std::uint32_t m = usable_moves(space, id_of(s)); m; m &= m - 1)
      f(PrimitiveId(first.value() + static_cast<std::uint32_t>(std::countr_zero(m))));
  }

  // State ids. The cache numbers the states it is asked about, 0, 1, ...
  // in order of first use, for its life (clear() forgets them), and keeps
  // the ids of their successors: where a move leads is fixed by the
  // lattice, whatever the map says. A search that runs on ids (forward
  // searches given a cache, lattice_search.hpp) then finds a state's
  // answers and its successors without a hash probe. Only when
  // numbers_states() (every yaw has at most 32 moves).
  static constexpr std::uint32_t kNoId = ~0u;
  [[nodiscard]] bool numbers_states() const { return enabled_; }
  // The id of s, numbered now if new.
  std::uint32_t id_of(LatticeState s) {
    if (2 * (states_.size() + 1) > slots_.size()) grow();
    Slot& slot = slots_[probe(s)];
    if (slot.entry != kEmpty) return slot.entry;
    const auto id = static_cast<std::uint32_t>(states_.size());
    slot = {id, detail::slot_tag(s)};
    by_block_[detail::pack_block(block_of(s.position))].push_back(id);
    states_.push_back(s);
    rows_.resize(rows_.size() + kSuccessors + stride_, kNoId);
    std::uint32_t* r = row(id);
    r[kKnown] = r[kUsable] = 0;
    return id;
  }
  // The id of s, or kNoId when it has none.
  [[nodiscard]] std::uint32_t find_id(LatticeState s) const {
    static_assert(kNoId == kEmpty);
    return slots_.empty() ? kNoId : slots_[probe(s)].entry;
  }
  // The moves of state `id` that `space` may use, as a mask over its yaw's
  // moves (bit k: moves_from(yaw).first + k), computed where not known.
  template <class Space>
  std::uint32_t usable_moves(const Space& space, std::uint32_t id) {
    const LatticeState s = states_[id];
    if (bypass(space, s)) return uncached_moves(space, s);
    const auto [first, last] = lattice_->moves_from(s.yaw);
    const std::uint32_t count = last.value() - first.value();
    const std::uint32_t all = count == 32 ? ~0u : (1u << count) - 1u;
    std::uint32_t* r = row(id);
    if (r[kKnown] != all) {
      if (!r[kKnown]) ++live_;
      for (std::uint32_t i = 0; i < count; ++i)
        if (!(r[kKnown] >> i & 1u) && space.usable_uncached(s, PrimitiveId(first.value() + i))) r[kUsable] |= 1u << i;
      r[kKnown] = all;
    }
    return r[kUsable];
  }
  // The id of the state move k of state `id` leads to (`to`, which the
  // caller has computed: Lattice::apply), numbered now if new.
  std::uint32_t successor(std::uint32_t id, std::uint32_t k, LatticeState to) {
    const std::size_t at = std::size_t{id} * row_words() + kSuccessors + k;
    if (rows_[at] == kNoId) {
      const std::uint32_t t = id_of(to);  // may grow rows_: index again
      rows_[at] = t;
    }
    return rows_[at];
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
  void clear() {
    states_.clear();
    rows_.clear();
    slots_.clear();
    by_block_.clear();
    live_ = 0;
  }

  // States with something cached, and (a pass over them) the moves whose answer is.
  [[nodiscard]] std::size_t size() const { return live_; }
  [[nodiscard]] std::size_t known_moves() const {
    std::size_t n = 0;
    for (std::size_t i = 0; i < states_.size(); ++i) n += static_cast<std::size_t>(std::popcount(rows_[i * row_words() + kKnown]));
    return n;
  }
  [[nodiscard]] std::size_t bytes() const {
    std::size_t n = states_.capacity() * sizeof(LatticeState) + rows_.capacity() * sizeof(std::uint32_t) +
                    slots_.capacity() * sizeof(Slot) +
                    detail::hashed_bytes(by_block_, sizeof(std::uint64_t) + sizeof(std::vector<std::uint32_t>));
    for (const auto& [id, list] : by_block_) n += list.capacity() * sizeof(std::uint32_t);
    return n;
  }

 private:
  // Forgets what the entries know of the moves whose swath box meets a
  // changed box: everything, or with `keep_usable` only the unusable ones.
  // (A move's answer depends only on the labels in its swath.)
  void drop(std::span<const KeyBox> changed, bool keep_usable) {
    for (const KeyBox& c : changed) {
      // A state's swath box meets c only when its position lies here.
      const KeyBox at{c.min - reach_.max, c.max - reach_.min};
      const VoxelKey lo = block_of(at.min), hi = block_of(at.max);
      const std::uint64_t n = std::uint64_t(hi.x - lo.x + 1) * std::uint64_t(hi.y - lo.y + 1) * std::uint64_t(hi.z - lo.z + 1);
      auto drop_meeting = [&](const std::vector<std::uint32_t>& list) {
        for (const std::uint32_t i : list) {
          std::uint32_t* r = row(i);
          if (!r[kKnown]) continue;
          const LatticeState s = states_[i];
          const KeyBox& b = boxes_[s.yaw.value()];
          if (!KeyBox{s.position + b.min, s.position + b.max}.meets(c)) continue;
          const std::uint32_t first = lattice_->moves_from(s.yaw).first.value();
          std::uint32_t hit = 0;
          for (std::uint32_t m = r[kKnown]; m; m &= m - 1) {
            const auto k = static_cast<std::uint32_t>(std::countr_zero(m));
            const KeyBox& mb = move_boxes_[first + k];
            hit |= std::uint32_t{KeyBox{s.position + mb.min, s.position + mb.max}.meets(c)} << k;
          }
          if (keep_usable) hit &= ~r[kUsable];
          r[kKnown] &= ~hit;
          r[kUsable] &= ~hit;
          if (hit && !r[kKnown]) --live_;
        }
      };
      if (n > by_block_.size()) {  // a large region: walk the stored blocks instead
        const KeyBox bb{lo, hi};
        for (const auto& [id, list] : by_block_)
          if (bb.contains(detail::unpack_block(id))) drop_meeting(list);
      } else {
        for (std::int32_t z = lo.z; z <= hi.z; ++z)
          for (std::int32_t y = lo.y; y <= hi.y; ++y)
            for (std::int32_t x = lo.x; x <= hi.x; ++x)
              if (const auto it = by_block_.find(detail::pack_block({x, y, z})); it != by_block_.end()) drop_meeting(it->second);
      }
    }
  }

  // A state's row: what a search reads of it, in one or two cache lines.
  static constexpr std::size_t kKnown = 0, kUsable = 1, kSuccessors = 2;  // bits per move of its yaw; then successor ids
  [[nodiscard]] std::size_t row_words() const { return kSuccessors + stride_; }
  std::uint32_t* row(std::uint32_t id) { return rows_.data() + std::size_t{id} * row_words(); }
  static constexpr std::uint32_t kEmpty = ~0u;
  struct Slot {
    std::uint32_t entry = kEmpty;  // an id
    std::uint16_t tag = 0;  // detail::slot_tag of states_[entry]
  };
  static constexpr std::int32_t kBlockShift = 4;  // 16^3 voxels a block

  template <class Space>
  [[nodiscard]] bool bypass(const Space& space, LatticeState s) const {
    return !enabled_ || (space.exempt && near(s.position, space.exempt_position));
  }
  [[nodiscard]] bool near(VoxelKey a, VoxelKey b) const {
    return std::abs(a.x - b.x) <= exempt_reach_ && std::abs(a.y - b.y) <= exempt_reach_ && std::abs(a.z - b.z) <= exempt_reach_;
  }
  static VoxelKey block_of(VoxelKey k) { return {k.x >> kBlockShift, k.y >> kBlockShift, k.z >> kBlockShift}; }
  [[nodiscard]] std::size_t slot_of(LatticeState s) const { return detail::local_slot(s, slots_.size() - 1); }
  // The slot holding s's id, or the empty one where it would go (slots_ not empty).
  [[nodiscard]] std::size_t probe(LatticeState s) const {
    const std::uint16_t tag = detail::slot_tag(s);
    std::size_t i = slot_of(s);
    for (; slots_[i].entry != kEmpty; i = (i + 1) & (slots_.size() - 1))
      if (slots_[i].tag == tag && states_[slots_[i].entry] == s) break;
    return i;
  }

  // The mask usable_moves answers, from the map (the states near the
  // exemption; at most 32 moves, as numbers_states() requires).
  template <class Space>
  [[nodiscard]] std::uint32_t uncached_moves(const Space& space, LatticeState s) const {
    const auto [first, last] = lattice_->moves_from(s.yaw);
    std::uint32_t mask = 0;
    for (std::uint32_t p = first.value(); p < last.value(); ++p)
      if (space.usable_uncached(s, PrimitiveId(p))) mask |= 1u << (p - first.value());
    return mask;
  }
  void grow() {
    slots_.assign(std::max<std::size_t>(1u << 12, slots_.size() * 2), Slot{});
    for (std::uint32_t n = 0; n < states_.size(); ++n) {
      std::size_t i = slot_of(states_[n]);
      while (slots_[i].entry != kEmpty) i = (i + 1) & (slots_.size() - 1);
      slots_[i] = {n, detail::slot_tag(states_[n])};
    }
  }

  const Lattice* lattice_;
  std::vector<KeyBox> boxes_;  // per yaw: the box of its moves' swath offsets
  std::vector<KeyBox> move_boxes_;  // per move: the box of its swath offsets
  KeyBox reach_{};             // their hull over every yaw
  std::int32_t exempt_reach_ = 0;
  bool enabled_ = true;
  std::uint32_t stride_ = 0;  // the most moves of any yaw
  // By id, in order of first use; never removed.
  std::vector<LatticeState> states_;
  std::vector<std::uint32_t> rows_;  // row_words() per id: known, usable, then the ids its moves lead to (or kNoId)
  std::vector<Slot> slots_;  // open addressing into the ids
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> by_block_;  // entries per block of their position
  std::size_t live_ = 0;  // entries with some bit known
};

template <class Space>
bool cached_usable(EdgeCache& cache, const Space& space, LatticeState s, PrimitiveId p) {
  return cache.usable(space, s, p);
}
template <class Space, class F>
void cached_for_each_usable(EdgeCache& cache, const Space& space, LatticeState s, F&& f) {
  cache.for_each_usable(space, s, f);
}

}  // namespace excov
