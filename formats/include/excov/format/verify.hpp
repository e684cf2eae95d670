// The verifier: every offset, size, count, alignment, ordering, index range and
// checksum of a table file is checked here, before any typed access. Only a
// file that passes `verify()` may be read through a TableView; TableView::open
// does both, so there is no way to get typed records of an unchecked buffer.
//
// Errors name the section, the byte offset of the offending field, and the
// expected and actual values, e.g.
//   section frustum_voxels[2] @ byte 1234567: voxel 17 distance_um: expected >= 81233, got 80001
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "excov/format/crc32c.hpp"
#include "excov/format/records.hpp"

namespace excov::format {

struct VerifyOptions {
  bool checksums = true;  // off: structure only, for a fast start-up on trusted storage
};

struct VerifyError {
  std::string section;  // e.g. "header", "frustum_faces[3]"
  std::uint64_t offset; // byte offset in the file of the offending field
  std::string message;  // what was expected and what was found

  [[nodiscard]] std::string to_string() const {
    return "section " + section + " @ byte " + std::to_string(offset) + ": " + message;
  }
};

inline const char* section_name(std::uint32_t type) {
  switch (static_cast<SectionType>(type)) {
    case SectionType::kMetadata: return "metadata";
    case SectionType::kProvenance: return "provenance";
    case SectionType::kYaws: return "yaws";
    case SectionType::kPrimitives: return "primitives";
    case SectionType::kSwathVoxels: return "swath_voxels";
    case SectionType::kFrustums: return "frustums";
    case SectionType::kFrustumVoxels: return "frustum_voxels";
    case SectionType::kFrustumOcclusion: return "frustum_occlusion";
    case SectionType::kFrustumFaces: return "frustum_faces";
    case SectionType::kFrustumSpans: return "frustum_spans";
  }
  return "unknown";
}

inline bool is_per_frustum(std::uint32_t type) { return type >= 16 && type <= 19; }

// Record size of a known section type, 0 for unknown types (skipped).
inline std::uint32_t known_element_size(std::uint32_t type) {
  switch (static_cast<SectionType>(type)) {
    case SectionType::kMetadata: return sizeof(TableMetadata);
    case SectionType::kProvenance: return 1;
    case SectionType::kYaws: return sizeof(YawRecord);
    case SectionType::kPrimitives: return sizeof(PrimitiveRecord);
    case SectionType::kSwathVoxels: return sizeof(VoxelOffset);
    case SectionType::kFrustums: return sizeof(FrustumRecord);
    case SectionType::kFrustumVoxels: return sizeof(VoxelRecord);
    case SectionType::kFrustumOcclusion: return sizeof(OccludedIndex);
    case SectionType::kFrustumFaces: return sizeof(FaceRecord);
    case SectionType::kFrustumSpans: return sizeof(SpanRecord);
  }
  return 0;
}

// A typed window on one verified section.
template <class T>
struct SectionView {
  std::span<const T> records;
  std::uint64_t file_offset = 0;  // where records[0] starts in the file
};

class TableView;

namespace detail {
class Verifier;

template <class T>
inline T load(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// a * b without overflow, or nullopt.
inline std::optional<std::uint64_t> mul(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > UINT64_MAX / a) return std::nullopt;
  return a * b;
}

}  // namespace detail

// Everything a verified file offers. Cheap to copy: pointers into the buffer.
class TableView {
 public:
  struct Frustum {
    const FrustumRecord* record = nullptr;
    SectionView<VoxelRecord> voxels;
    SectionView<OccludedIndex> occlusion;
    SectionView<FaceRecord> faces;
    SectionView<SpanRecord> spans;

    [[nodiscard]] std::uint32_t occluded_begin(std::size_t v) const {
      return v == 0 ? 0 : voxels.records[v - 1].occluded_end;
    }
    [[nodiscard]] bool is_occluder(std::size_t v) const { return (voxels.records[v].flags & kVoxelOccluder) != 0; }
    // |V_psi|: the voxels I(s) can count.
    [[nodiscard]] std::uint32_t counted_voxel_count() const { return record->voxel_count - record->occluder_count; }
    // O(v): the V_psi voxels v hides when occupied.
    [[nodiscard]] std::span<const OccludedIndex> occluded_by(std::size_t v) const {
      const std::uint32_t b = occluded_begin(v);
      return occlusion.records.subspan(b, voxels.records[v].occluded_end - b);
    }
    [[nodiscard]] std::uint32_t face_begin(std::size_t v) const {
      return v == 0 ? 0 : voxels.records[v - 1].face_end;
    }
    [[nodiscard]] std::span<const FaceRecord> faces_of(std::size_t v) const {
      const std::uint32_t b = face_begin(v);
      return faces.records.subspan(b, voxels.records[v].face_end - b);
    }
    [[nodiscard]] std::span<const SpanRecord> spans_of_face(std::size_t face_index) const {
      const std::uint32_t b = face_index == 0 ? 0 : faces.records[face_index - 1].span_end;
      return spans.records.subspan(b, faces.records[face_index].span_end - b);
    }
  };

