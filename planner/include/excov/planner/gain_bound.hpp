// An upper bound on I(s) for a few hundred additions instead of a walk of
// the frustum with its occlusion lists. I(s) counts unknown V_psi voxels
// (less the hidden ones), so, over the map's 4^3 cells c,
//
//   I(s) <= B(s) = sum_c min(unknown voxels of c, V_psi(s) voxels in c).
//
// Goal selection skips a candidate whose B(s) * exp(-lambda l) cannot beat
// the best U1 found so far: late in an exploration most candidates look
// mostly at known space, and their I(s) is never computed.
//
// The V_psi voxels per cell depend only on the yaw and on the state's
// position modulo 4 (its phase): one list per (yaw, phase), made from the
// table's voxel records when first needed, as runs of cells along x. The
// unknown voxels per cell are kept in one dense array over the cells a
// frustum of a state in the flight volume can reach (a byte a cell, x
// fastest), so a run of the list reads a run of bytes: no lookup per cell
// (goal selection asks B(s) of every candidate, about ten thousand a replan
// late in an exploration). They are counted per 16^3 block when first
// needed and again after the block's invalidation (`invalidate`, the
// contract of GainCache): counts never read stale. A state whose frustum
// leaves that array (its position outside the volume), or every state when
// the volume is too large for it (more than kMaxCells cells: an unbounded
// volume), gets the trivial bound |V_psi|: still exact, never skipped.
// Ask it always of the same map (the planners: GainView of theirs, with
// the flight volume).
//
// With `leave_out_sealed`, the unknown voxels of sealed pockets
// (sealed_unknown.hpp) are not counted either: a tighter bound, for states
// whose camera voxels are free, found again from scratch at the first bound
// asked after the map changed (a pass over the volume: worth it late in an
// exploration, where most of the slack is in such pockets). A state whose
// camera voxels are not all inside the volume gets |V_psi|.
//
// In level flight (`level_flight`: every state asked of is at a height in
// [z0, z1]) no V_psi voxel lies outside [z0 + lowest V_psi offset,
// z1 + highest], and unknown voxels outside that band are not counted: the
// layers under a ceiling no camera reaches would otherwise share cells
// with the frustum's top. A state at another height gets |V_psi|.
// Standard library only.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <vector>

#include "excov/planner/detail/stale_blocks.hpp"
#include "excov/planner/sealed_unknown.hpp"
#include "excov/runtime/lattice_state.hpp"
#include "excov/runtime/occupancy_map.hpp"
#include "excov/runtime/tables.hpp"
#include "excov/runtime/voxel_key.hpp"

namespace excov {

class GainBound {
 public:
  static constexpr std::int32_t kCellShift = 2;   // 4^3 voxels a cell
  static constexpr std::int32_t kBlockShift = 2;  // 4^3 cells a block (16^3 voxels)
  // The largest count array (bytes) kept; a larger volume gets the trivial bound.
  static constexpr std::int64_t kMaxCells = std::int64_t{1} << 26;

  // Counts for states whose position lies in `volume` (the planner's flight
  // volume): its cells grown by the reach of every yaw's frustum box.
  GainBound(const Tables& t, const KeyBox& volume, bool leave_out_sealed = false)
      : tables_(&t), phases_(t.yaw_count() * kPhases), volume_(volume), sealing_(leave_out_sealed),
        sealed_(leave_out_sealed ? volume : KeyBox{{0, 0, 0}, {-1, -1, -1}}) {
    if (sealing_)
      for (std::size_t y = 0; y < t.yaw_count(); ++y) cameras_.push_back(camera_voxels(t, YawBin(static_cast<std::uint16_t>(y))));
    KeyBox reach{{0, 0, 0}, {0, 0, 0}};
    for (std::size_t y = 0; y < t.yaw_count(); ++y) reach = reach.hull(t.yaw(YawBin(static_cast<std::uint16_t>(y))).box);
    std::int64_t n[3], lo[3];
    const std::int64_t vmin[3] = {volume.min.x, volume.min.y, volume.min.z}, vmax[3] = {volume.max.x, volume.max.y, volume.max.z};
    const std::int64_t rmin[3] = {reach.min.x, reach.min.y, reach.min.z}, rmax[3] = {reach.max.x, reach.max.y, reach.max.z};
    std::int64_t cells = 1;
    for (int a = 0; a < 3; ++a) {
      // Whole blocks, so that a block's cells are all in the array.
      lo[a] = (vmin[a] + rmin[a]) >> kBlockVoxelShift;
      n[a] = ((vmax[a] + rmax[a]) >> kBlockVoxelShift) - lo[a] + 1;
      if (n[a] < 1) return;  // an empty volume
      cells *= n[a] << kBlockShift;
      if (cells > kMaxCells) return;
    }
    const VoxelKey block_lo{static_cast<std::int32_t>(lo[0]), static_cast<std::int32_t>(lo[1]), static_cast<std::int32_t>(lo[2])};
    const VoxelKey blocks_n{static_cast<std::int32_t>(n[0]), static_cast<std::int32_t>(n[1]), static_cast<std::int32_t>(n[2])};
    cell_lo_ = {block_lo.x << kBlockShift, block_lo.y << kBlockShift, block_lo.z << kBlockShift};
    cells_n_ = {blocks_n.x << kBlockShift, blocks_n.y << kBlockShift, blocks_n.z << kBlockShift};
    counts_.assign(static_cast<std::size_t>(cells), 0);
    blocks_ = detail::StaleBlocks(block_lo, blocks_n);
  }

