// The on-board queries of the paper, integer-only and allocation-free:
//   information_gain  I(s)    Alg. 1: unknown, unoccluded voxels in the frustum
//   information_gain_above    I(s) where only a value above a floor matters
//   coverage_gain     C(s|S)  Alg. 2: good, not yet observed, visible faces
//   mark_observed             C(s|S), and records those faces as observed
// Thread-safe over one shared `Tables`: each thread brings its own scratch.
//
// Semantics (docs/runtime.md): I(s) counts V_psi voxels only, and every
// occupied voxel whose cube meets the view volume hides (V_psi and the
// table's occluder voxels alike, a wall nearer than the near plane too);
// unknown voxels do not occlude for I(s); every visible face of an occupied
// voxel occludes (good, bad or already observed), only good unobserved ones
// count, and never one nearer than the near plane; a face between two
// occupied voxels is interior and neither occludes nor counts; counts are in faces.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "excov/runtime/detail/query_core.hpp"
#include "excov/runtime/lattice_state.hpp"
#include "excov/runtime/occupancy_map.hpp"
#include "excov/runtime/result.hpp"
#include "excov/runtime/tables.hpp"

namespace excov {

// Per-thread working memory. Sized once for a table (the first query does it
// if you did not); after that a query allocates nothing.
class QueryScratch {
 public:
  QueryScratch() = default;
  explicit QueryScratch(const Tables& t) { reserve(t); }
  void reserve(const Tables& t) {
    const auto& m = t.metadata();
    if (cells_.size() < t.max_box_volume()) cells_.resize(t.max_box_volume());
    if (occluded_.size() < m.max_voxel_records) occluded_.resize(m.max_voxel_records);
    const std::size_t words = std::size_t{(m.image_width + 63u) / 64u} * m.image_height;
    if (rows_.size() < words) rows_.resize(words);
    if (row_filled_.size() < m.image_height) row_filled_.resize(m.image_height);
    std::size_t faces = 0;
    for (const auto& f : t.view().frustums()) faces = std::max<std::size_t>(faces, f.faces.records.size());
    if (seen_.size() < faces) seen_.resize(faces);
  }
  [[nodiscard]] std::size_t bytes() const {
    return cells_.size() + occluded_.size() + rows_.size() * 8 + row_filled_.size() * 2 + seen_.size() * 4;
  }

 private:
  template <class M>
  friend Result<const std::uint8_t*> gather_frustum(const M&, const Tables&, LatticeState, QueryScratch&);
  template <class M>
  friend Result<std::uint32_t> coverage_query(const M&, const Tables&, LatticeState, QueryScratch&, bool);
  template <OccupancyMap M>
  friend Result<std::uint32_t> information_gain_above(const M&, const Tables&, LatticeState, std::uint32_t, QueryScratch&);
  template <OccupancyMap M>
  friend Result<std::uint32_t> mark_observed(M&, const Tables&, LatticeState, QueryScratch&);
  friend std::uint32_t information_gain_of_cells(const Tables&, const YawFrame&, const std::uint8_t*, std::uint32_t,
                                                 QueryScratch&);

