// The on-board view of a table file: memory-mapped, verified before use, and
// shared read-only by any number of query threads.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "excov/format/records.hpp"
#include "excov/format/strong_id.hpp"
#include "excov/format/verify.hpp"
#include "excov/runtime/mapped_file.hpp"
#include "excov/runtime/result.hpp"
#include "excov/runtime/voxel_key.hpp"

namespace excov {

struct OpenOptions {
  // Structural checks always run; CRC-32C of every section by default (off:
  // for trusted storage, a faster open; docs/benchmarks.md).
  bool verify_checksums = true;
  // 16-bit hider lists where a frustum has at most 65,536 voxels (YawFrame);
  // off keeps 32-bit ones everywhere (the same answers: a test compares).
  bool narrow_hiders = true;
};

// One yaw as queries see it: its stored frustum, how to rotate it, and where
// each of its voxels lands in the dense box a query gathers from the map.
struct YawFrame {
  const format::TableView::Frustum* frustum;
  unsigned quarter_turns;
  // Bounding box of this yaw's (rotated) voxel offsets grown by one voxel on
  // every side (so a voxel's six neighbours are inside too), and its size.
  KeyBox box;
  std::int32_t size_x, size_y, size_z;
  // Per frustum voxel: its index in the dense box, x fastest.
  std::span<const std::uint32_t> dense_index;
  // Per frustum voxel: the state Alg. 1 starts from, kUncounted for
  // occluders (they hide, but I(s) never counts them), else 0.
  std::span<const std::uint8_t> initial_state;
  static constexpr std::uint8_t kUncounted = 8;
  // The occlusion lists reversed: H(u) = { v : u in O(v) }, the voxels that
  // hide u when occupied, ascending, at [hiders_begin(u), hiders_end[u]) of
  // the hider list (CSR). Late in an exploration a frustum holds few unknown
  // voxels and many occupied ones, and I(s) asks of each unknown voxel
  // whether one of its hiders is occupied rather than marking what every
  // occupied voxel hides. The list is 16-bit indices (`hiders16`) when the
  // frustum has at most 65,536 voxels, else 32-bit ones (`hiders`); the
  // other span is empty. The derived data is then about half as large
  // (docs/benchmarks.md).
  std::span<const std::uint32_t> hiders_end;
  std::span<const std::uint32_t> hiders;
  std::span<const std::uint16_t> hiders16;
  [[nodiscard]] std::uint32_t hiders_begin(std::uint32_t u) const { return u == 0 ? 0 : hiders_end[u - 1]; }
  [[nodiscard]] std::uint32_t hider(std::size_t k) const { return hiders16.empty() ? hiders[k] : hiders16[k]; }
  [[nodiscard]] std::size_t hider_count() const { return hiders16.empty() ? hiders.size() : hiders16.size(); }
  [[nodiscard]] std::size_t box_volume() const { return std::size_t(size_x) * size_y * size_z; }
};

class Tables {
 public:
  // Maps and verifies `path`. Never throws, never crashes on a bad file.
  static Result<Tables> open(const std::string& path, const OpenOptions& options = {});
  // Verifies a caller-owned, 8-byte aligned buffer that outlives the Tables.
  static Result<Tables> from_memory(std::span<const std::byte> bytes, const std::string& name,
                                    const OpenOptions& options = {});

  Tables(Tables&&) noexcept = default;
  Tables& operator=(Tables&&) noexcept = default;

  [[nodiscard]] const format::TableView& view() const { return view_; }
  [[nodiscard]] const format::TableMetadata& metadata() const { return view_.metadata(); }
  [[nodiscard]] std::uint32_t voxel_size_um() const { return metadata().voxel_size_um; }
  [[nodiscard]] std::size_t yaw_count() const { return frames_.size(); }
  [[nodiscard]] bool valid(YawBin y) const { return y.value() < frames_.size(); }
  // Precondition: valid(y).
  [[nodiscard]] const YawFrame& yaw(YawBin y) const { return frames_[y.value()]; }
  // The largest |V_psi|: max(I) of goal selection's lazy evaluation.
  [[nodiscard]] std::uint32_t max_frustum_voxels() const { return metadata().max_frustum_voxels; }
  // The largest voxel_count (V_psi and occluders): per-voxel scratch sizing.
  [[nodiscard]] std::uint32_t max_voxel_records() const { return metadata().max_voxel_records; }
  [[nodiscard]] const std::string& name() const { return name_; }
  // Largest gathered box over all yaws, in voxels (scratch sizing).
  [[nodiscard]] std::size_t max_box_volume() const { return max_box_; }
  // Heap bytes the runtime derived from the file at open (the dense
  // indices, the initial Alg. 1 states, the hider lists).
  [[nodiscard]] std::size_t derived_bytes() const;

 private:
  Tables() = default;
  static Result<Tables> finish(Tables t, std::span<const std::byte> bytes, const OpenOptions& o);

  MappedFile file_;
  format::TableView view_;
  std::vector<YawFrame> frames_;
  std::vector<std::vector<std::uint32_t>> dense_index_;
  std::vector<std::vector<std::uint8_t>> initial_state_;  // per stored frustum
  std::vector<std::vector<std::uint32_t>> hiders_end_, hiders_;  // per stored frustum
  std::vector<std::vector<std::uint16_t>> hiders16_;             // per stored frustum (or hiders_)
  std::string name_;
  std::size_t max_box_ = 0;
};

// Offset of a stored frustum voxel for a yaw that uses it with `quarter_turns`.
inline VoxelKey rotated_offset(const format::VoxelRecord& r, unsigned quarter_turns) {
  int dx = r.dx, dy = r.dy;
  format::rotate_quarter(dx, dy, quarter_turns);
  return {dx, dy, r.dz};
}

}  // namespace excov