  // B(s) >= I(s) for the map as it is now (if every change since the counts
  // were taken was passed to invalidate). Precondition: s.yaw is a yaw of
  // the tables and s's frustum box lies inside map.key_range() (what
  // information_gain checks first); leaving out sealed pockets, also s's
  // camera voxel free in `map`.
  template <OccupancyMap M>
  std::uint32_t upper_bound(const M& map, LatticeState s) {
    if (sealing_ && sealed_dirty_ && !counts_.empty()) {
      sealed_changed_.clear();
      sealed_.find(map, sealed_changed_);
      blocks_.invalidate(sealed_changed_);
      sealed_dirty_ = false;
    }
    const Phase& ph = phase(s);
    if (level_ && (s.position.z < level_z_[0] || s.position.z > level_z_[1])) return ph.total;  // outside the band's heights
    if (sealing_)
      for (const VoxelKey c : cameras_[s.yaw.value()])
        if (!volume_.contains(s.position + c)) return ph.total;  // a line of sight may leave the volume
    const VoxelKey q{s.position.x >> kCellShift, s.position.y >> kCellShift, s.position.z >> kCellShift};
    const VoxelKey lo = q + ph.extent.min, hi = q + ph.extent.max;
    if (ph.runs.empty() || !counted_region(lo) || !counted_region(hi)) return ph.total;
    // Recount the blocks this frustum spans that changed since they were counted.
    blocks_.bring_up_to_date(block_of(lo), block_of(hi), [&](VoxelKey b) { recount(map, b); });
    const std::uint8_t* at = counts_.data() + cell_index(q);
    std::uint32_t sum = 0;
    for (const Run& r : ph.runs) {
      const std::uint8_t* u = at + r.offset;
      const std::uint8_t* v = ph.counts.data() + r.first;
      for (std::uint32_t k = 0; k < r.length; ++k) sum += std::min(u[k], v[k]);
    }
    return sum;
  }

  // From now on every state asked of is at a height in [z0, z1] (widened
  // to take in earlier calls'); recounts everything when it widens.
  void level_flight(std::int32_t z0, std::int32_t z1) {
    if (level_ && z0 >= level_z_[0] && z1 <= level_z_[1]) return;
    if (!level_) {
      band_dz_ = {std::numeric_limits<std::int32_t>::max(), std::numeric_limits<std::int32_t>::min()};
      for (std::size_t y = 0; y < tables_->yaw_count(); ++y) {
        const YawFrame& f = tables_->yaw(YawBin(static_cast<std::uint16_t>(y)));
        const auto& records = f.frustum->voxels.records;
        for (std::size_t i = 0; i < f.initial_state.size(); ++i) {
          if (f.initial_state[i] == YawFrame::kUncounted) continue;
          band_dz_[0] = std::min<std::int32_t>(band_dz_[0], records[i].dz);
          band_dz_[1] = std::max<std::int32_t>(band_dz_[1], records[i].dz);
        }
      }
      level_z_ = {z0, z1};
    } else {
      level_z_ = {std::min(level_z_[0], z0), std::max(level_z_[1], z1)};
    }
    level_ = true;
    blocks_.invalidate(std::span<const KeyBox>(&kKeyRange, 1));
  }

