// The implicit 4D state lattice (the paper's Section II-B) over any
// OccupancyMap: the successors of a state are the table's motion primitives
// for its yaw, and an edge is usable only when every voxel of its swath is
// known free in the map and its end lies in the flight volume. The lattice
// holds no states; searches (lattice_search.hpp) expand it on demand. One
// lattice in the code base: the simulator runs this same code over its
// ground truth for the reachable states and the upper bound.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "excov/format/records.hpp"
#include "excov/format/strong_id.hpp"
#include "excov/planner/detail/split_mix.hpp"
#include "excov/runtime/lattice_state.hpp"
#include "excov/runtime/occupancy_map.hpp"
#include "excov/runtime/tables.hpp"

namespace excov {

// Moves of the lattice, read from a verified table. Cheap to share between
// threads (immutable after construction).
class Lattice {
 public:
  explicit Lattice(const Tables& tables);

  [[nodiscard]] const Tables& tables() const { return *tables_; }
  [[nodiscard]] std::size_t yaw_count() const { return tables_->yaw_count(); }
  [[nodiscard]] const format::PrimitiveRecord& primitive(PrimitiveId p) const { return prims_[p.value()]; }
  [[nodiscard]] std::span<const format::VoxelOffset> swath(PrimitiveId p) const { return view().swath_of(p.value()); }
  // The primitives that start at `yaw`: ids [first, last).
  [[nodiscard]] std::pair<PrimitiveId, PrimitiveId> moves_from(YawBin yaw) const;
  // The primitives that end at `yaw` (for backward searches), by id.
  [[nodiscard]] std::span<const PrimitiveId> moves_into(YawBin yaw) const;
  // Where primitive p leads from s (p must start at s.yaw).
  [[nodiscard]] LatticeState apply(LatticeState s, PrimitiveId p) const {
    const auto& r = primitive(p);
    return {s.position + VoxelKey{r.dx, r.dy, r.dz}, YawBin(r.end_yaw)};
  }
  // The state p comes from when it ends in t (p must end at t.yaw).
  [[nodiscard]] LatticeState unapply(LatticeState t, PrimitiveId p) const {
    const auto& r = primitive(p);
    return {t.position + VoxelKey{-r.dx, -r.dy, -r.dz}, YawBin(r.start_yaw)};
  }
  // The largest speed of any move, micrometres per millisecond: the
  // admissible A* heuristic is distance / this.
  [[nodiscard]] double max_speed_um_per_ms() const { return max_speed_; }
  // The largest cost of any move, milliseconds (the searches' bucket ring).
  [[nodiscard]] std::uint32_t max_cost_ms() const { return max_cost_; }
  // Voxel size of the table, micrometres.
  [[nodiscard]] std::uint32_t voxel_size_um() const { return tables_->voxel_size_um(); }
  // The voxels the body occupies standing at `position` (the swath of the
  // first turn in place of yaw 0: for a cylinder exactly the body, for a box
  // the cylinder around it), as offsets.
  [[nodiscard]] std::span<const format::VoxelOffset> body() const { return body_; }

 private:
  [[nodiscard]] const format::TableView& view() const { return tables_->view(); }
  const Tables* tables_;
  std::span<const format::PrimitiveRecord> prims_;
  std::vector<std::vector<PrimitiveId>> into_;
  std::span<const format::VoxelOffset> body_;
  double max_speed_ = 1;
  std::uint32_t max_cost_ = 0;
};

// Which edges a search may use: swaths known free in `map` and ends inside
// `volume`, except that the voxels of the body at `exempt_position` count as
// free whatever the map says (the MAV stands there: its first move is
// possible before its sensor has seen the space it occupies, and a voxel the
// sensor model blurred into "occupied" next to a wall does not trap it).
class EdgeCache;
// Defined in edge_cache.hpp (FreeSpace::usable through a cache).
template <class Space>
bool cached_usable(EdgeCache& cache, const Space& space, LatticeState s, PrimitiveId p);
template <class Space, class F>
void cached_for_each_usable(EdgeCache& cache, const Space& space, LatticeState s, F&& f);

template <OccupancyMap M>
struct FreeSpace {
  const M& map;
  KeyBox volume;
  const Lattice& lattice;
  bool exempt = false;
  VoxelKey exempt_position{};
  // Optional: usability kept between replans (edge_cache.hpp); whoever sets
  // it includes edge_cache.hpp and keeps the cache exact.
  EdgeCache* edges = nullptr;