  // Verifies `bytes` and returns a view on it, or the first error found.
  // The buffer must outlive the view and stay 8-byte aligned (mmap and
  // std::vector<std::uint64_t> storage both are).
  static std::optional<VerifyError> open(std::span<const std::byte> bytes, TableView& out,
                                         const VerifyOptions& options = {});

  [[nodiscard]] const FileHeader& header() const { return *header_; }
  [[nodiscard]] const TableMetadata& metadata() const { return *metadata_; }
  [[nodiscard]] std::span<const SectionEntry> sections() const { return sections_; }
  [[nodiscard]] std::string_view provenance() const { return provenance_; }
  [[nodiscard]] std::span<const YawRecord> yaws() const { return yaws_; }
  [[nodiscard]] std::span<const PrimitiveRecord> primitives() const { return primitives_; }
  [[nodiscard]] std::span<const VoxelOffset> swath_voxels() const { return swath_; }
  [[nodiscard]] const std::vector<Frustum>& frustums() const { return frustums_; }

  [[nodiscard]] std::uint32_t primitive_begin(std::size_t yaw) const {
    return yaw == 0 ? 0 : yaws_[yaw - 1].primitive_end;
  }
  [[nodiscard]] std::span<const PrimitiveRecord> primitives_of_yaw(std::size_t yaw) const {
    const std::uint32_t b = primitive_begin(yaw);
    return primitives_.subspan(b, yaws_[yaw].primitive_end - b);
  }
  [[nodiscard]] std::span<const VoxelOffset> swath_of(std::size_t primitive) const {
    const std::uint32_t b = primitive == 0 ? 0 : primitives_[primitive - 1].swath_end;
    return swath_.subspan(b, primitives_[primitive].swath_end - b);
  }

 private:
  friend class detail::Verifier;
  const FileHeader* header_ = nullptr;
  const TableMetadata* metadata_ = nullptr;
  std::span<const SectionEntry> sections_;
  std::string_view provenance_;
  std::span<const YawRecord> yaws_;
  std::span<const PrimitiveRecord> primitives_;
  std::span<const VoxelOffset> swath_;
  std::vector<Frustum> frustums_;
};

// Full verification without keeping a view.
inline std::optional<VerifyError> verify(std::span<const std::byte> bytes,
                                         const VerifyOptions& options = {}) {
  TableView v;
  return TableView::open(bytes, v, options);
}

// ---------------------------------------------------------------------------
// Implementation: one small named check per structure, run in file order
// (docs/format.md section 11 lists them). Each returns the first error found;
// a step only runs once every step it relies on has passed, so no check ever
// reads a byte an earlier check has not bounded.

namespace detail {

using Check = std::optional<VerifyError>;

inline std::string expect(const std::string& what, const std::string& exp, const std::string& got) {
  return what + ": expected " + exp + ", got " + got;
}
inline std::string u(std::uint64_t v) { return std::to_string(v); }

class Verifier {
 public:
  Verifier(std::span<const std::byte> bytes, const VerifyOptions& o, TableView& out)
      : base_(bytes.data()), n_(bytes.size()), options_(o), out_(out) {}

  Check run() {
    if (auto e = verify_header()) return e;
    if (auto e = verify_section_table()) return e;
    if (auto e = verify_metadata()) return e;
    if (auto e = verify_provenance()) return e;
    if (auto e = verify_yaws()) return e;
    if (auto e = verify_primitives()) return e;
    if (auto e = verify_frustums()) return e;
    return std::nullopt;
  }

 private:
  static Check fail(std::string section, std::uint64_t offset, std::string msg) {
    return VerifyError{std::move(section), offset, std::move(msg)};
  }

  // --- header and section table --------------------------------------------