  std::vector<std::uint8_t> cells_, occluded_;
  std::vector<std::uint64_t> rows_;
  std::vector<std::uint16_t> row_filled_;
  std::vector<std::uint32_t> seen_;
  std::uint32_t seen_count_ = 0;
};

// Checks the request and fills the scratch's dense box from the map.
template <class M>
Result<const std::uint8_t*> gather_frustum(const M& map, const Tables& t, LatticeState s, QueryScratch& scratch) {
  if (!t.valid(s.yaw))
    return Error{ErrorCode::kBadArgument, "yaw bin " + std::to_string(s.yaw.value()) + " out of range [0, " +
                                              std::to_string(t.yaw_count()) + ")"};
  if (map.voxel_size_um() != t.voxel_size_um())
    return Error{ErrorCode::kMismatch, t.name() + ": table is for " + std::to_string(t.voxel_size_um()) +
                                           " um voxels, the map has " + std::to_string(map.voxel_size_um()) + " um"};
  const YawFrame& y = t.yaw(s.yaw);
  const KeyBox range = map.key_range();
  if (!range.contains(s.position) || !kKeyRange.contains(s.position))
    return Error{ErrorCode::kBadArgument, "state position outside the map's key range"};
  const KeyBox box{s.position + y.box.min, s.position + y.box.max};
  if (!range.contains(box.min) || !range.contains(box.max))
    return Error{ErrorCode::kBadArgument, "frustum of the state leaves the map's key range"};
  scratch.reserve(t);
  std::uint8_t* cells = scratch.cells_.data();
  gather_cells(map, box, cells);
  return static_cast<const std::uint8_t*>(cells);
}

// I(s) where it matters that it exceeds `floor` (goal selection: a candidate
// at or below the floor cannot win): a result r > floor is I(s) exactly; a
// result r <= floor says only I(s) <= r, and costs less the sooner the
// occupied voxels near the camera hide what is unknown behind them.
template <OccupancyMap M>
Result<std::uint32_t> information_gain_above(const M& map, const Tables& t, LatticeState s, std::uint32_t floor,
                                             QueryScratch& scratch) {
  auto cells = gather_frustum(map, t, s, scratch);
  if (!cells) return cells.error();
  return detail::information_gain_core(t.yaw(s.yaw), cells.value(), scratch.occluded_.data(), floor);
}

// information_gain_above from labels laid out by the caller: frustum
// voxel v's cell (as gather_frustum packs it) at cells[yaw.dense_index[v]],
// with `yaw` one of t's frames or a copy of it whose index reads the
// caller's layout (a planner that keeps the flight volume's labels dense,
// gain_labels.hpp). The caller has checked what gather_frustum checks.
inline std::uint32_t information_gain_of_cells(const Tables& t, const YawFrame& yaw, const std::uint8_t* cells,
                                               std::uint32_t floor, QueryScratch& scratch) {
  scratch.reserve(t);
  return detail::information_gain_core(yaw, cells, scratch.occluded_.data(), floor);
}

// I(s): Alg. 1.
template <OccupancyMap M>
Result<std::uint32_t> information_gain(const M& map, const Tables& t, LatticeState s, QueryScratch& scratch) {
  return information_gain_above(map, t, s, 0, scratch);
}

template <class M>
Result<std::uint32_t> coverage_query(const M& map, const Tables& t, LatticeState s, QueryScratch& scratch, bool record) {
  auto cells = gather_frustum(map, t, s, scratch);
  if (!cells) return cells.error();
  const detail::CoverageBuffers b{scratch.rows_.data(), scratch.row_filled_.data(), record ? scratch.seen_.data() : nullptr};
  return detail::coverage_core(t.yaw(s.yaw), t.metadata(), cells.value(), b, &scratch.seen_count_);
}

// C(s|S): Alg. 2. S is implicit in the map's observed-face bits.
template <OccupancyMap M>
Result<std::uint32_t> coverage_gain(const M& map, const Tables& t, LatticeState s, QueryScratch& scratch) {
  return coverage_query(map, t, s, scratch, false);
}

// Marks the faces C(s|S) counts as observed in the map; returns their number.
template <OccupancyMap M>
Result<std::uint32_t> mark_observed(M& map, const Tables& t, LatticeState s, QueryScratch& scratch) {
  auto r = coverage_query(map, t, s, scratch, true);
  if (!r) return r;
  const YawFrame& y = t.yaw(s.yaw);
  for (std::uint32_t i = 0; i < scratch.seen_count_; ++i) {
    const std::uint32_t e = scratch.seen_[i];
    const VoxelKey k = s.position + rotated_offset(y.frustum->voxels.records[e >> 3], y.quarter_turns);
    map.mark_faces_observed(k, static_cast<std::uint8_t>(1u << (e & 7u)));
  }
  return r;
}

}  // namespace excov