  [[nodiscard]] bool free(VoxelKey k) const { return map.label(k) == Label::kFree || exempted(k); }
  // Unknown, or occupied by a sensor model's blur next to a wall: where the
  // body is, there is nothing.
  [[nodiscard]] bool exempted(VoxelKey k) const {
    if (!exempt) return false;
    for (const auto& b : lattice.body())
      if (exempt_position + VoxelKey{b.dx, b.dy, b.dz} == k) return true;
    return false;
  }
  // Edge p from s: its end in the volume and every swath voxel free.
  [[nodiscard]] bool usable(LatticeState s, PrimitiveId p) const {
    return edges ? cached_usable(*edges, *this, s, p) : usable_uncached(s, p);
  }
  // f(p) for each usable move p from s, in id order (one cache lookup for
  // all of them: what the searches ask).
  template <class F>
  void for_each_usable(LatticeState s, F&& f) const {
    if (edges) return cached_for_each_usable(*edges, *this, s, f);
    const auto [first, last] = lattice.moves_from(s.yaw);
    for (std::uint32_t p = first.value(); p < last.value(); ++p)
      if (usable_uncached(s, PrimitiveId(p))) f(PrimitiveId(p));
  }
  [[nodiscard]] bool usable_uncached(LatticeState s, PrimitiveId p) const {
    const LatticeState t = lattice.apply(s, p);
    if (!volume.contains(t.position)) return false;
    if constexpr (CursorMap<M>) {
      auto c = map.cursor();
      for (const auto& v : lattice.swath(p)) {
        const VoxelKey k = s.position + VoxelKey{v.dx, v.dy, v.dz};
        if (c.label(k) != Label::kFree && !exempted(k)) return false;
      }
    } else {
      for (const auto& v : lattice.swath(p))
        if (!free(s.position + VoxelKey{v.dx, v.dy, v.dz})) return false;
    }
    return true;
  }
};

// Whether the exemption at p changes any answer of a FreeSpace: some voxel
// of the body there is not known free. Usually the MAV stands in known free
// space (it flew there through swaths known free), and then a FreeSpace
// built with `exempt` = this answers the same without the exemption, and
// the edge cache need not bypass the states around p.
template <OccupancyMap M>
bool body_needs_exemption(const M& map, const Lattice& lattice, VoxelKey p) {
  for (const auto& b : lattice.body())
    if (map.label(p + VoxelKey{b.dx, b.dy, b.dz}) != Label::kFree) return true;
  return false;
}

}  // namespace excov

// Hashes for the strong types, so they can key unordered containers.
template <>
struct std::hash<excov::VoxelKey> {
  std::size_t operator()(const excov::VoxelKey& k) const noexcept {
    std::uint64_t h = 0x9E3779B97F4A7C15ull;
    for (std::int32_t v : {k.x, k.y, k.z}) h = (h ^ static_cast<std::uint32_t>(v)) * 0x100000001B3ull + (h >> 29);
    return static_cast<std::size_t>(h ^ (h >> 32));
  }
};
template <>
struct std::hash<excov::LatticeState> {
  std::size_t operator()(const excov::LatticeState& s) const noexcept {
    return std::hash<excov::VoxelKey>{}(s.position) * 31u + s.yaw.value();
  }
};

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
// `mask` + 1 >= 1024 slots (the searches' and the edge cache's), chosen so
// that nearby states share memory: the states of one 4^3-voxel cube and 16
// yaws fall within 1,024 slots from a mixed base for the cube (not aligned,
// so the cubes' patterns interleave instead of colliding). A search asks
// for the neighbours of what it just asked, so its probes stay in a few
// pages. A hash that mixes the whole state probes 4x less and is slower:
// over the statue's millions of states each probe then misses the cache
// (docs/benchmarks.md).
inline std::size_t local_slot(const LatticeState& s, std::size_t mask) {
  const VoxelKey k = s.position;
  const std::uint32_t y = s.yaw.value();
  const std::uint64_t cube = mix64(static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.x >> 2)) * 0x9E3779B97F4A7C15ull +
                                   static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.y >> 2)) * 0xC2B2AE3D27D4EB4Full +
                                   static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.z >> 2)) * 0x165667B19E3779F9ull + (y >> 4));
  return static_cast<std::size_t>((cube + local_index(s)) & mask);
}
// A 16-bit fingerprint of a state, kept in those tables' slots beside the
// index: a probe compares it first and reads the state itself (in another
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

// FreeSpace's optional cache: defined after the lattice it reads, so every
// user of FreeSpace sees cached_usable's definition.
#include "excov/planner/edge_cache.hpp"
