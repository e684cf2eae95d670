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
// table's voxel records when first needed. The unknown voxels per cell are
// kept per 16^3 block of the map, counted when first needed and dropped
// where the map may have changed (`invalidate`, the contract of GainCache).
// Counts never read stale: a block is recounted after its invalidation.
// Ask it always of the same map (the planners: GainView of theirs, with
// the flight volume).
// Standard library only.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <span>
#include <unordered_map>
#include <vector>

#include "excov/runtime/detail/block_id.hpp"
#include "excov/runtime/detail/hashed_bytes.hpp"
#include "excov/runtime/lattice_state.hpp"
#include "excov/runtime/occupancy_map.hpp"
#include "excov/runtime/tables.hpp"
#include "excov/runtime/voxel_key.hpp"

namespace excov {

class GainBound {
 public:
  static constexpr std::int32_t kCellShift = 2;   // 4^3 voxels a cell
  static constexpr std::int32_t kBlockShift = 2;  // 4^3 cells a block (16^3 voxels)

  explicit GainBound(const Tables& t) : tables_(&t), phases_(t.yaw_count() * kPhases) {}

  // B(s) >= I(s) for the map as it is now (if every change since the counts
  // were taken was passed to invalidate). Precondition: s.yaw is a yaw of
  // the tables and s's frustum box lies inside map.key_range() (what
  // information_gain checks first).
  template <OccupancyMap M>
  std::uint32_t upper_bound(const M& map, LatticeState s) {
    const Phase& ph = phase(s);
    const VoxelKey q{s.position.x >> kCellShift, s.position.y >> kCellShift, s.position.z >> kCellShift};
    const VoxelKey b0 = block_of(q + ph.extent.min), b1 = block_of(q + ph.extent.max);
    const std::int32_t nx = b1.x - b0.x + 1, ny = b1.y - b0.y + 1;
    // The blocks this frustum spans, looked up once each.
    local_.assign(static_cast<std::size_t>(nx) * ny * (b1.z - b0.z + 1), nullptr);
    std::uint32_t sum = 0;
    for (const CellCount& e : ph.cells) {
      const VoxelKey c = q + VoxelKey{e.dx, e.dy, e.dz};
      const VoxelKey b = block_of(c);
      const std::uint8_t*& counts = local_[(static_cast<std::size_t>(b.z - b0.z) * ny + (b.y - b0.y)) * nx + (b.x - b0.x)];
      if (!counts) counts = unknown_counts(map, b);
      constexpr std::int32_t m = (1 << kBlockShift) - 1;
      sum += std::min<std::uint32_t>(counts[cell_index(c.x & m, c.y & m, c.z & m)], e.count);
    }
    return sum;
  }

  // The map's labels may have changed inside these boxes.
  void invalidate(std::span<const KeyBox> changed) {
    for (const KeyBox& r : changed) {
      const VoxelKey lo = block_of_voxel(r.min), hi = block_of_voxel(r.max);
      const std::uint64_t n = std::uint64_t(hi.x - lo.x + 1) * std::uint64_t(hi.y - lo.y + 1) * std::uint64_t(hi.z - lo.z + 1);
      if (n > blocks_.size()) {  // a large region: walk the stored blocks instead
        const KeyBox bb{lo, hi};
        std::erase_if(blocks_, [&](const auto& kv) { return bb.contains(detail::unpack_block(kv.first)); });
      } else {
        for (std::int32_t z = lo.z; z <= hi.z; ++z)
          for (std::int32_t y = lo.y; y <= hi.y; ++y)
            for (std::int32_t x = lo.x; x <= hi.x; ++x) blocks_.erase(detail::pack_block({x, y, z}));
      }
    }
  }
  void invalidate(const KeyBox& changed) { invalidate(std::span<const KeyBox>(&changed, 1)); }
  void clear() { blocks_.clear(); }

  [[nodiscard]] std::size_t blocks() const { return blocks_.size(); }
  [[nodiscard]] std::size_t bytes() const {
    std::size_t n = detail::hashed_bytes(blocks_, sizeof(std::uint64_t) + sizeof(Counts)) + local_.capacity() * sizeof(void*) +
                    counted_.capacity();
    for (const Phase& p : phases_) n += p.cells.capacity() * sizeof(CellCount);
    return n;
  }

