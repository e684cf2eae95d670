// Hostile files: truncation, flipped bits, wrong magic, future versions,
// overflowing counts. Every one is rejected with an error naming the right
// place, and nothing crashes (this binary also runs under ASan + UBSan).
#include <gtest/gtest.h>

#include <cstring>

#include "excov/format/verify.hpp"
#include "excov/format/writer.hpp"
#include "support/tiny_table.hpp"
#include "support/sweep.hpp"

namespace fmt = excov::format;

namespace {

const std::vector<std::uint64_t>& good_image() {
  static const auto img = excov::test::build(excov::test::tiny_config()).image;
  return img;
}

std::optional<fmt::VerifyError> check(const std::vector<std::uint64_t>& w, std::size_t size, bool crc = true) {
  return fmt::verify({reinterpret_cast<const std::byte*>(w.data()), size}, {crc});
}

std::byte* bytes(std::vector<std::uint64_t>& w) { return reinterpret_cast<std::byte*>(w.data()); }

// Rewrites the header CRC after a deliberate header edit.
void reseal_header(std::vector<std::uint64_t>& w) {
  fmt::FileHeader h;
  std::memcpy(&h, bytes(w), sizeof h);
  h.header_crc = fmt::crc32c(bytes(w), offsetof(fmt::FileHeader, header_crc));
  std::memcpy(bytes(w), &h, sizeof h);
}
void reseal_table(std::vector<std::uint64_t>& w) {
  fmt::FileHeader h;
  std::memcpy(&h, bytes(w), sizeof h);
  h.section_table_crc = fmt::crc32c(bytes(w) + h.section_table_offset, h.section_count * sizeof(fmt::SectionEntry));
  std::memcpy(bytes(w), &h, sizeof h);
  reseal_header(w);
}
fmt::SectionEntry* entries(std::vector<std::uint64_t>& w) {
  return reinterpret_cast<fmt::SectionEntry*>(bytes(w) + 64);
}
std::uint32_t count(std::vector<std::uint64_t>& w) { return reinterpret_cast<fmt::FileHeader*>(bytes(w))->section_count; }

}  // namespace

TEST(Corruption, GoodFileVerifies) {
  auto w = good_image();
  EXPECT_FALSE(check(w, w.size() * 8));
}

TEST(Corruption, TruncationAtManyOffsets) {
  const auto& w = good_image();
  const std::size_t n = w.size() * 8;
  std::size_t tested = 0;
  for (std::size_t cut = 0; cut < n; cut += (cut < 4096 ? 8 : 4093)) {
    auto copy = std::vector<std::uint64_t>(w.begin(), w.begin() + static_cast<long>((cut + 7) / 8));
    const auto e = check(copy, cut);
    ASSERT_TRUE(e) << "truncated to " << cut << " bytes but accepted";
    EXPECT_EQ(e->section, "header") << e->to_string();
    ++tested;
  }
  EXPECT_GT(tested, 500u);
}

TEST(Corruption, FlippedBitInEverySectionIsCaughtByItsChecksum) {
  const auto& w = good_image();
  fmt::TableView v;
  ASSERT_FALSE(fmt::TableView::open({reinterpret_cast<const std::byte*>(w.data()), w.size() * 8}, v));
  for (const auto& e : v.sections()) {
    if (e.size == 0) continue;
    for (std::uint64_t at : {std::uint64_t{0}, e.size / 2, e.size - 1}) {
      auto c = w;
      bytes(c)[e.offset + at] ^= std::byte{0x10};
      const auto err = check(c, c.size() * 8);
      ASSERT_TRUE(err) << fmt::section_name(e.type) << " byte " << at;
      EXPECT_NE(err->message.find("section CRC-32C"), std::string::npos) << err->to_string();
      EXPECT_EQ(err->section.rfind(fmt::section_name(e.type), 0), 0u) << err->to_string();
    }
  }
}

TEST(Corruption, FlippedBitsInHeaderAndSectionTable) {
  const auto& w = good_image();
  const std::size_t table_end = 64 + count(const_cast<std::vector<std::uint64_t>&>(w)) * sizeof(fmt::SectionEntry);
  for (std::size_t at = 0; at < table_end; ++at) {
    auto c = w;
    bytes(c)[at] ^= std::byte{0x01};
    ASSERT_TRUE(check(c, c.size() * 8)) << "flip at byte " << at << " accepted";
  }
}

TEST(Corruption, WrongMagic) {
  auto c = good_image();
  bytes(c)[4] = std::byte{'\n'};  // CR turned into LF, as a text-mode transfer would
  const auto e = check(c, c.size() * 8);
  ASSERT_TRUE(e);
  EXPECT_NE(e->message.find("bad magic"), std::string::npos) << e->to_string();
  EXPECT_EQ(e->offset, 0u);
}

