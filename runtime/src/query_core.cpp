// Integer-only by construction: this file is compiled with
// -mgeneral-regs-only on x86-64 (no SSE/x87 registers at all), and a test
// disassembles it to make sure.
#include "excov/runtime/detail/query_core.hpp"

#include <bit>
#include <cstring>

namespace excov::detail {

namespace {
constexpr std::uint8_t kLabelMask = 3, kOccupied = 2, kUnknown = 0;

inline bool occupied(std::uint8_t c) { return (c & kLabelMask) == kOccupied; }
constexpr std::uint64_t k01 = 0x0101010101010101ull, k7f = 0x7F7F7F7F7F7F7F7Full, k80 = 0x8080808080808080ull;

// Eight bytes as one word, byte i of memory at bits 8i (whatever the host's order).
inline unsigned byte_shift(unsigned i) { return std::endian::native == std::endian::little ? 8 * i : 8 * (7 - i); }
// Bit 8i set where byte i of x is zero (SWAR: no SIMD registers in this
// file): a byte of t has its high bit clear exactly when the byte of x is 0.
inline std::uint64_t zero_bytes(std::uint64_t x) { return (~(((x & k7f) + k7f) | x) & k80) >> 7; }
// Bit 8i set where byte i is a state labelled occupied (bits 1-2 = 2: bit 2
// set, bit 1 clear), occluders included.
inline std::uint64_t occupied_bytes(std::uint64_t x) { return (x >> 2) & ~(x >> 1) & k01; }
// The byte index of the lowest (highest) set bit of such a mask, in memory order.
inline unsigned first_byte(std::uint64_t m) {
  return std::endian::native == std::endian::little ? static_cast<unsigned>(std::countr_zero(m)) / 8
                                                    : 7 - static_cast<unsigned>(std::countl_zero(m)) / 8;
}
inline unsigned last_byte(std::uint64_t m) {
  return std::endian::native == std::endian::little ? 7 - static_cast<unsigned>(std::countl_zero(m)) / 8
                                                    : static_cast<unsigned>(std::countr_zero(m)) / 8;
}
inline std::uint64_t byte_bit(unsigned i) { return std::uint64_t{1} << byte_shift(i); }

// Sums of 0/1 bytes, eight lanes in a word, without a popcount per word
// (baseline x86-64 has no POPCNT, and the libgcc fallback is a call).
class LaneSum {
 public:
  void add(std::uint64_t ones) {
    acc_ += ones;
    if (++words_ == 255) flush();  // a lane holds at most 255
  }
  std::uint32_t total() {
    flush();
    return total_;
  }

