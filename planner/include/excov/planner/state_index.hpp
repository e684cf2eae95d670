// The planner's one mapping from lattice states to dense ids (SBPL's rule:
// the environment owns the mapping from state to id, and every search and
// cache only ever sees ids). Ids are 0, 1, ... in order of first use and
// never reused for the index's life, so arrays indexed by id (the searches'
// nodes, the edge cache's answers, I(s) per state, the looked-from set, the
// nbv tree) stay valid as it grows. Beside each id it keeps the ids its
// moves lead to and come from, filled as searches ask (where a move leads
// is fixed by the lattice, whatever the map says: a search expands a state
// without a probe once it has been there), and the ids per 16^3 block of
// their position, which an invalidation near a change visits instead of
// every id.
//
// Layout: the states in one array by id, found through an open-addressing
// table probed from detail::local_slot (the states of a 4^3 cube and its 16
// yaws share its cache lines, and a search asks for the neighbours of what
// it just asked) with a 16-bit tag per slot that tells most other states
// apart without reading them. Standard library only.
#pragma once

#include <cstddef>
#include <algorithm>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "excov/planner/detail/block_id.hpp"
#include "excov/planner/detail/split_mix.hpp"
#include "excov/planner/lattice.hpp"

namespace excov::detail {
// A state's place among the 1,024 slots of its cube and yaw group (the low
// four bits of the yaw, then the low two of each coordinate): the yaws of
// one position are adjacent, so a search's turns in place (two of its five
// moves a state with the reference table) probe the cache line it has just read.
inline std::uint32_t local_index(const LatticeState& s) {
  const VoxelKey k = s.position;
  return (s.yaw.value() & 15u) | (k.x & 3) << 4 | (k.y & 3) << 6 | (k.z & 3) << 8;
}
// The home slot of a state in a power-of-two open-addressing table of
// `mask` + 1 >= 1024 slots (StateIndex's), chosen so
// that nearby states share memory: the states of one 4^3-voxel cube and 16
// yaws fall within 1,024 slots from a mixed base for the cube (not aligned,
// so the cubes' patterns interleave instead of colliding). A search asks
// for the neighbours of what it just asked, so its probes stay in a few
// pages. A hash that mixes the whole state probes less and is slower: over
// millions of states each probe then misses the cache (docs/benchmarks.md).
inline std::size_t local_slot(const LatticeState& s, std::size_t mask) {
  const VoxelKey k = s.position;
  const std::uint32_t y = s.yaw.value();
  const std::uint64_t cube = mix64(static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.x >> 2)) * 0x9E3779B97F4A7C15ull +
                                   static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.y >> 2)) * 0xC2B2AE3D27D4EB4Full +
                                   static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.z >> 2)) * 0x165667B19E3779F9ull + (y >> 4));
  return static_cast<std::size_t>((cube + local_index(s)) & mask);
}
// A 16-bit fingerprint of a state, kept in the table's slots beside the
// id: a probe compares it first and reads the state itself (in another
// array, so another cache miss) only when it matches. The states a probe
// passes are mostly other states of the same region, and the tag tells
// them apart: its low 10 bits are local_slot's place within the cube, the
// high 6 the cube's position modulo 4.
inline std::uint16_t slot_tag(const LatticeState& s) {
  const VoxelKey k = s.position;
  const std::uint32_t cube = (k.x >> 2 & 3) | (k.y >> 2 & 3) << 2 | (k.z >> 2 & 3) << 4;
  return static_cast<std::uint16_t>(local_index(s) | cube << 10);
}
}  // namespace excov::detail

namespace excov {

class StateIndex {
 public:
  static constexpr std::uint32_t kNoId = ~0u;
  // Ids are grouped by blocks of 2^kBlockShift voxels a side.
  static constexpr std::int32_t kBlockShift = 4;

  explicit StateIndex(const Lattice& lattice);

  // The id of s, numbered now if new.
  std::uint32_t id_of(LatticeState s) {
    if (2 * (states_.size() + 1) > slots_.size()) grow();
    const std::size_t i = probe(s);
    if (slots_[i].id != kNoId) return slots_[i].id;
    const auto id = static_cast<std::uint32_t>(states_.size());
    slots_[i] = {id, detail::slot_tag(s)};
    states_.push_back(s);
    successors_.resize(successors_.size() + out_stride_, kNoId);
    predecessors_.resize(predecessors_.size() + in_stride_, kNoId);
    by_block_[detail::pack_block(block_of(s.position))].push_back(id);
    return id;
  }
  // The id of s, or kNoId when it has none.
  [[nodiscard]] std::uint32_t find(LatticeState s) const { return slots_.empty() ? kNoId : slots_[probe(s)].id; }
  [[nodiscard]] const LatticeState& state(std::uint32_t id) const { return states_[id]; }
  [[nodiscard]] std::size_t size() const { return states_.size(); }