 private:
  static constexpr std::size_t kPhases = 64;  // position modulo 4, per axis
  static constexpr std::int32_t kBlockVoxelShift = kCellShift + kBlockShift;
  using Counts = std::array<std::uint8_t, 64>;  // unknown voxels per cell of a block, x fastest

  struct CellCount {
    std::int16_t dx, dy, dz;  // cell offset from the state's cell
    std::uint16_t count;      // V_psi voxels in that cell
  };
  struct Phase {
    bool built = false;
    std::vector<CellCount> cells;  // z, y, x order
    KeyBox extent{};               // hull of the offsets in `cells`
  };

  // A cell's index within its block's Counts (coordinates 0..3).
  static std::size_t cell_index(std::int32_t x, std::int32_t y, std::int32_t z) {
    return static_cast<std::size_t>((((z << kBlockShift) + y) << kBlockShift) + x);
  }
  static VoxelKey block_of(VoxelKey cell) { return {cell.x >> kBlockShift, cell.y >> kBlockShift, cell.z >> kBlockShift}; }
  static VoxelKey block_of_voxel(VoxelKey k) {
    return {k.x >> kBlockVoxelShift, k.y >> kBlockVoxelShift, k.z >> kBlockVoxelShift};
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
    p.cells.reserve(per_cell.size());
    for (const auto& [c, n] : per_cell)
      p.cells.push_back({static_cast<std::int16_t>(c[2]), static_cast<std::int16_t>(c[1]), static_cast<std::int16_t>(c[0]), n});
    if (!p.cells.empty()) {
      const VoxelKey first{p.cells[0].dx, p.cells[0].dy, p.cells[0].dz};
      p.extent = {first, first};
      for (const CellCount& e : p.cells) p.extent = p.extent.hull(VoxelKey{e.dx, e.dy, e.dz});
    }
    p.built = true;
    return p;
  }

  // The unknown voxels per cell of block b, counted from the map when not
  // kept. Voxels outside the map's key range count as unknown (they lie in
  // no frustum a query accepts, and more can only loosen the bound).
  template <OccupancyMap M>
  const std::uint8_t* unknown_counts(const M& map, VoxelKey b) {
    const std::uint64_t id = detail::pack_block(b);
    if (const auto it = blocks_.find(id); it != blocks_.end()) return it->second.data();
    constexpr std::int32_t n = 1 << kBlockVoxelShift;
    const VoxelKey o{b.x * n, b.y * n, b.z * n};
    const KeyBox range = map.key_range();
    KeyBox box{o, o + VoxelKey{n - 1, n - 1, n - 1}};
    box = {{std::max(box.min.x, range.min.x), std::max(box.min.y, range.min.y), std::max(box.min.z, range.min.z)},
           {std::min(box.max.x, range.max.x), std::min(box.max.y, range.max.y), std::min(box.max.z, range.max.z)}};
    Counts counts{};
    counts.fill(64);
    if (box.min.x <= box.max.x && box.min.y <= box.max.y && box.min.z <= box.max.z) {
      const std::int32_t sx = box.max.x - box.min.x + 1, sy = box.max.y - box.min.y + 1, sz = box.max.z - box.min.z + 1;
      counted_.resize(static_cast<std::size_t>(sx) * sy * sz);
      gather_cells(map, box, counted_.data());
      std::size_t i = 0;
      for (std::int32_t z = 0; z < sz; ++z)
        for (std::int32_t y = 0; y < sy; ++y)
          for (std::int32_t x = 0; x < sx; ++x, ++i)
            if (static_cast<Label>(counted_[i] & 3u) != Label::kUnknown) {
              const VoxelKey v{box.min.x - o.x + x, box.min.y - o.y + y, box.min.z - o.z + z};
              --counts[cell_index(v.x >> kCellShift, v.y >> kCellShift, v.z >> kCellShift)];
            }
    }
    return blocks_.emplace(id, counts).first->second.data();
  }

  const Tables* tables_;
  std::vector<Phase> phases_;  // yaw * kPhases + phase, built when first used
  std::unordered_map<std::uint64_t, Counts> blocks_;
  std::vector<const std::uint8_t*> local_;  // upper_bound's blocks, scratch
  std::vector<std::uint8_t> counted_;       // a gathered block, scratch
};

}  // namespace excov