  Check verify_header() {
    if (n_ < sizeof(FileHeader)) return fail("header", 0, expect("file size", ">= " + u(sizeof(FileHeader)), u(n_)));
    if (reinterpret_cast<std::uintptr_t>(base_) % 8 != 0)
      return fail("header", 0, "buffer is not 8-byte aligned (map the file or use aligned storage)");
    hdr_ = load<FileHeader>(base_);
    if (std::memcmp(hdr_.magic, kMagic, sizeof kMagic) != 0)
      return fail("header", 0, "bad magic: not an excov table file (or mangled by a text-mode transfer)");
    if (hdr_.major != kFormatMajor)
      return fail("header", offsetof(FileHeader, major), expect("format major version", u(kFormatMajor), u(hdr_.major)));
    if (hdr_.header_size != sizeof(FileHeader))
      return fail("header", offsetof(FileHeader, header_size), expect("header_size", u(sizeof(FileHeader)), u(hdr_.header_size)));
    if (const auto crc = crc32c(base_, offsetof(FileHeader, header_crc)); crc != hdr_.header_crc)
      return fail("header", offsetof(FileHeader, header_crc), expect("header CRC-32C", u(crc), u(hdr_.header_crc)));
    if (hdr_.file_size != n_)
      return fail("header", offsetof(FileHeader, file_size), expect("file_size (truncated or extended file?)", u(n_), u(hdr_.file_size)));
    if (hdr_.flags != 0) return fail("header", offsetof(FileHeader, flags), expect("flags", "0", u(hdr_.flags)));
    if (hdr_.reserved != 0) return fail("header", offsetof(FileHeader, reserved), expect("reserved", "0", u(hdr_.reserved)));
    if (hdr_.section_entry_size != sizeof(SectionEntry))
      return fail("header", offsetof(FileHeader, section_entry_size),
                  expect("section_entry_size", u(sizeof(SectionEntry)), u(hdr_.section_entry_size)));
    if (hdr_.section_table_offset % kSectionAlignment != 0 || hdr_.section_table_offset < sizeof(FileHeader))
      return fail("header", offsetof(FileHeader, section_table_offset),
                  expect("section_table_offset", "a multiple of 64 >= 64", u(hdr_.section_table_offset)));
    const auto table_bytes = mul(hdr_.section_count, sizeof(SectionEntry));
    if (!table_bytes || hdr_.section_table_offset > n_ || *table_bytes > n_ - hdr_.section_table_offset)
      return fail("header", offsetof(FileHeader, section_count),
                  expect("section table inside the file", "<= " + u(n_) + " bytes",
                         u(hdr_.section_count) + " entries at " + u(hdr_.section_table_offset)));
    table_end_ = hdr_.section_table_offset + *table_bytes;
    if (const auto crc = crc32c(base_ + hdr_.section_table_offset, *table_bytes); crc != hdr_.section_table_crc)
      return fail("header", offsetof(FileHeader, section_table_crc),
                  expect("section table CRC-32C", u(crc), u(hdr_.section_table_crc)));
    out_ = TableView{};
    out_.header_ = reinterpret_cast<const FileHeader*>(base_);
    out_.sections_ = {reinterpret_cast<const SectionEntry*>(base_ + hdr_.section_table_offset), hdr_.section_count};
    return std::nullopt;
  }

  static std::string entry_name(const SectionEntry& e) {
    std::string s = section_name(e.type);
    if (is_per_frustum(e.type)) s += "[" + std::to_string(e.index) + "]";
    if (s == "unknown") s += "(type " + std::to_string(e.type) + ")";
    return s;
  }
  [[nodiscard]] std::uint64_t entry_offset(const SectionEntry& e) const {
    return hdr_.section_table_offset + std::uint64_t(&e - out_.sections_.data()) * sizeof(SectionEntry);
  }

  // One section entry: size, alignment, bounds, record size, index,
  // uniqueness, reserved, checksum.
  Check verify_section(std::uint32_t i) {
    const SectionEntry& e = out_.sections_[i];
    const std::uint64_t eoff = entry_offset(e);
    const std::string name = entry_name(e);
    const auto sz = mul(e.count, e.element_size);
    if (!sz || *sz != e.size)
      return fail(name, eoff + offsetof(SectionEntry, size),
                  expect("size == count * element_size", sz ? u(*sz) : std::string("overflow"), u(e.size)));
    if (e.offset % kSectionAlignment != 0)
      return fail(name, eoff + offsetof(SectionEntry, offset), expect("offset", "a multiple of 64", u(e.offset)));
    if (e.offset < table_end_ || e.offset > n_ || e.size > n_ - e.offset)
      return fail(name, eoff + offsetof(SectionEntry, offset),
                  expect("section inside the file after the section table", "[" + u(table_end_) + ", " + u(n_) + "]",
                         "[" + u(e.offset) + ", " + u(e.offset) + " + " + u(e.size) + "]"));
    const std::uint32_t known = known_element_size(e.type);
    if (known != 0 && e.element_size != known)
      return fail(name, eoff + offsetof(SectionEntry, element_size), expect("element_size", u(known), u(e.element_size)));
    if (known != 0 && !is_per_frustum(e.type) && e.index != 0)
      return fail(name, eoff + offsetof(SectionEntry, index), expect("index", "0", u(e.index)));
    if (e.reserved != 0) return fail(name, eoff + offsetof(SectionEntry, reserved), expect("reserved", "0", u(e.reserved)));
    for (std::uint32_t j = 0; j < i; ++j)
      if (out_.sections_[j].type == e.type && out_.sections_[j].index == e.index) return fail(name, eoff, "duplicate section");
    if (options_.checksums)
      if (const auto crc = crc32c(base_ + e.offset, e.size); crc != e.crc)
        return fail(name, eoff + offsetof(SectionEntry, crc), expect("section CRC-32C", u(crc), u(e.crc)));
    return std::nullopt;
  }

  Check verify_section_table() {
    std::vector<std::pair<std::uint64_t, std::uint64_t>> extents;  // offset, end
    for (std::uint32_t i = 0; i < hdr_.section_count; ++i) {
      if (auto e = verify_section(i)) return e;
      extents.emplace_back(out_.sections_[i].offset, out_.sections_[i].offset + out_.sections_[i].size);
    }
    std::sort(extents.begin(), extents.end());
    for (std::size_t i = 1; i < extents.size(); ++i)
      if (extents[i].first < extents[i - 1].second)
        return fail("section table", hdr_.section_table_offset, "sections overlap at byte " + u(extents[i].first));
    return std::nullopt;
  }