  // The map's labels may have changed inside these boxes.
  void invalidate(std::span<const KeyBox> changed) {
    if (!changed.empty()) sealed_dirty_ = true;
    blocks_.invalidate(changed);
  }
  void invalidate(const KeyBox& changed) { invalidate(std::span<const KeyBox>(&changed, 1)); }
  void clear() { invalidate(kKeyRange); }

  // Blocks counted and not invalidated since.
  [[nodiscard]] std::size_t blocks() const { return blocks_.fresh(); }
  // False when the volume was too large to count: every B(s) is then |V_psi|.
  [[nodiscard]] bool counting() const { return !counts_.empty(); }
  // Whether sealed pockets are left out.
  [[nodiscard]] bool leaves_out_sealed() const { return sealing_ && sealed_.searching(); }
  [[nodiscard]] std::size_t bytes() const {
    std::size_t n = counts_.capacity() + blocks_.bytes() + counted_voxels_.capacity() + sealed_.bytes() +
                    sealed_changed_.capacity() * sizeof(KeyBox);
    for (const Phase& p : phases_) n += p.runs.capacity() * sizeof(Run) + p.counts.capacity();
    return n;
  }

 private:
  static constexpr std::size_t kPhases = 64;  // position modulo 4, per axis
  static constexpr std::int32_t kBlockVoxelShift = kCellShift + kBlockShift;
  static_assert(kBlockVoxelShift == detail::StaleBlocks::kVoxelShift);

  // Cells of one (yaw, phase) along x: `length` cells from `offset` (in the
  // count array, from the state's cell), V_psi voxels at counts[first..].
  struct Run {
    std::int64_t offset;
    std::uint32_t first, length;
  };
  struct Phase {
    bool built = false;
    std::vector<Run> runs;             // z, y, x order
    std::vector<std::uint8_t> counts;  // V_psi voxels per cell (at most 64)
    KeyBox extent{};                   // hull of the cell offsets
    std::uint32_t total = 0;           // |V_psi|
  };

  static VoxelKey block_of(VoxelKey cell) { return {cell.x >> kBlockShift, cell.y >> kBlockShift, cell.z >> kBlockShift}; }
  [[nodiscard]] bool counted_region(VoxelKey cell) const {
    return !counts_.empty() && cell.x >= cell_lo_.x && cell.y >= cell_lo_.y && cell.z >= cell_lo_.z &&
           cell.x < cell_lo_.x + cells_n_.x && cell.y < cell_lo_.y + cells_n_.y && cell.z < cell_lo_.z + cells_n_.z;
  }
  [[nodiscard]] std::size_t cell_index(VoxelKey cell) const {
    return (static_cast<std::size_t>(cell.z - cell_lo_.z) * static_cast<std::size_t>(cells_n_.y) +
            static_cast<std::size_t>(cell.y - cell_lo_.y)) *
               static_cast<std::size_t>(cells_n_.x) +
           static_cast<std::size_t>(cell.x - cell_lo_.x);
  }
  const Phase& phase(LatticeState s) {
    const std::size_t k = s.yaw.value() * kPhases + std::size_t((s.position.z & 3) << 4 | (s.position.y & 3) << 2 | (s.position.x & 3));
    Phase& p = phases_[k];
    if (p.built) return p;
    const YawFrame& f = tables_->yaw(s.yaw);
    const VoxelKey phi{s.position.x & 3, s.position.y & 3, s.position.z & 3};
    std::map<std::array<std::int32_t, 3>, std::uint16_t> per_cell;  // (z, y, x): once per (yaw, phase)
    const auto& records = f.frustum->voxels.records;
    for (std::size_t i = 0; i < f.initial_state.size(); ++i) {
      if (f.initial_state[i] == YawFrame::kUncounted) continue;  // an occluder: I(s) never counts it
      const VoxelKey o = phi + rotated_offset(records[i], f.quarter_turns);
      ++per_cell[{o.z >> kCellShift, o.y >> kCellShift, o.x >> kCellShift}];
    }
    std::optional<VoxelKey> previous;
    for (const auto& [c, n] : per_cell) {
      const VoxelKey d{c[2], c[1], c[0]};
      p.extent = previous ? p.extent.hull(d) : KeyBox{d, d};
      p.total += n;
      if (counts_.empty()) continue;  // nothing counted: only |V_psi| is asked
      // A new run unless this cell follows the last one along x.
      if (!previous || previous->z != d.z || previous->y != d.y || previous->x + 1 != d.x)
        p.runs.push_back({(std::int64_t{d.z} * cells_n_.y + d.y) * cells_n_.x + d.x, static_cast<std::uint32_t>(p.counts.size()), 0});
      p.counts.push_back(static_cast<std::uint8_t>(n));
      ++p.runs.back().length;
      previous = d;
    }
    p.built = true;
    return p;
  }