TEST(Corruption, FutureMajorRejectedNewerMinorAccepted) {
  auto c = good_image();
  reinterpret_cast<fmt::FileHeader*>(bytes(c))->major = 3;
  reseal_header(c);
  auto e = check(c, c.size() * 8);
  ASSERT_TRUE(e);
  EXPECT_NE(e->message.find("format major version: expected 2, got 3"), std::string::npos) << e->to_string();
  // A 1.x file (no occluders, unchecked reserved fields) is refused too.
  c = good_image();
  reinterpret_cast<fmt::FileHeader*>(bytes(c))->major = 1;
  reseal_header(c);
  e = check(c, c.size() * 8);
  ASSERT_TRUE(e);
  EXPECT_NE(e->message.find("format major version: expected 2, got 1"), std::string::npos) << e->to_string();

  // A 2.7 file with a section type 2.0 does not know: accepted, skipped.
  const auto base = good_image();
  fmt::TableView v;
  ASSERT_FALSE(fmt::TableView::open({reinterpret_cast<const std::byte*>(base.data()), base.size() * 8}, v));
  fmt::TableWriter wr(v.header().config_signature);
  for (const auto& s : v.sections())
    wr.add_bytes(s.type, s.index, {reinterpret_cast<const char*>(base.data()) + s.offset, s.size});
  wr.add_bytes(99, 0, "future data");
  auto future = wr.build();
  // Restore the element sizes add_bytes flattened to 1, as a real writer would set them.
  for (std::uint32_t i = 0; i < count(future); ++i) {
    auto& e2 = entries(future)[i];
    const std::uint32_t es = fmt::known_element_size(e2.type);
    if (es) e2.element_size = es, e2.count = e2.size / es;
  }
  reinterpret_cast<fmt::FileHeader*>(bytes(future))->minor = 7;
  reseal_table(future);
  e = check(future, future.size() * 8);
  EXPECT_FALSE(e) << e->to_string();
}

TEST(Corruption, CountThatOverflows) {
  auto c = good_image();
  auto& e0 = entries(c)[0];
  e0.count = (std::uint64_t{1} << 62) + 1;  // count * element_size wraps around 2^64
  reseal_table(c);
  const auto e = check(c, c.size() * 8);
  ASSERT_TRUE(e);
  EXPECT_NE(e->message.find("size == count * element_size"), std::string::npos) << e->to_string();
}

TEST(Corruption, HugeSectionCount) {
  auto c = good_image();
  reinterpret_cast<fmt::FileHeader*>(bytes(c))->section_count = 0xFFFFFFFFu;
  reseal_header(c);
  const auto e = check(c, c.size() * 8);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->section, "header");
}

TEST(Corruption, SectionPastTheEnd) {
  auto c = good_image();
  entries(c)[1].offset = c.size() * 8 - 64;
  reseal_table(c);
  const auto e = check(c, c.size() * 8);
  ASSERT_TRUE(e);
  EXPECT_NE(e->message.find("inside the file"), std::string::npos) << e->to_string();
}

// Semantic checks must hold even with checksums recomputed (a buggy writer,
// or a verifier run with checksums off).

namespace {
// Applies `edit` to the records of section (type, index), then recomputes
// that section's CRC and reseals the section table and header.
template <class T, class Edit>
void edit_section(std::vector<std::uint64_t>& c, fmt::SectionType type, std::uint32_t index, Edit&& edit) {
  bool found = false;
  for (std::uint32_t i = 0; i < count(c); ++i) {
    auto& e = entries(c)[i];
    if (e.type != static_cast<std::uint32_t>(type) || e.index != index) continue;
    edit(reinterpret_cast<T*>(bytes(c) + e.offset), static_cast<std::size_t>(e.count));
    e.crc = fmt::crc32c(bytes(c) + e.offset, e.size);
    found = true;
  }
  ASSERT_TRUE(found);
  reseal_table(c);
}
const fmt::TableView& good_view() {
  static fmt::TableView v;
  static const bool ok = !fmt::TableView::open({reinterpret_cast<const std::byte*>(good_image().data()), good_image().size() * 8}, v);
  EXPECT_TRUE(ok);
  return v;
}
}  // namespace

TEST(Corruption, VoxelFlagsAndOccluderCount) {
  // An unknown flag bit.
  auto c = good_image();
  edit_section<fmt::VoxelRecord>(c, fmt::SectionType::kFrustumVoxels, 1, [](fmt::VoxelRecord* r, std::size_t) { r[5].flags |= 2; });
  auto err = check(c, c.size() * 8);
  ASSERT_TRUE(err);
  EXPECT_EQ(err->section, "frustum_voxels[1]");
  EXPECT_NE(err->message.find("voxel 5 flags: expected only bit 0 (occluder), got"), std::string::npos) << err->to_string();
  // A V_psi voxel turned into an occluder: the frustum's count no longer matches.
  c = good_image();
  const auto& f = good_view().frustums()[0];
  std::size_t psi = 0;
  while (f.is_occluder(psi)) ++psi;
  edit_section<fmt::VoxelRecord>(c, fmt::SectionType::kFrustumVoxels, 0, [&](fmt::VoxelRecord* r, std::size_t) { r[psi].flags = 1; });
  err = check(c, c.size() * 8);
  ASSERT_TRUE(err);
  EXPECT_NE(err->message.find("voxels flagged occluder (frustum occluder_count): expected " + std::to_string(f.record->occluder_count)),
            std::string::npos) << err->to_string();
}