  // --- shared steps -----------------------------------------------------------

  [[nodiscard]] const SectionEntry* find(SectionType t, std::uint32_t index) const {
    for (const auto& e : out_.sections_)
      if (e.type == static_cast<std::uint32_t>(t) && e.index == index) return &e;
    return nullptr;
  }
  // A required section, with the record count another field promises.
  template <class T>
  Check need(SectionType t, std::uint32_t index, std::uint64_t count, const std::string& what, SectionView<T>& v) {
    const SectionEntry* e = find(t, index);
    if (!e) {
      std::string s = section_name(static_cast<std::uint32_t>(t));
      if (is_per_frustum(static_cast<std::uint32_t>(t))) s += "[" + std::to_string(index) + "]";
      return fail(s, hdr_.section_table_offset, "required section missing");
    }
    if (e->count != count)
      return fail(entry_name(*e), entry_offset(*e) + offsetof(SectionEntry, count), expect("record count (" + what + ")", u(count), u(e->count)));
    v.records = {reinterpret_cast<const T*>(base_ + e->offset), static_cast<std::size_t>(e->count)};
    v.file_offset = e->offset;
    return std::nullopt;
  }

  // A CSR list: end(i) of record i (at byte `field` of a `rec_size` record)
  // is non-decreasing, and the last one equals `total`.
  template <class End>
  static Check verify_csr(const std::string& sec, std::uint64_t sec_off, std::size_t rec_size, std::size_t field,
                          std::size_t count, End&& end, std::uint64_t total, const char* what) {
    std::uint64_t prev = 0;
    for (std::size_t i = 0; i < count; ++i) {
      const std::uint64_t e = end(i);
      if (e < prev || e > total)
        return fail(sec, sec_off + i * rec_size + field,
                    expect(std::string("record ") + u(i) + " " + what, "in [" + u(prev) + ", " + u(total) + "]", u(e)));
      prev = e;
    }
    if (prev != total)
      return fail(sec, sec_off + (count ? (count - 1) * rec_size + field : 0), expect(std::string("last ") + what, u(total), u(prev)));
    return std::nullopt;
  }

  // An ordered index list [begin, end) of `list`: strictly increasing, each
  // < `limit`, none equal to `self`, each accepted by `allowed`.
  template <class Allowed>
  static Check verify_ordered_list(const std::string& sec, const SectionView<std::uint32_t>& list, std::uint32_t begin,
                                   std::uint32_t end, std::uint64_t limit, std::uint64_t self, const std::string& what,
                                   Allowed&& allowed, const char* allowed_what) {
    for (std::uint32_t k = begin; k < end; ++k) {
      const std::uint32_t x = list.records[k];
      const std::uint64_t at = list.file_offset + std::uint64_t{k} * sizeof(std::uint32_t);
      const std::uint64_t lo = k == begin ? 0 : std::uint64_t{list.records[k - 1]} + 1;
      if (x >= limit || x == self || x < lo)
        return fail(sec, at, expect("entry " + u(k) + " of " + what,
                                    "a voxel index in [" + u(lo) + ", " + u(limit) + "), increasing, not the voxel itself", u(x)));
      if (!allowed(x)) return fail(sec, at, expect("entry " + u(k) + " of " + what, allowed_what, u(x)));
    }
    return std::nullopt;
  }

  // Reserved words that 2.x writes as 0 and checks.
  template <class W, std::size_t N>
  static Check verify_zero(const std::string& sec, std::uint64_t at, const W (&words)[N], const std::string& what) {
    for (std::size_t i = 0; i < N; ++i)
      if (words[i] != 0) return fail(sec, at + i * sizeof(W), expect(what + " reserved[" + u(i) + "]", "0", u(words[i])));
    return std::nullopt;
  }
  static Check verify_zero(const std::string& sec, std::uint64_t at, std::uint64_t word, const std::string& what) {
    if (word != 0) return fail(sec, at, expect(what + " reserved", "0", u(word)));
    return std::nullopt;
  }

  // --- global sections ----------------------------------------------------------

