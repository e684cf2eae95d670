#include "excov/runtime/voxel_map.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <utility>

namespace excov {

static_assert(VoxelMap::kBlockEdge == 16, "a block is 64 cells of 4^3: one bit each in freed_cells and left_free_cells");

VoxelMap::VoxelMap(std::uint32_t voxel_size_um) : VoxelMap(voxel_size_um, LogOddsLimits{}) {}
VoxelMap::VoxelMap(std::uint32_t voxel_size_um, LogOddsLimits limits) : voxel_um_(voxel_size_um), limits_(limits) {}

std::uint64_t VoxelMap::block_id(std::int32_t bx, std::int32_t by, std::int32_t bz) {
  // Block coordinates fit 17 bits signed (keys are < 2^20); 21 bits each.
  constexpr std::uint64_t m = (1u << 21) - 1;
  return (static_cast<std::uint64_t>(bx) & m) | ((static_cast<std::uint64_t>(by) & m) << 21) |
         ((static_cast<std::uint64_t>(bz) & m) << 42);
}

int VoxelMap::local(VoxelKey k) {
  const int m = kBlockEdge - 1;
  return ((k.z & m) << (2 * kBlockBits)) | ((k.y & m) << kBlockBits) | (k.x & m);
}

const VoxelMap::Block* VoxelMap::find(VoxelKey k) const {
  return find_block(block_id(k.x >> kBlockBits, k.y >> kBlockBits, k.z >> kBlockBits));
}

const VoxelMap::Block* VoxelMap::find_block(std::uint64_t id) const {
  const auto it = blocks_.find(id);
  return it == blocks_.end() ? nullptr : it->second.get();
}

VoxelMap::Block* VoxelMap::get_or_add(VoxelKey k) {
  auto& p = blocks_[block_id(k.x >> kBlockBits, k.y >> kBlockBits, k.z >> kBlockBits)];
  if (!p) {
    p = std::make_unique<Block>();
    std::memset(p.get(), 0, sizeof(Block));
  }
  return p.get();
}

Label VoxelMap::label(VoxelKey k) const {
  if (!kKeyRange.contains(k)) return Label::kUnknown;
  const Block* b = find(k);
  return b ? static_cast<Label>(b->state[local(k)] & 3u) : Label::kUnknown;
}

std::uint8_t VoxelMap::observed_faces(VoxelKey k) const {
  if (!kKeyRange.contains(k)) return 0;
  const Block* b = find(k);
  return b ? static_cast<std::uint8_t>(b->state[local(k)] >> 2) : 0;
}

std::int16_t VoxelMap::log_odds(VoxelKey k) const {
  if (!kKeyRange.contains(k)) return 0;
  const Block* b = find(k);
  return b ? b->log_odds[local(k)] : 0;
}

void VoxelMap::set_label(VoxelKey k, Label l) {
  if (!kKeyRange.contains(k)) return;
  Block* b = get_or_add(k);
  std::uint8_t& s = b->state[local(k)];
  if ((s & 3u) != static_cast<unsigned>(l)) note_label_change(b, k, s & 3u, static_cast<unsigned>(l));
  s = static_cast<std::uint8_t>((s & ~3u) | static_cast<unsigned>(l));
  b->log_odds[local(k)] = l == Label::kOccupied ? limits_.max : l == Label::kFree ? limits_.min : 0;
}

void VoxelMap::integrate(VoxelKey k, std::int16_t delta) {
  if (!kKeyRange.contains(k)) return;
  Block* b = get_or_add(k);
  const int i = local(k);
  const int v = std::clamp<int>(b->log_odds[i] + delta, limits_.min, limits_.max);
  b->log_odds[i] = static_cast<std::int16_t>(v);
  const Label l = v > 0 ? Label::kOccupied : Label::kFree;
  if ((b->state[i] & 3u) != static_cast<unsigned>(l)) note_label_change(b, k, b->state[i] & 3u, static_cast<unsigned>(l));
  b->state[i] = static_cast<std::uint8_t>((b->state[i] & ~3u) | static_cast<unsigned>(l));
}

void VoxelMap::note_label_change(Block* b, VoxelKey k, unsigned from, unsigned to) {
  const int m = kBlockEdge - 1;
  const int cell = (((k.z & m) >> 2) * 4 + ((k.y & m) >> 2)) * 4 + ((k.x & m) >> 2);
  if (from == static_cast<unsigned>(Label::kFree)) b->left_free_cells |= std::uint64_t{1} << cell;
  if (from == static_cast<unsigned>(Label::kOccupied) || to == static_cast<unsigned>(Label::kUnknown)) {
    b->label_changed |= kOpened;
    b->opened[cell] |= std::uint64_t{1} << (((k.z & 3) * 4 + (k.y & 3)) * 4 + (k.x & 3));
  }
  if (to == static_cast<unsigned>(Label::kFree)) b->freed_cells |= std::uint64_t{1} << cell;
  if (b->label_changed & kListed) return;
  b->label_changed |= kListed;
  label_changes_.push_back(k);
}

namespace {
// The 4^3 cells of a mask (bit (z * 4 + y) * 4 + x) of the block at `lo`:
// per row of four cells along x (4 bits), each run of set cells as one box.
void append_cell_runs(VoxelKey lo, std::uint64_t cells, std::vector<KeyBox>& out) {
  for (int r = 0; cells && r < 16; ++r)
    for (unsigned row = static_cast<unsigned>(cells >> (4 * r)) & 15u; row;) {
      const int cx = std::countr_zero(row), n = std::countr_one(row >> cx);
      const VoxelKey c0 = lo + VoxelKey{4 * cx, 4 * (r & 3), 4 * (r >> 2)};
      out.push_back({c0, c0 + VoxelKey{4 * n - 1, 3, 3}});
      row &= ~(((1u << n) - 1u) << cx);
    }
}
}  // namespace

LabelChanges VoxelMap::take_label_changes() {
  LabelChanges out;
  out.changed.reserve(label_changes_.size());
  for (const VoxelKey k : label_changes_) {
    Block* b = get_or_add(k);
    const VoxelKey lo{k.x & ~(kBlockEdge - 1), k.y & ~(kBlockEdge - 1), k.z & ~(kBlockEdge - 1)};
    const KeyBox box{lo, lo + VoxelKey{kBlockEdge - 1, kBlockEdge - 1, kBlockEdge - 1}};
    out.changed.push_back(box);
    append_cell_runs(lo, b->left_free_cells, out.left_free);
    append_cell_runs(lo, b->freed_cells, out.freed);
    if (b->label_changed & kOpened)
      for (int c = 0; c < kBlockVoxels / 64; ++c)
        for (std::uint64_t v = std::exchange(b->opened[c], 0); v; v &= v - 1) {
          const int i = std::countr_zero(v);
          out.opened.push_back(lo + VoxelKey{4 * (c & 3) + (i & 3), 4 * ((c >> 2) & 3) + ((i >> 2) & 3), 4 * (c >> 4) + (i >> 4)});
        }
    b->label_changed = 0;
    b->freed_cells = 0;
    b->left_free_cells = 0;
  }
  label_changes_.clear();
  std::sort(out.opened.begin(), out.opened.end());  // key order; each voxel is in one block, once
  return out;
}

void VoxelMap::mark_faces_observed(VoxelKey k, std::uint8_t faces) {
  if (!kKeyRange.contains(k) || faces == 0) return;
  Block* b = get_or_add(k);
  b->state[local(k)] |= static_cast<std::uint8_t>((faces & kAllFaces) << 2);
}

void VoxelMap::clear_observed_faces() {
  for (auto& [id, b] : blocks_)
    for (auto& s : b->state) s &= 3u;
}

namespace {
// Copies 1 <= n <= 16 bytes with two overlapping constant-size moves, which
// the compiler inlines, instead of a libc call for each partial block row at
// a box's x edges.
inline void copy_short(std::uint8_t* d, const std::uint8_t* s, std::size_t n) {
  if (n >= 8) {
    std::memcpy(d, s, 8);
    std::memcpy(d + n - 8, s + n - 8, 8);
  } else if (n >= 4) {
    std::memcpy(d, s, 4);
    std::memcpy(d + n - 4, s + n - 4, 4);
  } else {
    d[0] = s[0];
    d[n / 2] = s[n / 2];
    d[n - 1] = s[n - 1];
  }
}
}  // namespace

void VoxelMap::gather(const KeyBox& box, std::uint8_t* out) const { gather_within(box, out, nullptr); }
void VoxelMap::gather(const KeyBox& box, std::uint8_t* out, const KeyBox& volume) const { gather_within(box, out, &volume); }

void VoxelMap::gather_within(const KeyBox& box, std::uint8_t* out, const KeyBox* volume) const {
  const std::int64_t sx = box.max.x - box.min.x + 1, sy = box.max.y - box.min.y + 1;
  // Unknown, nothing observed: what a block nobody has written holds; and
  // the same outside the volume, where unknown reads free.
  static constexpr std::uint8_t kUnwritten[kBlockVoxels] = {};
  static constexpr auto kUnwrittenFree = [] {
    std::array<std::uint8_t, kBlockVoxels> a{};
    a.fill(pack_cell(Label::kFree, 0));
    return a;
  }();
  const int m = kBlockEdge - 1;
  // Every block the box meets writes its part (so no byte is left
  // unwritten, and nothing needs clearing first).
  for (std::int32_t bz = box.min.z >> kBlockBits; bz <= box.max.z >> kBlockBits; ++bz)
    for (std::int32_t by = box.min.y >> kBlockBits; by <= box.max.y >> kBlockBits; ++by)
      for (std::int32_t bx = box.min.x >> kBlockBits; bx <= box.max.x >> kBlockBits; ++bx) {
        const auto it = blocks_.find(block_id(bx, by, bz));
        // The part of this block inside the box.
        const std::int32_t x0 = std::max(box.min.x, bx << kBlockBits), x1 = std::min(box.max.x, (bx << kBlockBits) + m);
        const std::int32_t y0 = std::max(box.min.y, by << kBlockBits), y1 = std::min(box.max.y, (by << kBlockBits) + m);
        const std::int32_t z0 = std::max(box.min.z, bz << kBlockBits), z1 = std::min(box.max.z, (bz << kBlockBits) + m);
        const KeyBox part{{x0, y0, z0}, {x1, y1, z1}};
        const bool inside = !volume || (volume->contains(part.min) && volume->contains(part.max));
        const bool outside = volume && !inside && !volume->meets(part);
        const bool unwritten = it == blocks_.end();
        const std::uint8_t* state = !unwritten ? it->second->state : outside ? kUnwrittenFree.data() : kUnwritten;
        const auto copy_rows = [&](auto copy) {
          for (std::int32_t z = z0; z <= z1; ++z)
            for (std::int32_t y = y0; y <= y1; ++y)
              copy(out + ((z - box.min.z) * sy + (y - box.min.y)) * sx + (x0 - box.min.x),
                   &state[((z & m) << (2 * kBlockBits)) | ((y & m) << kBlockBits) | (x0 & m)]);
        };
        // A whole block row is a copy of constant size, which the compiler
        // inlines (a call per 16 bytes was most of a gather's time).
        const auto run = static_cast<std::size_t>(x1 - x0 + 1);
        if (run == kBlockEdge)
          copy_rows([](std::uint8_t* d, const std::uint8_t* s) { std::memcpy(d, s, kBlockEdge); });
        else
          copy_rows([run](std::uint8_t* d, const std::uint8_t* s) { copy_short(d, s, run); });
        // What is left of GainView's rule: written blocks, and unwritten ones
        // that straddle the volume's boundary.
        if (!inside && !(outside && unwritten)) free_unknown_outside(part, *volume, out, box.min, sx, sy);
      }
}

}  // namespace excov
