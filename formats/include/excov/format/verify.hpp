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

namespace detail {

template <class T>
inline T load(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

inline std::string str(std::uint64_t v) { return std::to_string(v); }
inline std::string str(std::int64_t v) { return std::to_string(v); }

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
    // O(v): the voxels v hides when occupied.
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
// Implementation. Long but flat: each check in file order, each with its error.

inline std::optional<VerifyError> TableView::open(std::span<const std::byte> bytes, TableView& out,
                                                  const VerifyOptions& options) {
  using detail::str;
  const std::byte* base = bytes.data();
  const std::uint64_t n = bytes.size();
  auto fail = [](std::string section, std::uint64_t off, std::string msg) {
    return std::optional<VerifyError>(VerifyError{std::move(section), off, std::move(msg)});
  };
  auto expect = [](const std::string& what, const std::string& exp, const std::string& got) {
    return what + ": expected " + exp + ", got " + got;
  };

  // --- header --------------------------------------------------------------
  if (n < sizeof(FileHeader))
    return fail("header", 0, expect("file size", ">= " + str(std::uint64_t{sizeof(FileHeader)}), str(n)));
  if (reinterpret_cast<std::uintptr_t>(base) % 8 != 0)
    return fail("header", 0, "buffer is not 8-byte aligned (map the file or use aligned storage)");
  const auto hdr = detail::load<FileHeader>(base);
  if (std::memcmp(hdr.magic, kMagic, sizeof kMagic) != 0)
    return fail("header", 0, "bad magic: not an excov table file (or mangled by a text-mode transfer)");
  if (hdr.major != kFormatMajor)
    return fail("header", offsetof(FileHeader, major),
                expect("format major version", str(std::uint64_t{kFormatMajor}), str(std::uint64_t{hdr.major})));
  if (hdr.header_size != sizeof(FileHeader))
    return fail("header", offsetof(FileHeader, header_size),
                expect("header_size", str(std::uint64_t{sizeof(FileHeader)}), str(std::uint64_t{hdr.header_size})));
  if (const auto crc = crc32c(base, offsetof(FileHeader, header_crc)); crc != hdr.header_crc)
    return fail("header", offsetof(FileHeader, header_crc),
                expect("header CRC-32C", str(std::uint64_t{crc}), str(std::uint64_t{hdr.header_crc})));
  if (hdr.file_size != n)
    return fail("header", offsetof(FileHeader, file_size),
                expect("file_size (truncated or extended file?)", str(n), str(hdr.file_size)));
  if (hdr.flags != 0)
    return fail("header", offsetof(FileHeader, flags), expect("flags", "0", str(std::uint64_t{hdr.flags})));
  if (hdr.section_entry_size != sizeof(SectionEntry))
    return fail("header", offsetof(FileHeader, section_entry_size),
                expect("section_entry_size", str(std::uint64_t{sizeof(SectionEntry)}), str(std::uint64_t{hdr.section_entry_size})));
  if (hdr.section_table_offset % kSectionAlignment != 0 || hdr.section_table_offset < sizeof(FileHeader))
    return fail("header", offsetof(FileHeader, section_table_offset),
                expect("section_table_offset", "a multiple of 64 >= 64", str(hdr.section_table_offset)));
  const auto table_bytes = detail::mul(hdr.section_count, sizeof(SectionEntry));
  if (!table_bytes || hdr.section_table_offset > n || *table_bytes > n - hdr.section_table_offset)
    return fail("header", offsetof(FileHeader, section_count),
                expect("section table inside the file", "<= " + str(n) + " bytes",
                       str(std::uint64_t{hdr.section_count}) + " entries at " + str(hdr.section_table_offset)));
  const std::uint64_t table_end = hdr.section_table_offset + *table_bytes;
  if (const auto crc = crc32c(base + hdr.section_table_offset, *table_bytes); crc != hdr.section_table_crc)
    return fail("header", offsetof(FileHeader, section_table_crc),
                expect("section table CRC-32C", str(std::uint64_t{crc}), str(std::uint64_t{hdr.section_table_crc})));

  out = TableView{};
  out.header_ = reinterpret_cast<const FileHeader*>(base);
  out.sections_ = {reinterpret_cast<const SectionEntry*>(base + hdr.section_table_offset), hdr.section_count};

  // --- section table: bounds, sizes, alignment, overlap, checksums ---------
  auto entry_name = [](const SectionEntry& e) {
    std::string s = section_name(e.type);
    if (is_per_frustum(e.type)) s += "[" + std::to_string(e.index) + "]";
    if (s == "unknown") s += "(type " + std::to_string(e.type) + ")";
    return s;
  };
  std::vector<std::pair<std::uint64_t, std::uint64_t>> extents;  // offset, end
  for (std::uint32_t i = 0; i < hdr.section_count; ++i) {
    const SectionEntry& e = out.sections_[i];
    const std::uint64_t eoff = hdr.section_table_offset + std::uint64_t{i} * sizeof(SectionEntry);
    const std::string name = entry_name(e);
    const auto sz = detail::mul(e.count, e.element_size);
    if (!sz || *sz != e.size)
      return fail(name, eoff + offsetof(SectionEntry, size),
                  expect("size == count * element_size", sz ? str(*sz) : std::string("overflow"), str(e.size)));
    if (e.offset % kSectionAlignment != 0)
      return fail(name, eoff + offsetof(SectionEntry, offset), expect("offset", "a multiple of 64", str(e.offset)));
    if (e.offset < table_end || e.offset > n || e.size > n - e.offset)
      return fail(name, eoff + offsetof(SectionEntry, offset),
                  expect("section inside the file after the section table",
                         "[" + str(table_end) + ", " + str(n) + "]",
                         "[" + str(e.offset) + ", " + str(e.offset) + " + " + str(e.size) + "]"));
    const std::uint32_t known = known_element_size(e.type);
    if (known != 0 && e.element_size != known)
      return fail(name, eoff + offsetof(SectionEntry, element_size),
                  expect("element_size", str(std::uint64_t{known}), str(std::uint64_t{e.element_size})));
    if (known != 0 && !is_per_frustum(e.type) && e.index != 0)
      return fail(name, eoff + offsetof(SectionEntry, index), expect("index", "0", str(std::uint64_t{e.index})));
    for (std::uint32_t j = 0; j < i; ++j)
      if (out.sections_[j].type == e.type && out.sections_[j].index == e.index)
        return fail(name, eoff, "duplicate section");
    if (options.checksums)
      if (const auto crc = crc32c(base + e.offset, e.size); crc != e.crc)
        return fail(name, eoff + offsetof(SectionEntry, crc),
                    expect("section CRC-32C", str(std::uint64_t{crc}), str(std::uint64_t{e.crc})));
    extents.emplace_back(e.offset, e.offset + e.size);
  }
  std::sort(extents.begin(), extents.end());
  for (std::size_t i = 1; i < extents.size(); ++i)
    if (extents[i].first < extents[i - 1].second)
      return fail("section table", hdr.section_table_offset,
                  "sections overlap at byte " + str(extents[i].first));

  auto find = [&](SectionType t, std::uint32_t index) -> const SectionEntry* {
    for (const auto& e : out.sections_)
      if (e.type == static_cast<std::uint32_t>(t) && e.index == index) return &e;
    return nullptr;
  };
  auto need = [&](SectionType t, std::uint32_t index, const SectionEntry*& e) -> std::optional<VerifyError> {
    e = find(t, index);
    if (!e) {
      std::string s = section_name(static_cast<std::uint32_t>(t));
      if (is_per_frustum(static_cast<std::uint32_t>(t))) s += "[" + std::to_string(index) + "]";
      return fail(s, hdr.section_table_offset, "required section missing");
    }
    return std::nullopt;
  };
  auto need_count = [&](const SectionEntry& e, std::uint64_t count, const std::string& what) -> std::optional<VerifyError> {
    if (e.count != count) {
      const auto eoff = hdr.section_table_offset +
                        std::uint64_t(&e - out.sections_.data()) * sizeof(SectionEntry) + offsetof(SectionEntry, count);
      return fail(entry_name(e), eoff, expect("record count (" + what + ")", str(count), str(e.count)));
    }
    return std::nullopt;
  };
  auto records = [&]<class T>(const SectionEntry& e, SectionView<T>& v) {
    v.records = {reinterpret_cast<const T*>(base + e.offset), static_cast<std::size_t>(e.count)};
    v.file_offset = e.offset;
  };
  // CSR check: `end(i)` non-decreasing, last == total.
  auto csr = [&](const std::string& sec, std::uint64_t sec_off, std::size_t rec_size, std::size_t field_off,
                 std::size_t count, auto&& end, std::uint64_t total, const char* what) -> std::optional<VerifyError> {
    std::uint64_t prev = 0;
    for (std::size_t i = 0; i < count; ++i) {
      const std::uint64_t e = end(i);
      if (e < prev || e > total)
        return fail(sec, sec_off + i * rec_size + field_off,
                    expect(std::string("record ") + str(std::uint64_t{i}) + " " + what, "in [" + str(prev) + ", " + str(total) + "]", str(e)));
      prev = e;
    }
    if (prev != total)
      return fail(sec, sec_off + (count ? (count - 1) * rec_size + field_off : 0),
                  expect(std::string("last ") + what, str(total), str(prev)));
    return std::nullopt;
  };

  // --- metadata ------------------------------------------------------------
  const SectionEntry* e = nullptr;
  if (auto err = need(SectionType::kMetadata, 0, e)) return err;
  if (auto err = need_count(*e, 1, "one metadata record")) return err;
  out.metadata_ = reinterpret_cast<const TableMetadata*>(base + e->offset);
  const TableMetadata& m = *out.metadata_;
  {
    const std::uint64_t mo = e->offset;
    auto mfail = [&](std::size_t field, const std::string& msg) { return fail("metadata", mo + field, msg); };
    if (m.voxel_size_um == 0) return mfail(offsetof(TableMetadata, voxel_size_um), expect("voxel_size_um", "> 0", "0"));
    if (m.lattice_spacing_voxels == 0)
      return mfail(offsetof(TableMetadata, lattice_spacing_voxels), expect("lattice_spacing_voxels", ">= 1", "0"));
    if (m.image_width == 0 || m.image_height == 0)
      return mfail(offsetof(TableMetadata, image_width),
                   expect("image size", "> 0", str(std::uint64_t{m.image_width}) + "x" + str(std::uint64_t{m.image_height})));
    if (m.yaw_count == 0) return mfail(offsetof(TableMetadata, yaw_count), expect("yaw_count", ">= 1", "0"));
    if (m.frustum_count == 0 || m.frustum_count > m.yaw_count)
      return mfail(offsetof(TableMetadata, frustum_count),
                   expect("frustum_count", "in [1, " + str(std::uint64_t{m.yaw_count}) + "]", str(std::uint64_t{m.frustum_count})));
    if (m.depth_near_um >= m.depth_far_um)
      return mfail(offsetof(TableMetadata, depth_near_um),
                   expect("depth_near_um", "< depth_far_um " + str(std::uint64_t{m.depth_far_um}), str(std::uint64_t{m.depth_near_um})));
    if (m.coverage_far_um > m.depth_far_um || m.coverage_far_um <= m.depth_near_um)
      return mfail(offsetof(TableMetadata, coverage_far_um),
                   expect("coverage_far_um", "in (depth_near_um, depth_far_um]", str(std::uint64_t{m.coverage_far_um})));
    if (m.theta_max_udeg == 0 || m.theta_max_udeg >= 90'000'000u)
      return mfail(offsetof(TableMetadata, theta_max_udeg),
                   expect("theta_max_udeg", "in (0, 90000000)", str(std::uint64_t{m.theta_max_udeg})));
    for (int a = 0; a < 3; ++a)
      if (m.offset_min[a] > m.offset_max[a])
        return mfail(offsetof(TableMetadata, offset_min) + 2 * a, "offset bounding box is empty");
  }

  // --- provenance ------------------------------------------------------------
  if (auto err = need(SectionType::kProvenance, 0, e)) return err;
  out.provenance_ = {reinterpret_cast<const char*>(base + e->offset), static_cast<std::size_t>(e->size)};

  // --- yaws ------------------------------------------------------------------
  if (auto err = need(SectionType::kYaws, 0, e)) return err;
  if (auto err = need_count(*e, m.yaw_count, "metadata.yaw_count")) return err;
  SectionView<YawRecord> yv;
  records(*e, yv);
  out.yaws_ = yv.records;
  for (std::size_t i = 0; i < yv.records.size(); ++i) {
    const YawRecord& y = yv.records[i];
    const std::uint64_t ro = yv.file_offset + i * sizeof(YawRecord);
    const std::string rec = "yaw " + str(std::uint64_t{i});
    if (y.angle_udeg < 0 || y.angle_udeg >= 360'000'000)
      return fail("yaws", ro, expect(rec + " angle_udeg", "in [0, 360000000)", str(std::int64_t{y.angle_udeg})));
    if (i > 0 && y.angle_udeg <= yv.records[i - 1].angle_udeg)
      return fail("yaws", ro, expect(rec + " angle_udeg", "> " + str(std::int64_t{yv.records[i - 1].angle_udeg}) + " (sorted)",
                                     str(std::int64_t{y.angle_udeg})));
    if (y.frustum >= m.frustum_count)
      return fail("yaws", ro + offsetof(YawRecord, frustum),
                  expect(rec + " frustum", "< " + str(std::uint64_t{m.frustum_count}), str(std::uint64_t{y.frustum})));
    if (y.quarter_turns > 3)
      return fail("yaws", ro + offsetof(YawRecord, quarter_turns),
                  expect(rec + " quarter_turns", "in [0, 3]", str(std::uint64_t{y.quarter_turns})));
  }
  if (auto err = csr("yaws", yv.file_offset, sizeof(YawRecord), offsetof(YawRecord, primitive_end), yv.records.size(),
                     [&](std::size_t i) { return yv.records[i].primitive_end; }, m.primitive_count, "primitive_end"))
    return err;

  // --- primitives and swaths -------------------------------------------------
  if (auto err = need(SectionType::kPrimitives, 0, e)) return err;
  if (auto err = need_count(*e, m.primitive_count, "metadata.primitive_count")) return err;
  SectionView<PrimitiveRecord> pv;
  records(*e, pv);
  out.primitives_ = pv.records;
  const SectionEntry* se = nullptr;
  if (auto err = need(SectionType::kSwathVoxels, 0, se)) return err;
  if (auto err = need_count(*se, m.swath_voxel_count, "metadata.swath_voxel_count")) return err;
  SectionView<VoxelOffset> sv;
  records(*se, sv);
  out.swath_ = sv.records;
  for (std::size_t yaw = 0; yaw < out.yaws_.size(); ++yaw) {
    for (std::uint32_t i = out.primitive_begin(yaw); i < out.yaws_[yaw].primitive_end; ++i) {
      const PrimitiveRecord& p = pv.records[i];
      const std::uint64_t ro = pv.file_offset + std::uint64_t{i} * sizeof(PrimitiveRecord);
      const std::string rec = "primitive " + str(std::uint64_t{i});
      if (p.start_yaw != yaw)
        return fail("primitives", ro, expect(rec + " start_yaw", str(std::uint64_t{yaw}), str(std::uint64_t{p.start_yaw})));
      if (p.end_yaw >= m.yaw_count)
        return fail("primitives", ro + offsetof(PrimitiveRecord, end_yaw),
                    expect(rec + " end_yaw", "< " + str(std::uint64_t{m.yaw_count}), str(std::uint64_t{p.end_yaw})));
      if (p.kind > static_cast<std::uint8_t>(PrimitiveKind::kStraight))
        return fail("primitives", ro + offsetof(PrimitiveRecord, kind), expect(rec + " kind", "0 or 1", str(std::uint64_t{p.kind})));
      if (p.cost_ms == 0)
        return fail("primitives", ro + offsetof(PrimitiveRecord, cost_ms), expect(rec + " cost_ms", "> 0", "0"));
    }
  }
  if (auto err = csr("primitives", pv.file_offset, sizeof(PrimitiveRecord), offsetof(PrimitiveRecord, swath_end),
                     pv.records.size(), [&](std::size_t i) { return pv.records[i].swath_end; }, sv.records.size(),
                     "swath_end"))
    return err;

  // --- frustums ----------------------------------------------------------------
  if (auto err = need(SectionType::kFrustums, 0, e)) return err;
  if (auto err = need_count(*e, m.frustum_count, "metadata.frustum_count")) return err;
  SectionView<FrustumRecord> fv;
  records(*e, fv);
  std::uint32_t max_voxels = 0;
  for (std::uint32_t f = 0; f < m.frustum_count; ++f) {
    Frustum fr;
    fr.record = &fv.records[f];
    const FrustumRecord& r = *fr.record;
    const std::uint64_t ro = fv.file_offset + std::uint64_t{f} * sizeof(FrustumRecord);
    const std::string fs = "[" + str(std::uint64_t{f}) + "]";
    const SectionEntry *ve, *oe, *fe, *pe;
    if (auto err = need(SectionType::kFrustumVoxels, f, ve)) return err;
    if (auto err = need(SectionType::kFrustumOcclusion, f, oe)) return err;
    if (auto err = need(SectionType::kFrustumFaces, f, fe)) return err;
    if (auto err = need(SectionType::kFrustumSpans, f, pe)) return err;
    if (auto err = need_count(*ve, r.voxel_count, "frustums" + fs + ".voxel_count")) return err;
    if (auto err = need_count(*oe, r.occlusion_count, "frustums" + fs + ".occlusion_count")) return err;
    if (auto err = need_count(*fe, r.face_count, "frustums" + fs + ".face_count")) return err;
    if (auto err = need_count(*pe, r.span_count, "frustums" + fs + ".span_count")) return err;
    if (r.coverage_voxel_count > r.voxel_count)
      return fail("frustums", ro + offsetof(FrustumRecord, coverage_voxel_count),
                  expect("frustum " + str(std::uint64_t{f}) + " coverage_voxel_count", "<= " + str(std::uint64_t{r.voxel_count}),
                         str(std::uint64_t{r.coverage_voxel_count})));
    if (r.voxel_count >= (1u << 31))
      return fail("frustums", ro, expect("voxel_count", "< 2^31", str(std::uint64_t{r.voxel_count})));
    max_voxels = std::max(max_voxels, r.voxel_count);
    records(*ve, fr.voxels);
    records(*oe, fr.occlusion);
    records(*fe, fr.faces);
    records(*pe, fr.spans);

    const std::string vs = "frustum_voxels" + fs;
    const auto& vox = fr.voxels.records;
    {
      // Offsets must be unique: a duplicate would be counted twice by every query.
      std::vector<std::uint64_t> keys(vox.size());
      for (std::size_t i = 0; i < vox.size(); ++i)
        keys[i] = (std::uint64_t(std::uint16_t(vox[i].dx)) << 32) | (std::uint64_t(std::uint16_t(vox[i].dy)) << 16) |
                  std::uint16_t(vox[i].dz);
      std::sort(keys.begin(), keys.end());
      if (std::adjacent_find(keys.begin(), keys.end()) != keys.end())
        return fail(vs, fr.voxels.file_offset, "duplicate voxel offsets");
    }
    for (std::size_t i = 0; i < vox.size(); ++i) {
      const VoxelRecord& v = vox[i];
      const std::uint64_t vo = fr.voxels.file_offset + i * sizeof(VoxelRecord);
      const std::int16_t c[3] = {v.dx, v.dy, v.dz};
      for (int a = 0; a < 3; ++a)
        if (c[a] < m.offset_min[a] || c[a] > m.offset_max[a])
          return fail(vs, vo + 2 * a, expect("voxel " + str(std::uint64_t{i}) + " offset", "inside metadata offset box",
                                             str(std::int64_t{c[a]})));
      if (i > 0 && v.distance_um < vox[i - 1].distance_um)
        return fail(vs, vo + offsetof(VoxelRecord, distance_um),
                    expect("voxel " + str(std::uint64_t{i}) + " distance_um", ">= " + str(std::uint64_t{vox[i - 1].distance_um}),
                           str(std::uint64_t{v.distance_um})));
      if (i >= r.coverage_voxel_count && v.face_end != (i == 0 ? 0u : vox[i - 1].face_end))
        return fail(vs, vo + offsetof(VoxelRecord, face_end),
                    "voxel " + str(std::uint64_t{i}) + " beyond the coverage range has faces");
    }
    if (auto err = csr(vs, fr.voxels.file_offset, sizeof(VoxelRecord), offsetof(VoxelRecord, occluded_end), vox.size(),
                       [&](std::size_t i) { return vox[i].occluded_end; }, fr.occlusion.records.size(), "occluded_end"))
      return err;
    if (auto err = csr(vs, fr.voxels.file_offset, sizeof(VoxelRecord), offsetof(VoxelRecord, face_end), vox.size(),
                       [&](std::size_t i) { return vox[i].face_end; }, fr.faces.records.size(), "face_end"))
      return err;

    const std::string os = "frustum_occlusion" + fs;
    for (std::size_t v = 0; v < vox.size(); ++v) {
      const std::uint32_t b = fr.occluded_begin(v);
      for (std::uint32_t k = b; k < vox[v].occluded_end; ++k) {
        const std::uint32_t u = fr.occlusion.records[k];
        const std::uint64_t oo = fr.occlusion.file_offset + std::uint64_t{k} * sizeof(OccludedIndex);
        const std::uint64_t lo = k == b ? 0 : std::uint64_t{fr.occlusion.records[k - 1]} + 1;
        if (u >= vox.size() || u == v || u < lo)
          return fail(os, oo, expect("entry " + str(std::uint64_t{k}) + " of O(" + str(std::uint64_t{v}) + ")",
                                     "a voxel index in [" + str(lo) + ", " + str(std::uint64_t{vox.size()}) +
                                         "), increasing, not the voxel itself",
                                     str(std::uint64_t{u})));
      }
    }

    const std::string fcs = "frustum_faces" + fs;
    const auto& faces = fr.faces.records;
    for (std::size_t i = 0; i < faces.size(); ++i) {
      const FaceRecord& fc = faces[i];
      const std::uint64_t fo = fr.faces.file_offset + i * sizeof(FaceRecord);
      if (fc.dir > 5) return fail(fcs, fo, expect("face " + str(std::uint64_t{i}) + " dir", "in [0, 5]", str(std::uint64_t{fc.dir})));
      if ((fc.flags & ~kFaceGood) != 0)
        return fail(fcs, fo + 1, expect("face " + str(std::uint64_t{i}) + " flags", "only bit 0", str(std::uint64_t{fc.flags})));
      if ((fc.flags & kFaceGood) && fc.pixel_count < m.min_face_pixels)
        return fail(fcs, fo + offsetof(FaceRecord, pixel_count),
                    expect("good face " + str(std::uint64_t{i}) + " pixel_count", ">= " + str(std::uint64_t{m.min_face_pixels}),
                           str(std::uint64_t{fc.pixel_count})));
      const std::uint32_t prev = i == 0 ? 0 : faces[i - 1].span_end;
      if (fc.span_end <= prev || fc.span_end > fr.spans.records.size())
        return fail(fcs, fo + offsetof(FaceRecord, span_end),
                    expect("face " + str(std::uint64_t{i}) + " span_end", "in (" + str(std::uint64_t{prev}) + ", " +
                                                                           str(std::uint64_t{fr.spans.records.size()}) + "]",
                           str(std::uint64_t{fc.span_end})));
    }
    if (!faces.empty() && faces.back().span_end != fr.spans.records.size())
      return fail(fcs, fr.faces.file_offset + (faces.size() - 1) * sizeof(FaceRecord) + offsetof(FaceRecord, span_end),
                  expect("last span_end", str(std::uint64_t{fr.spans.records.size()}), str(std::uint64_t{faces.back().span_end})));
    if (faces.empty() && !fr.spans.records.empty())
      return fail(fcs, fr.faces.file_offset, "spans without faces");
    for (std::size_t u = 0; u < vox.size(); ++u) {
      int last_dir = -1;
      for (std::uint32_t k = fr.face_begin(u); k < vox[u].face_end; ++k) {
        if (faces[k].dir <= last_dir)
          return fail(fcs, fr.faces.file_offset + std::uint64_t{k} * sizeof(FaceRecord),
                      "faces of voxel " + str(std::uint64_t{u}) + " not in strictly increasing dir order");
        last_dir = faces[k].dir;
      }
    }

    const std::string ss = "frustum_spans" + fs;
    for (std::size_t i = 0; i < faces.size(); ++i) {
      std::uint64_t pixels = 0;
      const SpanRecord* last = nullptr;
      const std::uint32_t b = i == 0 ? 0 : faces[i - 1].span_end;
      for (std::uint32_t k = b; k < faces[i].span_end; ++k) {
        const SpanRecord& s = fr.spans.records[k];
        const std::uint64_t so = fr.spans.file_offset + std::uint64_t{k} * sizeof(SpanRecord);
        if (s.row >= m.image_height || s.x_begin >= s.x_end || s.x_end > m.image_width)
          return fail(ss, so, expect("span " + str(std::uint64_t{k}), "row < " + str(std::uint64_t{m.image_height}) +
                                                                     ", x_begin < x_end <= " + str(std::uint64_t{m.image_width}),
                                     "row " + str(std::uint64_t{s.row}) + " [" + str(std::uint64_t{s.x_begin}) + ", " +
                                         str(std::uint64_t{s.x_end}) + ")"));
        if (last && (s.row < last->row || (s.row == last->row && s.x_begin <= last->x_end)))
          return fail(ss, so, "span " + str(std::uint64_t{k}) + " not after the previous span of its face (sorted, disjoint)");
        pixels += s.x_end - s.x_begin;
        last = &s;
      }
      if (pixels != faces[i].pixel_count)
        return fail(fcs, fr.faces.file_offset + i * sizeof(FaceRecord) + offsetof(FaceRecord, pixel_count),
                    expect("face " + str(std::uint64_t{i}) + " pixel_count (sum of its spans)", str(pixels),
                           str(std::uint64_t{faces[i].pixel_count})));
    }
    out.frustums_.push_back(fr);
  }
  for (const auto& s : out.sections_)
    if (is_per_frustum(s.type) && s.index >= m.frustum_count)
      return fail(std::string(section_name(s.type)) + "[" + str(std::uint64_t{s.index}) + "]", hdr.section_table_offset,
                  expect("frustum index", "< frustum_count " + str(std::uint64_t{m.frustum_count}), str(std::uint64_t{s.index})));
  if (max_voxels != m.max_frustum_voxels)
    return fail("metadata", out.sections_.empty() ? 0 : find(SectionType::kMetadata, 0)->offset + offsetof(TableMetadata, max_frustum_voxels),
                expect("max_frustum_voxels", str(std::uint64_t{max_voxels}), str(std::uint64_t{m.max_frustum_voxels})));
  return std::nullopt;
}

}  // namespace excov::format