  Check verify_metadata() {
    SectionView<TableMetadata> mv;
    if (auto e = need(SectionType::kMetadata, 0, 1, "one metadata record", mv)) return e;
    out_.metadata_ = &mv.records[0];
    meta_offset_ = mv.file_offset;
    const TableMetadata& m = *out_.metadata_;
    auto mfail = [&](std::size_t field, const std::string& msg) { return fail("metadata", meta_offset_ + field, msg); };
    if (m.voxel_size_um == 0) return mfail(offsetof(TableMetadata, voxel_size_um), expect("voxel_size_um", "> 0", "0"));
    if (m.lattice_spacing_voxels == 0)
      return mfail(offsetof(TableMetadata, lattice_spacing_voxels), expect("lattice_spacing_voxels", ">= 1", "0"));
    if (m.image_width == 0 || m.image_height == 0)
      return mfail(offsetof(TableMetadata, image_width), expect("image size", "> 0", u(m.image_width) + "x" + u(m.image_height)));
    if (m.yaw_count == 0) return mfail(offsetof(TableMetadata, yaw_count), expect("yaw_count", ">= 1", "0"));
    if (m.frustum_count == 0 || m.frustum_count > m.yaw_count)
      return mfail(offsetof(TableMetadata, frustum_count), expect("frustum_count", "in [1, " + u(m.yaw_count) + "]", u(m.frustum_count)));
    if (m.depth_near_um >= m.depth_far_um)
      return mfail(offsetof(TableMetadata, depth_near_um), expect("depth_near_um", "< depth_far_um " + u(m.depth_far_um), u(m.depth_near_um)));
    if (m.coverage_far_um > m.depth_far_um || m.coverage_far_um <= m.depth_near_um)
      return mfail(offsetof(TableMetadata, coverage_far_um), expect("coverage_far_um", "in (depth_near_um, depth_far_um]", u(m.coverage_far_um)));
    if (m.theta_max_udeg == 0 || m.theta_max_udeg >= 90'000'000u)
      return mfail(offsetof(TableMetadata, theta_max_udeg), expect("theta_max_udeg", "in (0, 90000000)", u(m.theta_max_udeg)));
    for (int a = 0; a < 3; ++a)
      if (m.offset_min[a] > m.offset_max[a]) return mfail(offsetof(TableMetadata, offset_min) + 2 * a, "offset bounding box is empty");
    return verify_zero("metadata", meta_offset_ + offsetof(TableMetadata, reserved), m.reserved, "metadata");
  }

  Check verify_provenance() {
    const SectionEntry* e = find(SectionType::kProvenance, 0);
    if (!e) return fail("provenance", hdr_.section_table_offset, "required section missing");
    out_.provenance_ = {reinterpret_cast<const char*>(base_ + e->offset), static_cast<std::size_t>(e->size)};
    return std::nullopt;
  }

  Check verify_yaws() {
    const TableMetadata& m = *out_.metadata_;
    SectionView<YawRecord> yv;
    if (auto e = need(SectionType::kYaws, 0, m.yaw_count, "metadata.yaw_count", yv)) return e;
    out_.yaws_ = yv.records;
    for (std::size_t i = 0; i < yv.records.size(); ++i) {
      const YawRecord& y = yv.records[i];
      const std::uint64_t ro = yv.file_offset + i * sizeof(YawRecord);
      const std::string rec = "yaw " + u(i);
      if (y.angle_udeg < 0 || y.angle_udeg >= 360'000'000)
        return fail("yaws", ro, expect(rec + " angle_udeg", "in [0, 360000000)", std::to_string(y.angle_udeg)));
      if (i > 0 && y.angle_udeg <= yv.records[i - 1].angle_udeg)
        return fail("yaws", ro, expect(rec + " angle_udeg", "> " + std::to_string(yv.records[i - 1].angle_udeg) + " (sorted)",
                                       std::to_string(y.angle_udeg)));
      if (y.frustum >= m.frustum_count)
        return fail("yaws", ro + offsetof(YawRecord, frustum), expect(rec + " frustum", "< " + u(m.frustum_count), u(y.frustum)));
      if (y.quarter_turns > 3)
        return fail("yaws", ro + offsetof(YawRecord, quarter_turns), expect(rec + " quarter_turns", "in [0, 3]", u(y.quarter_turns)));
      if (auto e = verify_zero("yaws", ro + offsetof(YawRecord, reserved), y.reserved, rec)) return e;
    }
    return verify_csr("yaws", yv.file_offset, sizeof(YawRecord), offsetof(YawRecord, primitive_end), yv.records.size(),
                      [&](std::size_t i) { return yv.records[i].primitive_end; }, m.primitive_count, "primitive_end");
  }