TEST(Corruption, OcclusionListNamingAnOccluder) {
  // Flag a voxel that some O(v) lists as an occluder, and keep the counts
  // consistent: the list check must catch it (occluders are never hidden).
  auto c = good_image();
  const auto& f = good_view().frustums()[2];
  const std::uint32_t u = f.occlusion.records[f.occlusion.records.size() / 2];
  ASSERT_FALSE(f.is_occluder(u));
  edit_section<fmt::VoxelRecord>(c, fmt::SectionType::kFrustumVoxels, 2, [&](fmt::VoxelRecord* r, std::size_t) { r[u].flags = 1; });
  edit_section<fmt::FrustumRecord>(c, fmt::SectionType::kFrustums, 0, [](fmt::FrustumRecord* r, std::size_t) { r[2].occluder_count += 1; });
  const auto err = check(c, c.size() * 8);
  ASSERT_TRUE(err);
  EXPECT_EQ(err->section, "frustum_occlusion[2]");
  EXPECT_NE(err->message.find("expected a V_psi voxel, not an occluder, got " + std::to_string(u)), std::string::npos) << err->to_string();
}

TEST(Corruption, GoodFaceNearerThanTheNearPlane) {
  // Occluders between the camera and the near plane show faces that are
  // never good; one flagged good is rejected.
  const auto& v = good_view();
  const auto& f = v.frustums()[0];
  std::int64_t target = -1;
  for (std::size_t i = 0; i < f.voxels.records.size() && target < 0; ++i)
    if (f.voxels.records[i].distance_um < v.metadata().depth_near_um)
      for (std::uint32_t k = f.face_begin(i); k < f.voxels.records[i].face_end; ++k)
        if (f.faces.records[k].pixel_count >= v.metadata().min_face_pixels) target = k;
  ASSERT_GE(target, 0) << "the tiny table has near-plane occluders with faces";
  auto c = good_image();
  edit_section<fmt::FaceRecord>(c, fmt::SectionType::kFrustumFaces, 0, [&](fmt::FaceRecord* r, std::size_t) { r[target].flags = fmt::kFaceGood; });
  const auto err = check(c, c.size() * 8);
  ASSERT_TRUE(err);
  EXPECT_EQ(err->section, "frustum_faces[0]");
  EXPECT_NE(err->message.find("good face " + std::to_string(target)), std::string::npos) << err->to_string();
  EXPECT_NE(err->message.find("nearer than depth_near_um"), std::string::npos) << err->to_string();
}

TEST(Corruption, ReservedFieldsMustBeZero) {
  auto c = good_image();
  edit_section<fmt::FaceRecord>(c, fmt::SectionType::kFrustumFaces, 3, [](fmt::FaceRecord* r, std::size_t) { r[7].reserved = 1; });
  auto err = check(c, c.size() * 8);
  ASSERT_TRUE(err);
  EXPECT_EQ(err->section, "frustum_faces[3]");
  EXPECT_NE(err->message.find("face 7 reserved: expected 0, got 1"), std::string::npos) << err->to_string();
  c = good_image();
  edit_section<fmt::TableMetadata>(c, fmt::SectionType::kMetadata, 0, [](fmt::TableMetadata* m, std::size_t) { m->reserved[15] = 9; });
  err = check(c, c.size() * 8);
  ASSERT_TRUE(err);
  EXPECT_NE(err->message.find("metadata reserved[15]: expected 0, got 9"), std::string::npos) << err->to_string();
  c = good_image();
  edit_section<fmt::VoxelOffset>(c, fmt::SectionType::kSwathVoxels, 0, [](fmt::VoxelOffset* o, std::size_t n) { o[n - 1].reserved = -1; });
  err = check(c, c.size() * 8);
  ASSERT_TRUE(err);
  EXPECT_EQ(err->section, "swath_voxels");
}