 private:
  void flush() {
    const std::uint64_t pairs = (acc_ & 0x00FF00FF00FF00FFull) + (acc_ >> 8 & 0x00FF00FF00FF00FFull);
    total_ += static_cast<std::uint32_t>((pairs * 0x0001000100010001ull) >> 48);
    acc_ = 0;
    words_ = 0;
  }
  std::uint64_t acc_ = 0;
  unsigned words_ = 0;
  std::uint32_t total_ = 0;
};
// A hint that the line holding *p is read soon: the table's lists a walk
// reads are scattered over megabytes, one cache miss each, and inside the
// loops their loads wait behind data-dependent branches; fetched ahead a
// batch at a time, the misses overlap.
inline void prefetch(const void* p) {
#if defined(__GNUC__)
  __builtin_prefetch(p);
#else
  (void)p;
#endif
}
// Voxels walked a batch at a time: their lists prefetched, then read.
constexpr unsigned kBatch = 16;
// The next batch of voxels a pass walks: the set bytes of mask(word) of the
// state words, ascending from word w (or with kDown descending from word
// w - 1, the last byte of each first). Returns how many it put in `batch`;
// `w` and `bits` (the rest of the word begun) carry over to the next call.
template <bool kDown, class Mask>
unsigned next_batch(const std::uint8_t* state, std::uint32_t words, std::uint32_t& w, std::uint64_t& bits, Mask mask,
                    std::uint32_t* batch) {
  unsigned m = 0;
  while (m < kBatch) {
    if (!bits) {
      if (kDown ? w == 0 : w == words) break;
      std::uint64_t x;
      std::memcpy(&x, state + 8 * (kDown ? --w : w++), 8);
      bits = mask(x);
      continue;
    }
    const unsigned i = kDown ? last_byte(bits) : first_byte(bits);
    bits &= ~byte_bit(i);
    batch[m++] = 8 * (kDown ? w : w - 1) + i;
  }
  return m;
}

// Whether a voxel of hiders[begin, end) is occupied, nearest the hidden
// voxel (last) first.
template <class Index>
bool any_occupied(const std::uint8_t* state, const Index* hiders, std::uint32_t begin, std::uint32_t end) {
  for (std::uint32_t k = end; k-- > begin;)
    if (occupied(state[hiders[k]] >> 1)) return true;
  return false;
}
}  // namespace

std::uint32_t information_gain_core(const YawFrame& yaw, const std::uint8_t* cells, std::uint8_t* state, std::uint32_t floor,
                                    OcclusionPass pass) {
  const auto& f = *yaw.frustum;
  const std::uint32_t n = static_cast<std::uint32_t>(f.voxels.records.size());
  const std::uint32_t* idx = yaw.dense_index.data();
  const std::uint8_t* init = yaw.initial_state.data();
  const format::VoxelRecord* vox = f.voxels.records.data();
  const std::uint32_t* occ = f.occlusion.records.data();
  const std::uint32_t* hider_end = yaw.hiders_end.data();
  // state[v]: bit 0 occluded, bits 1-2 label, bit 3 an occluder (never
  // counted); a voxel counts exactly when its state is 0 (unknown, label 0).
  // Only occupied voxels occlude (the map is mostly free and unknown), and
  // the 20-byte voxel records are read for occupied voxels only.
  // One pass, eight voxels a word: the initial states with the labels over
  // them, and the counted unknown and the occupied voxels among them.
  const std::uint32_t words = n / 8;
  LaneSum unknown, occupied_count;
  for (std::uint32_t w = 0; w < words; ++w) {
    const std::uint32_t v = 8 * w;
    std::uint64_t x;
    std::memcpy(&x, init + v, 8);
    for (unsigned i = 0; i < 8; ++i) x |= std::uint64_t(cells[idx[v + i]] & kLabelMask) << (byte_shift(i) + 1);
    std::memcpy(state + v, &x, 8);
    unknown.add(zero_bytes(x));
    occupied_count.add(occupied_bytes(x));
  }
  std::uint32_t gain = unknown.total(), occupied_voxels = occupied_count.total();
  for (std::uint32_t v = 8 * words; v < n; ++v) {
    state[v] = static_cast<std::uint8_t>(init[v] | ((cells[idx[v]] & kLabelMask) << 1));
    gain += state[v] == 0;
    occupied_voxels += occupied(state[v] >> 1);
  }
  if (gain <= floor || gain == 0) return gain;
  // The lists either pass would read, estimated by the voxels that read
  // them (a list has pairs / voxels entries on average either way): the
  // counted unknown voxels backward, the occupied ones forward.
  const bool backward = pass == OcclusionPass::kBackward || (pass == OcclusionPass::kCheaper && gain < occupied_voxels);
  if (backward) {
    // Each counted unknown u, farthest first (the likeliest hidden), is
    // uncounted when a hider is occupied; hiders nearest u first (the
    // surface just in front of it, for the inside of a wall). The count only
    // falls, so once it is at most `floor` it bounds the answer.
    const auto hidden = [&](std::uint32_t u) {
      const std::uint32_t begin = yaw.hiders_begin(u), end = hider_end[u];
      return yaw.hiders16.empty() ? any_occupied(state, yaw.hiders.data(), begin, end)
                                  : any_occupied(state, yaw.hiders16.data(), begin, end);
    };
    // The list's end, read first (nearest hiders); for an empty list, a
    // line of its neighbour's (harmless).
    const auto fetch = [&](std::uint32_t u) {
      const std::uint32_t end = hider_end[u];
      if (end == 0) return;
      if (yaw.hiders16.empty()) prefetch(yaw.hiders.data() + end - 1);
      else prefetch(yaw.hiders16.data() + end - 1);
    };
    for (std::uint32_t u = n; u-- > 8 * words && gain > floor;)
      if (state[u] == 0) gain -= hidden(u);
    // The rest a word at a time (most voxels are known, most words hold no
    // unknown one), a batch of unknown voxels at a time: backward reads no
    // state it changes, so the next ones can be found and fetched ahead.
    std::uint32_t batch[kBatch];
    std::uint32_t w = words;
    std::uint64_t z = 0;
    while (gain > floor) {
      const unsigned m = next_batch<true>(state, words, w, z, zero_bytes, batch);
      if (m == 0) break;
      for (unsigned k = 0; k < m; ++k) fetch(batch[k]);
      for (unsigned k = 0; k < m && gain > floor; ++k) gain -= hidden(batch[k]);
    }
    return gain;
  }
  // Forward: each occupied voxel, nearest first, marks O(v), uncounting
  // what it hides. Its own state never changes (only unknown ones are
  // marked), so the occupied voxels of a word can be taken at once.
  const auto mark = [&](std::uint32_t v) {
    const std::uint32_t end = vox[v].occluded_end;
    for (std::uint32_t k = f.occluded_begin(v); k < end; ++k) {
      std::uint8_t& h = state[occ[k]];
      gain -= h == 0;
      h |= 1u;
    }
  };
  // A batch of occupied voxels at a time, their lists fetched first.
  std::uint32_t batch[kBatch];
  std::uint32_t w = 0;
  std::uint64_t o = 0;
  while (gain > floor) {
    const unsigned m = next_batch<false>(state, words, w, o, occupied_bytes, batch);
    if (m == 0) break;
    for (unsigned k = 0; k < m; ++k) prefetch(occ + f.occluded_begin(batch[k]));
    for (unsigned k = 0; k < m && gain > floor; ++k) mark(batch[k]);
  }
  for (std::uint32_t v = 8 * words; v < n && gain > floor; ++v)
    if (occupied(state[v] >> 1)) mark(v);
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
  const auto face_begin_of = [&](std::uint32_t v) { return v == 0 ? 0 : vox[v - 1].face_end; };
  // Voxel v, occupied: its faces that are not interior, drawn into the rows.
  const auto draw = [&](std::uint32_t v) {
    const std::uint8_t c = cells[idx[v]];
    const std::uint32_t face_begin = face_begin_of(v), face_end = vox[v].face_end;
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
  };
  // The records are read for occupied voxels only, a batch at a time: the
  // face records fetched (the line holding the span begin of the first),
  // then the first spans.
  std::uint32_t batch[kBatch];
  for (std::uint32_t next = 0; full_rows < height;) {
    unsigned m = 0;
    for (; next < n && m < kBatch; ++next)
      if (occupied(cells[idx[next]])) batch[m++] = next;
    if (m == 0) break;
    for (unsigned k = 0; k < m; ++k) {
      const std::uint32_t fb = face_begin_of(batch[k]);
      prefetch(&faces[fb == 0 ? 0 : fb - 1]);
    }
    for (unsigned k = 0; k < m; ++k) {
      const std::uint32_t fb = face_begin_of(batch[k]);
      prefetch(&spans[fb == 0 ? 0 : faces[fb - 1].span_end]);
    }
    for (unsigned k = 0; k < m && full_rows < height; ++k) draw(batch[k]);
  }
  *seen_count = seen;
  return gain;
}

}  // namespace excov::detail