  Check verify_primitives() {
    const TableMetadata& m = *out_.metadata_;
    SectionView<PrimitiveRecord> pv;
    if (auto e = need(SectionType::kPrimitives, 0, m.primitive_count, "metadata.primitive_count", pv)) return e;
    out_.primitives_ = pv.records;
    SectionView<VoxelOffset> sv;
    if (auto e = need(SectionType::kSwathVoxels, 0, m.swath_voxel_count, "metadata.swath_voxel_count", sv)) return e;
    out_.swath_ = sv.records;
    for (std::size_t yaw = 0; yaw < out_.yaws_.size(); ++yaw) {
      for (std::uint32_t i = out_.primitive_begin(yaw); i < out_.yaws_[yaw].primitive_end; ++i) {
        const PrimitiveRecord& p = pv.records[i];
        const std::uint64_t ro = pv.file_offset + std::uint64_t{i} * sizeof(PrimitiveRecord);
        const std::string rec = "primitive " + u(i);
        if (p.start_yaw != yaw) return fail("primitives", ro, expect(rec + " start_yaw", u(yaw), u(p.start_yaw)));
        if (p.end_yaw >= m.yaw_count)
          return fail("primitives", ro + offsetof(PrimitiveRecord, end_yaw), expect(rec + " end_yaw", "< " + u(m.yaw_count), u(p.end_yaw)));
        if (p.kind > static_cast<std::uint8_t>(PrimitiveKind::kStraight))
          return fail("primitives", ro + offsetof(PrimitiveRecord, kind), expect(rec + " kind", "0 or 1", u(p.kind)));
        if (p.cost_ms == 0) return fail("primitives", ro + offsetof(PrimitiveRecord, cost_ms), expect(rec + " cost_ms", "> 0", "0"));
        if (auto e = verify_zero("primitives", ro + offsetof(PrimitiveRecord, reserved0), p.reserved0, rec)) return e;
        if (auto e = verify_zero("primitives", ro + offsetof(PrimitiveRecord, reserved1), p.reserved1, rec)) return e;
      }
    }
    for (std::size_t i = 0; i < sv.records.size(); ++i)
      if (auto e = verify_zero("swath_voxels", sv.file_offset + i * sizeof(VoxelOffset) + offsetof(VoxelOffset, reserved),
                               static_cast<std::uint16_t>(sv.records[i].reserved), "swath voxel " + u(i)))
        return e;
    return verify_csr("primitives", pv.file_offset, sizeof(PrimitiveRecord), offsetof(PrimitiveRecord, swath_end),
                      pv.records.size(), [&](std::size_t i) { return pv.records[i].swath_end; }, sv.records.size(), "swath_end");
  }

  // --- frustums -----------------------------------------------------------------

  Check verify_frustums() {
    const TableMetadata& m = *out_.metadata_;
    SectionView<FrustumRecord> fv;
    if (auto e = need(SectionType::kFrustums, 0, m.frustum_count, "metadata.frustum_count", fv)) return e;
    std::uint32_t max_counted = 0, max_records = 0;
    for (std::uint32_t f = 0; f < m.frustum_count; ++f) {
      TableView::Frustum fr;
      if (auto e = verify_frustum(fv, f, fr)) return e;
      max_counted = std::max(max_counted, fr.counted_voxel_count());
      max_records = std::max(max_records, fr.record->voxel_count);
      out_.frustums_.push_back(fr);
    }
    for (const auto& s : out_.sections_)
      if (is_per_frustum(s.type) && s.index >= m.frustum_count)
        return fail(std::string(section_name(s.type)) + "[" + u(s.index) + "]", hdr_.section_table_offset,
                    expect("frustum index", "< frustum_count " + u(m.frustum_count), u(s.index)));
    if (max_counted != m.max_frustum_voxels)
      return fail("metadata", meta_offset_ + offsetof(TableMetadata, max_frustum_voxels),
                  expect("max_frustum_voxels (largest |V_psi|)", u(max_counted), u(m.max_frustum_voxels)));
    if (max_records != m.max_voxel_records)
      return fail("metadata", meta_offset_ + offsetof(TableMetadata, max_voxel_records),
                  expect("max_voxel_records (largest voxel_count)", u(max_records), u(m.max_voxel_records)));
    return std::nullopt;
  }

  // One stored frustum: its record, its four sections, and every list in them.
  Check verify_frustum(const SectionView<FrustumRecord>& fv, std::uint32_t f, TableView::Frustum& fr) {
    fr.record = &fv.records[f];
    const FrustumRecord& r = *fr.record;
    const std::uint64_t ro = fv.file_offset + std::uint64_t{f} * sizeof(FrustumRecord);
    const std::string fs = "[" + u(f) + "]", rec = "frustum " + u(f);
    if (auto e = need(SectionType::kFrustumVoxels, f, r.voxel_count, "frustums" + fs + ".voxel_count", fr.voxels)) return e;
    if (auto e = need(SectionType::kFrustumOcclusion, f, r.occlusion_count, "frustums" + fs + ".occlusion_count", fr.occlusion)) return e;
    if (auto e = need(SectionType::kFrustumFaces, f, r.face_count, "frustums" + fs + ".face_count", fr.faces)) return e;
    if (auto e = need(SectionType::kFrustumSpans, f, r.span_count, "frustums" + fs + ".span_count", fr.spans)) return e;
    if (r.coverage_voxel_count > r.voxel_count)
      return fail("frustums", ro + offsetof(FrustumRecord, coverage_voxel_count),
                  expect(rec + " coverage_voxel_count", "<= " + u(r.voxel_count), u(r.coverage_voxel_count)));
    if (r.voxel_count >= (1u << 31)) return fail("frustums", ro, expect("voxel_count", "< 2^31", u(r.voxel_count)));
    if (r.occluder_count > r.voxel_count)
      return fail("frustums", ro + offsetof(FrustumRecord, occluder_count), expect(rec + " occluder_count", "<= " + u(r.voxel_count), u(r.occluder_count)));
    if (auto e = verify_zero("frustums", ro + offsetof(FrustumRecord, reserved), r.reserved, rec)) return e;
    if (auto e = verify_frustum_voxels(fr, fs)) return e;
    if (auto e = verify_occlusion(fr, fs)) return e;
    if (auto e = verify_faces(fr, fs)) return e;
    return verify_spans(fr, fs);
  }

