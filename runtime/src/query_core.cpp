// Integer-only by construction: this file is compiled with
// -mgeneral-regs-only on x86-64 (no SSE/x87 registers at all), and a test
// disassembles it to make sure.
#include "excov/runtime/detail/query_core.hpp"

#include <cstring>

namespace excov::detail {

namespace {
constexpr std::uint8_t kLabelMask = 3, kOccupied = 2, kUnknown = 0;

inline bool occupied(std::uint8_t c) { return (c & kLabelMask) == kOccupied; }

// Inline SWAR popcount: baseline x86-64 has no POPCNT, and the libgcc
// fallback is a call per word.
inline unsigned popcount64(std::uint64_t x) {
  x = x - ((x >> 1) & 0x5555555555555555ull);
  x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
  x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0Full;
  return static_cast<unsigned>((x * 0x0101010101010101ull) >> 56);
}
}  // namespace

namespace {
// Zero bytes of state[0, n), eight at a time (SWAR: no SIMD registers in
// this file): a byte of t has its high bit clear exactly when the byte of x is zero.
std::uint32_t count_zero_bytes(const std::uint8_t* state, std::uint32_t n) {
  std::uint32_t zeros = 0, v = 0;
  constexpr std::uint64_t k7f = 0x7F7F7F7F7F7F7F7Full, k80 = 0x8080808080808080ull;
  for (; v + 8 <= n; v += 8) {
    std::uint64_t x;
    std::memcpy(&x, state + v, 8);
    const std::uint64_t t = ((x & k7f) + k7f) | x;
    zeros += popcount64(~t & k80);
  }
  for (; v < n; ++v) zeros += state[v] == 0;
  return zeros;
}

// Bytes of state[0, n) labelled occupied (bits 1-2 = 2: bit 2 set, bit 1
// clear), occluders included, eight at a time.
std::uint32_t count_occupied(const std::uint8_t* state, std::uint32_t n) {
  std::uint32_t count = 0, v = 0;
  constexpr std::uint64_t k01 = 0x0101010101010101ull;
  for (; v + 8 <= n; v += 8) {
    std::uint64_t x;
    std::memcpy(&x, state + v, 8);
    count += popcount64((x >> 2) & ~(x >> 1) & k01);
  }
  for (; v < n; ++v) count += occupied(state[v] >> 1);
  return count;
}
}  // namespace

std::uint32_t information_gain_core(const YawFrame& yaw, const std::uint8_t* cells, std::uint8_t* state, std::uint32_t floor,
                                    OcclusionPass pass) {
  const auto& f = *yaw.frustum;
  const std::uint32_t n = static_cast<std::uint32_t>(f.voxels.records.size());
  const std::uint32_t* idx = yaw.dense_index.data();
  const format::VoxelRecord* vox = f.voxels.records.data();
  const std::uint32_t* occ = f.occlusion.records.data();
  const std::uint32_t* hider_end = yaw.hiders_end.data();
  const std::uint32_t* hiders = yaw.hiders.data();
  // state[v]: bit 0 occluded, bits 1-2 label, bit 3 an occluder (never
  // counted); a voxel counts exactly when its state is 0 (unknown, label 0).
  // Only occupied voxels occlude (the map is mostly free and unknown), and
  // the 20-byte voxel records are read for occupied voxels only.
  std::memcpy(state, yaw.initial_state.data(), n);
  // The labels: a voxel counts exactly when its state is then 0.
  for (std::uint32_t v = 0; v < n; ++v) state[v] = static_cast<std::uint8_t>(state[v] | ((cells[idx[v]] & kLabelMask) << 1));
  std::uint32_t gain = count_zero_bytes(state, n);
  if (gain <= floor || gain == 0) return gain;
  // The lists either pass would read, estimated by the voxels that read
  // them (a list has pairs / voxels entries on average either way): the
  // counted unknown voxels backward, the occupied ones forward.
  const bool backward = pass == OcclusionPass::kBackward || (pass == OcclusionPass::kCheaper && gain < count_occupied(state, n));
  if (backward) {
    // Each counted unknown u, farthest first (the likeliest hidden), is
    // uncounted when a hider is occupied; hiders nearest u first (the
    // surface just in front of it, for the inside of a wall). The count only
    // falls, so once it is at most `floor` it bounds the answer.
    for (std::uint32_t u = n; u-- > 0 && gain > floor;) {
      if (state[u] != 0) continue;
      const std::uint32_t begin = yaw.hiders_begin(u);
      for (std::uint32_t k = hider_end[u]; k-- > begin;)
        if (occupied(state[hiders[k]] >> 1)) {
          --gain;
          break;
        }
    }
    return gain;
  }
  // Forward: each occupied voxel, nearest first, marks O(v), uncounting
  // what it hides.
  for (std::uint32_t v = 0; v < n && gain > floor; ++v) {
    if (!occupied(state[v] >> 1)) continue;
    const std::uint32_t end = vox[v].occluded_end;
    for (std::uint32_t k = f.occluded_begin(v); k < end; ++k) {
      std::uint8_t& h = state[occ[k]];
      gain -= h == 0;
      h |= 1u;
    }
  }
  return gain;
}

std::uint32_t coverage_core(const YawFrame& yaw, const format::TableMetadata& m, const std::uint8_t* cells,
                            const CoverageBuffers& b, std::uint32_t* seen_count) {
  const auto& f = *yaw.frustum;
  const unsigned width = m.image_width, height = m.image_height;
  const unsigned wpr = (width + 63) / 64;
  std::memset(b.rows, 0, sizeof(std::uint64_t) * wpr * height);
  std::memset(b.row_filled, 0, sizeof(std::uint16_t) * height);
  unsigned full_rows = 0;
  const std::uint64_t last_full = (width & 63u) ? (~std::uint64_t{0} >> (64u - (width & 63u))) : ~std::uint64_t{0};

  // Stored face direction -> world direction, and the dense-box step to the
  // neighbour across each world face.
  std::uint8_t world[6];
  for (unsigned d = 0; d < 6; ++d)
    world[d] = static_cast<std::uint8_t>(format::rotate_quarter(static_cast<format::FaceDir>(d), yaw.quarter_turns));
  const std::int64_t sx = 1, sy = yaw.size_x, sz = std::int64_t{yaw.size_x} * yaw.size_y;
  const std::int64_t step[6] = {-sx, sx, -sy, sy, -sz, sz};

  const std::uint32_t* idx = yaw.dense_index.data();
  const format::VoxelRecord* vox = f.voxels.records.data();
  const format::FaceRecord* faces = f.faces.records.data();
  const format::SpanRecord* spans = f.spans.records.data();
  const std::uint32_t n = f.record->coverage_voxel_count;
  std::uint32_t gain = 0, seen = 0;
  for (std::uint32_t v = 0; v < n && full_rows < height; ++v) {
    const std::uint8_t c = cells[idx[v]];
    if (!occupied(c)) continue;  // records are read for occupied voxels only
    const std::uint32_t face_begin = v == 0 ? 0 : vox[v - 1].face_end, face_end = vox[v].face_end;
    const unsigned observed = c >> 2;
    for (std::uint32_t fi = face_begin; fi < face_end; ++fi) {
      const format::FaceRecord& face = faces[fi];
      const unsigned wd = world[face.dir];
      if (occupied(cells[static_cast<std::int64_t>(idx[v]) + step[wd]])) continue;  // interior face
      bool visible = false;
      for (std::uint32_t s = fi == 0 ? 0 : faces[fi - 1].span_end; s < face.span_end; ++s) {
        const format::SpanRecord& sp = spans[s];
        std::uint16_t& full_words = b.row_filled[sp.row];
        if (full_words == wpr) continue;  // nothing left to see in this row
        std::uint64_t* row = b.rows + std::size_t{sp.row} * wpr;
        const unsigned w0 = sp.x_begin >> 6, w1 = (sp.x_end - 1u) >> 6;
        for (unsigned w = w0; w <= w1; ++w) {
          const unsigned lo = w == w0 ? (sp.x_begin & 63u) : 0u;
          const unsigned hi = w == w1 ? ((sp.x_end - 1u) & 63u) : 63u;
          const std::uint64_t mask = (~std::uint64_t{0} >> (63u - hi)) & (~std::uint64_t{0} << lo);
          const std::uint64_t fresh = mask & ~row[w];
          if (!fresh) continue;
          visible = true;
          row[w] |= fresh;
          // Count words as they fill up; a row is done when all are full.
          if (row[w] == (w + 1 == wpr ? last_full : ~std::uint64_t{0})) {
            ++full_words;
            full_rows += full_words == wpr;
          }
        }
      }
      if (visible && (face.flags & format::kFaceGood) && !(observed & (1u << wd))) {
        ++gain;
        if (b.seen) b.seen[seen++] = (v << 3) | wd;
      }
    }
  }
  *seen_count = seen;
  return gain;
}

}  // namespace excov::detail