  // The id of the state move k of id's yaw leads to: `to`, which the
  // caller has computed (Lattice::apply with moves_from(yaw).first + k).
  std::uint32_t successor(std::uint32_t id, std::uint32_t k, LatticeState to) {
    const std::size_t at = std::size_t{id} * out_stride_ + k;
    if (successors_[at] == kNoId) {
      const std::uint32_t t = id_of(to);  // may grow successors_: index again
      successors_[at] = t;
    }
    return successors_[at];
  }
  // The id of the state that move j of moves_into(id's yaw) comes from:
  // `from` (Lattice::unapply).
  std::uint32_t predecessor(std::uint32_t id, std::uint32_t j, LatticeState from) {
    const std::size_t at = std::size_t{id} * in_stride_ + j;
    if (predecessors_[at] == kNoId) {
      const std::uint32_t f = id_of(from);
      predecessors_[at] = f;
    }
    return predecessors_[at];
  }

  // f(id) for every id whose position lies in a block that meets
  // `positions` (a superset of the ids positioned inside it, by block).
  template <class F>
  void for_each_near(const KeyBox& positions, F&& f) const {
    const VoxelKey lo = block_of(positions.min), hi = block_of(positions.max);
    const double blocks = double(hi.x - lo.x + 1) * double(hi.y - lo.y + 1) * double(hi.z - lo.z + 1);
    if (blocks > static_cast<double>(by_block_.size())) {  // a large region: walk the stored blocks instead
      const KeyBox bb{lo, hi};
      for (const auto& [block, ids] : by_block_)
        if (bb.contains(detail::unpack_block(block)))
          for (const std::uint32_t id : ids) f(id);
      return;
    }
    for (std::int32_t z = lo.z; z <= hi.z; ++z)
      for (std::int32_t y = lo.y; y <= hi.y; ++y)
        for (std::int32_t x = lo.x; x <= hi.x; ++x)
          if (const auto it = by_block_.find(detail::pack_block({x, y, z})); it != by_block_.end())
            for (const std::uint32_t id : it->second) f(id);
  }

  // Memory held (capacity; the block lists' hash nodes estimated), bytes.
  [[nodiscard]] std::size_t bytes() const;

  static VoxelKey block_of(VoxelKey k) { return {k.x >> kBlockShift, k.y >> kBlockShift, k.z >> kBlockShift}; }

 private:
  struct Slot {
    std::uint32_t id = kNoId;
    std::uint16_t tag = 0;  // detail::slot_tag of states_[id]
  };
  // The slot holding s's id, or the empty one where it would go.
  [[nodiscard]] std::size_t probe(LatticeState s) const {
    const std::uint16_t tag = detail::slot_tag(s);
    const std::size_t mask = slots_.size() - 1;
    std::size_t i = detail::local_slot(s, mask);
    for (; slots_[i].id != kNoId; i = (i + 1) & mask)
      if (slots_[i].tag == tag && states_[slots_[i].id] == s) break;
    return i;
  }
  void grow();

  std::uint32_t out_stride_ = 0, in_stride_ = 0;  // the most moves from / into any yaw
  std::vector<LatticeState> states_;              // by id
  std::vector<Slot> slots_;                        // open addressing into the ids
  std::vector<std::uint32_t> successors_, predecessors_;  // out_stride_ / in_stride_ per id, kNoId until asked
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> by_block_;  // ids per block of their position
};

// A set of states of one StateIndex, a bit per id (the states a planner has
// looked from).
class StateSet {
 public:
  explicit StateSet(StateIndex& index) : index_(&index) {}
  [[nodiscard]] const StateIndex& index() const { return *index_; }
  void insert(LatticeState s) {
    const std::uint32_t id = index_->id_of(s);
    if (id >= bits_.size()) bits_.resize(std::max<std::size_t>(std::size_t{id} + 1, index_->size()), false);
    size_ += !bits_[id];
    bits_[id] = true;
  }
  // By id in index(), or by state.
  [[nodiscard]] bool contains(std::uint32_t id) const { return id < bits_.size() && bits_[id]; }
  [[nodiscard]] bool contains(LatticeState s) const { return contains(index_->find(s)); }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] std::size_t bytes() const { return bits_.capacity() / 8; }

 private:
  StateIndex* index_;
  std::vector<bool> bits_;
  std::size_t size_ = 0;
};

}  // namespace excov