  // Offsets unique and inside the metadata box, distances sorted, flags,
  // occluder count, the coverage prefix, both CSRs.
  Check verify_frustum_voxels(const TableView::Frustum& fr, const std::string& fs) {
    const TableMetadata& m = *out_.metadata_;
    const std::string vs = "frustum_voxels" + fs;
    const auto& vox = fr.voxels.records;
    {
      // Offsets must be unique: a duplicate would be counted twice by every query.
      std::vector<std::uint64_t> keys(vox.size());
      for (std::size_t i = 0; i < vox.size(); ++i)
        keys[i] = (std::uint64_t(std::uint16_t(vox[i].dx)) << 32) | (std::uint64_t(std::uint16_t(vox[i].dy)) << 16) |
                  std::uint16_t(vox[i].dz);
      std::sort(keys.begin(), keys.end());
      if (std::adjacent_find(keys.begin(), keys.end()) != keys.end()) return fail(vs, fr.voxels.file_offset, "duplicate voxel offsets");
    }
    std::uint64_t occluders = 0;
    for (std::size_t i = 0; i < vox.size(); ++i) {
      const VoxelRecord& v = vox[i];
      const std::uint64_t vo = fr.voxels.file_offset + i * sizeof(VoxelRecord);
      const std::string rec = "voxel " + u(i);
      const std::int16_t c[3] = {v.dx, v.dy, v.dz};
      for (int a = 0; a < 3; ++a)
        if (c[a] < m.offset_min[a] || c[a] > m.offset_max[a])
          return fail(vs, vo + 2 * a, expect(rec + " offset", "inside metadata offset box", std::to_string(c[a])));
      if ((v.flags & ~kVoxelOccluder) != 0)
        return fail(vs, vo + offsetof(VoxelRecord, flags), expect(rec + " flags", "only bit 0 (occluder)", u(v.flags)));
      occluders += v.flags & kVoxelOccluder;
      // A V_psi centre lies beyond the near plane, so its distance does too.
      if (!(v.flags & kVoxelOccluder) && v.distance_um < m.depth_near_um)
        return fail(vs, vo + offsetof(VoxelRecord, distance_um),
                    expect(rec + " distance_um (a V_psi voxel)", ">= depth_near_um " + u(m.depth_near_um), u(v.distance_um)));
      if (i > 0 && v.distance_um < vox[i - 1].distance_um)
        return fail(vs, vo + offsetof(VoxelRecord, distance_um), expect(rec + " distance_um", ">= " + u(vox[i - 1].distance_um), u(v.distance_um)));
      if (i >= fr.record->coverage_voxel_count && v.face_end != (i == 0 ? 0u : vox[i - 1].face_end))
        return fail(vs, vo + offsetof(VoxelRecord, face_end), rec + " beyond the coverage range has faces");
    }
    if (occluders != fr.record->occluder_count)
      return fail(vs, fr.voxels.file_offset, expect("voxels flagged occluder (frustum occluder_count)", u(fr.record->occluder_count), u(occluders)));
    if (auto e = verify_csr(vs, fr.voxels.file_offset, sizeof(VoxelRecord), offsetof(VoxelRecord, occluded_end), vox.size(),
                            [&](std::size_t i) { return vox[i].occluded_end; }, fr.occlusion.records.size(), "occluded_end"))
      return e;
    return verify_csr(vs, fr.voxels.file_offset, sizeof(VoxelRecord), offsetof(VoxelRecord, face_end), vox.size(),
                      [&](std::size_t i) { return vox[i].face_end; }, fr.faces.records.size(), "face_end");
  }

  // Every O(v): ordered V_psi indices, never v, never an occluder.
  Check verify_occlusion(const TableView::Frustum& fr, const std::string& fs) {
    const std::string os = "frustum_occlusion" + fs;
    const auto n = fr.voxels.records.size();
    for (std::size_t v = 0; v < n; ++v)
      if (auto e = verify_ordered_list(os, fr.occlusion, fr.occluded_begin(v), fr.voxels.records[v].occluded_end, n, v,
                                       "O(" + u(v) + ")", [&](std::uint32_t x) { return !fr.is_occluder(x); },
                                       "a V_psi voxel, not an occluder"))
        return e;
    return std::nullopt;
  }