  // Counts the unknown voxels per cell of block b from the map. Voxels
  // outside the map's key range count as unknown (they lie in no frustum a
  // query accepts, and more can only loosen the bound).
  template <OccupancyMap M>
  void recount(const M& map, VoxelKey b) {
    constexpr std::int32_t n = 1 << kBlockVoxelShift, cn = 1 << kBlockShift;
    const VoxelKey o{b.x * n, b.y * n, b.z * n};
    const VoxelKey c0{b.x * cn, b.y * cn, b.z * cn};
    std::array<std::uint8_t, 64> counts;  // x fastest, within the block
    counts.fill(64);
    const KeyBox range = map.key_range();
    const KeyBox box{{std::max(o.x, range.min.x), std::max(o.y, range.min.y), std::max(o.z, range.min.z)},
                     {std::min(o.x + n - 1, range.max.x), std::min(o.y + n - 1, range.max.y), std::min(o.z + n - 1, range.max.z)}};
    if (box.min.x <= box.max.x && box.min.y <= box.max.y && box.min.z <= box.max.z) {
      const std::int32_t sx = box.max.x - box.min.x + 1, sy = box.max.y - box.min.y + 1, sz = box.max.z - box.min.z + 1;
      counted_voxels_.resize(static_cast<std::size_t>(sx) * sy * sz);
      gather_cells(map, box, counted_voxels_.data());
      std::size_t i = 0;
      for (std::int32_t z = 0; z < sz; ++z)
        for (std::int32_t y = 0; y < sy; ++y)
          for (std::int32_t x = 0; x < sx; ++x, ++i)
            if (static_cast<Label>(counted_voxels_[i] & 3u) != Label::kUnknown ||
                (level_ && (box.min.z + z < level_z_[0] + band_dz_[0] || box.min.z + z > level_z_[1] + band_dz_[1])) ||
                (sealing_ && sealed_.sealed(box.min + VoxelKey{x, y, z}))) {
              const VoxelKey v{box.min.x - o.x + x, box.min.y - o.y + y, box.min.z - o.z + z};
              --counts[static_cast<std::size_t>(((v.z >> kCellShift) * cn + (v.y >> kCellShift)) * cn + (v.x >> kCellShift))];
            }
    }
    for (std::int32_t z = 0; z < cn; ++z)
      for (std::int32_t y = 0; y < cn; ++y)
        std::copy_n(counts.data() + (z * cn + y) * cn, cn, counts_.data() + cell_index(c0 + VoxelKey{0, y, z}));
  }

  const Tables* tables_;
  std::vector<Phase> phases_;  // yaw * kPhases + phase, built when first used
  KeyBox volume_;
  // The counted region: cells [cell_lo_, cell_lo_ + cells_n_), whole blocks.
  VoxelKey cell_lo_{}, cells_n_{};
  std::vector<std::uint8_t> counts_;  // unknown voxels per cell, x fastest; empty: not counting
  detail::StaleBlocks blocks_;        // blocks out of date: until counted, and again after invalidation
  std::vector<std::uint8_t> counted_voxels_;  // a gathered block, scratch
  bool level_ = false;                        // level_flight: count only the band
  std::array<std::int32_t, 2> level_z_{}, band_dz_{};  // the states' heights; V_psi's lowest and highest offsets
  bool sealing_ = false;                      // leave out sealed pockets
  bool sealed_dirty_ = true;                  // the map changed since sealed_ was found
  SealedUnknown sealed_;
  std::vector<std::vector<VoxelKey>> cameras_;  // per yaw: camera_voxels
  std::vector<KeyBox> sealed_changed_;          // where sealed_ changed, scratch
};

}  // namespace excov