TEST(Corruption, MaxVoxelCountsMustMatchTheFrustums) {
  auto c = good_image();
  edit_section<fmt::TableMetadata>(c, fmt::SectionType::kMetadata, 0, [](fmt::TableMetadata* m, std::size_t) { m->max_voxel_records -= 1; });
  auto err = check(c, c.size() * 8);
  ASSERT_TRUE(err);
  EXPECT_NE(err->message.find("max_voxel_records (largest voxel_count)"), std::string::npos) << err->to_string();
  c = good_image();
  edit_section<fmt::TableMetadata>(c, fmt::SectionType::kMetadata, 0, [](fmt::TableMetadata* m, std::size_t) { m->max_frustum_voxels += 1; });
  err = check(c, c.size() * 8);
  ASSERT_TRUE(err);
  EXPECT_NE(err->message.find("max_frustum_voxels (largest |V_psi|)"), std::string::npos) << err->to_string();
}
TEST(Corruption, UnsortedDistancesWithValidChecksum) {
  auto c = good_image();
  fmt::TableView v;
  ASSERT_FALSE(fmt::TableView::open({reinterpret_cast<const std::byte*>(c.data()), c.size() * 8}, v));
  for (std::uint32_t i = 0; i < count(c); ++i) {
    auto& e = entries(c)[i];
    if (e.type != static_cast<std::uint32_t>(fmt::SectionType::kFrustumVoxels) || e.index != 1) continue;
    auto* recs = reinterpret_cast<fmt::VoxelRecord*>(bytes(c) + e.offset);
    recs[10].distance_um = recs[9].distance_um - 1;  // out of order
    e.crc = fmt::crc32c(bytes(c) + e.offset, e.size);
  }
  reseal_table(c);
  for (bool crc : {true, false}) {
    const auto err = check(c, c.size() * 8, crc);
    ASSERT_TRUE(err);
    EXPECT_EQ(err->section, "frustum_voxels[1]");
    EXPECT_NE(err->message.find("voxel 10 distance_um"), std::string::npos) << err->to_string();
  }
}

TEST(Corruption, OcclusionIndexOutOfRangeWithValidChecksum) {
  auto c = good_image();
  for (std::uint32_t i = 0; i < count(c); ++i) {
    auto& e = entries(c)[i];
    if (e.type != static_cast<std::uint32_t>(fmt::SectionType::kFrustumOcclusion) || e.index != 0) continue;
    reinterpret_cast<std::uint32_t*>(bytes(c) + e.offset)[e.count - 1] = 0x7FFFFFFF;
    e.crc = fmt::crc32c(bytes(c) + e.offset, e.size);
  }
  reseal_table(c);
  const auto err = check(c, c.size() * 8);
  ASSERT_TRUE(err);
  EXPECT_EQ(err->section, "frustum_occlusion[0]");
}

TEST(Corruption, SpanOutsideTheImageWithValidChecksum) {
  auto c = good_image();
  for (std::uint32_t i = 0; i < count(c); ++i) {
    auto& e = entries(c)[i];
    if (e.type != static_cast<std::uint32_t>(fmt::SectionType::kFrustumSpans) || e.index != 2) continue;
    reinterpret_cast<fmt::SpanRecord*>(bytes(c) + e.offset)[3].x_end = 65;  // image is 64 wide
    e.crc = fmt::crc32c(bytes(c) + e.offset, e.size);
  }
  reseal_table(c);
  const auto err = check(c, c.size() * 8);
  ASSERT_TRUE(err);
  EXPECT_EQ(err->section, "frustum_spans[2]");
}

TEST(Corruption, RandomByteEditsNeverCrash) {
  // Deterministic pseudo-random edits with checksums off, so the structural
  // checks (not the CRCs) have to stop every bad access.
  const auto& w = good_image();
  std::uint64_t x = 0x9E3779B97F4A7C15ull;
  int rejected = 0;
  for (int trial = 0; trial < static_cast<int>(excov::test::sweep(300)); ++trial) {
    auto c = w;
    for (int k = 0; k < 4; ++k) {
      x ^= x << 13, x ^= x >> 7, x ^= x << 17;
      bytes(c)[x % (c.size() * 8)] = static_cast<std::byte>(x >> 32);
    }
    fmt::TableView v;
    if (fmt::TableView::open({reinterpret_cast<const std::byte*>(c.data()), c.size() * 8}, v, {false})) {
      ++rejected;
      continue;
    }
    // Accepted (the edit hit a free-form field): every accessor must stay in bounds.
    std::uint64_t sum = 0;
    for (const auto& f : v.frustums())
      for (std::size_t u = 0; u < f.voxels.records.size(); ++u) {
        for (auto o : f.occluded_by(u)) sum += o;
        const auto fb = f.face_begin(u);
        for (std::uint32_t fi = fb; fi < f.voxels.records[u].face_end; ++fi)
          for (const auto& s : f.spans_of_face(fi)) sum += s.x_end;
      }
    for (std::size_t p = 0; p < v.primitives().size(); ++p) sum += v.swath_of(p).size();
    EXPECT_GT(sum, 0u);
  }
  EXPECT_GT(rejected, 0);
}