  // Face records: direction, flags, the good-face rule's checkable parts,
  // the span CSR, and per voxel strictly increasing directions.
  Check verify_faces(const TableView::Frustum& fr, const std::string& fs) {
    const TableMetadata& m = *out_.metadata_;
    const std::string fcs = "frustum_faces" + fs;
    const auto& faces = fr.faces.records;
    for (std::size_t i = 0; i < faces.size(); ++i) {
      const FaceRecord& fc = faces[i];
      const std::uint64_t fo = fr.faces.file_offset + i * sizeof(FaceRecord);
      const std::string rec = "face " + u(i);
      if (fc.dir > 5) return fail(fcs, fo, expect(rec + " dir", "in [0, 5]", u(fc.dir)));
      if ((fc.flags & ~kFaceGood) != 0) return fail(fcs, fo + 1, expect(rec + " flags", "only bit 0", u(fc.flags)));
      if ((fc.flags & kFaceGood) && fc.pixel_count < m.min_face_pixels)
        return fail(fcs, fo + offsetof(FaceRecord, pixel_count), expect("good " + rec + " pixel_count", ">= " + u(m.min_face_pixels), u(fc.pixel_count)));
      if (auto e = verify_zero(fcs, fo + offsetof(FaceRecord, reserved), fc.reserved, rec)) return e;
      const std::uint32_t prev = i == 0 ? 0 : faces[i - 1].span_end;
      if (fc.span_end <= prev || fc.span_end > fr.spans.records.size())
        return fail(fcs, fo + offsetof(FaceRecord, span_end),
                    expect(rec + " span_end", "in (" + u(prev) + ", " + u(fr.spans.records.size()) + "]", u(fc.span_end)));
    }
    if (!faces.empty() && faces.back().span_end != fr.spans.records.size())
      return fail(fcs, fr.faces.file_offset + (faces.size() - 1) * sizeof(FaceRecord) + offsetof(FaceRecord, span_end),
                  expect("last span_end", u(fr.spans.records.size()), u(faces.back().span_end)));
    if (faces.empty() && !fr.spans.records.empty()) return fail(fcs, fr.faces.file_offset, "spans without faces");
    for (std::size_t v = 0; v < fr.voxels.records.size(); ++v) {
      int last_dir = -1;
      for (std::uint32_t k = fr.face_begin(v); k < fr.voxels.records[v].face_end; ++k) {
        const std::uint64_t fo = fr.faces.file_offset + std::uint64_t{k} * sizeof(FaceRecord);
        if (faces[k].dir <= last_dir) return fail(fcs, fo, "faces of voxel " + u(v) + " not in strictly increasing dir order");
        last_dir = faces[k].dir;
        // A face nearer than the camera measures never counts: its voxel's
        // centre depth, so its distance, must pass the near plane.
        if ((faces[k].flags & kFaceGood) && fr.voxels.records[v].distance_um < m.depth_near_um)
          return fail(fcs, fo + 1, "good face " + u(k) + " of voxel " + u(v) + " nearer than depth_near_um " + u(m.depth_near_um));
      }
    }
    return std::nullopt;
  }

  // Spans inside the image, sorted and disjoint within a face, summing to
  // the face's pixel_count.
  Check verify_spans(const TableView::Frustum& fr, const std::string& fs) {
    const TableMetadata& m = *out_.metadata_;
    const std::string ss = "frustum_spans" + fs, fcs = "frustum_faces" + fs;
    const auto& faces = fr.faces.records;
    for (std::size_t i = 0; i < faces.size(); ++i) {
      std::uint64_t pixels = 0;
      const SpanRecord* last = nullptr;
      for (std::uint32_t k = i == 0 ? 0 : faces[i - 1].span_end; k < faces[i].span_end; ++k) {
        const SpanRecord& s = fr.spans.records[k];
        const std::uint64_t so = fr.spans.file_offset + std::uint64_t{k} * sizeof(SpanRecord);
        if (s.row >= m.image_height || s.x_begin >= s.x_end || s.x_end > m.image_width)
          return fail(ss, so, expect("span " + u(k), "row < " + u(m.image_height) + ", x_begin < x_end <= " + u(m.image_width),
                                     "row " + u(s.row) + " [" + u(s.x_begin) + ", " + u(s.x_end) + ")"));
        if (last && (s.row < last->row || (s.row == last->row && s.x_begin <= last->x_end)))
          return fail(ss, so, "span " + u(k) + " not after the previous span of its face (sorted, disjoint)");
        pixels += s.x_end - s.x_begin;
        last = &s;
      }
      if (pixels != faces[i].pixel_count)
        return fail(fcs, fr.faces.file_offset + i * sizeof(FaceRecord) + offsetof(FaceRecord, pixel_count),
                    expect("face " + u(i) + " pixel_count (sum of its spans)", u(pixels), u(faces[i].pixel_count)));
    }
    return std::nullopt;
  }

  const std::byte* base_;
  std::uint64_t n_;
  VerifyOptions options_;
  TableView& out_;
  FileHeader hdr_{};
  std::uint64_t table_end_ = 0, meta_offset_ = 0;
};

}  // namespace detail

inline std::optional<VerifyError> TableView::open(std::span<const std::byte> bytes, TableView& out,
                                                  const VerifyOptions& options) {
  detail::Verifier v(bytes, options, out);
  auto err = v.run();
  if (err) out = TableView{};  // never hand out a half-verified view
  return err;
}

}  // namespace excov::format
