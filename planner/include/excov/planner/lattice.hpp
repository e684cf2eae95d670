// The implicit 4D state lattice (the paper's Section II-B): the successors
// of a state are the table's motion primitives for its yaw. Which of them
// a planner may fly over its map is FreeSpace's (free_space.hpp); the
// lattice holds no states, searches (lattice_search.hpp) expand it on
// demand and number what they reach in a StateIndex (state_index.hpp). One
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
#include "excov/runtime/lattice_state.hpp"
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

