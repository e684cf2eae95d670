#include "excov/runtime/tables.hpp"

#include <algorithm>
#include <limits>

namespace excov {

Result<Tables> Tables::open(const std::string& path, const OpenOptions& options) {
  auto f = MappedFile::open(path);
  if (!f) return f.error();
  Tables t;
  t.file_ = std::move(f.value());
  t.name_ = path;
  const auto bytes = t.file_.bytes();
  return finish(std::move(t), bytes, options);
}

Result<Tables> Tables::from_memory(std::span<const std::byte> bytes, const std::string& name, const OpenOptions& options) {
  Tables t;
  t.name_ = name;
  return finish(std::move(t), bytes, options);
}

Result<Tables> Tables::finish(Tables t, std::span<const std::byte> bytes, const OpenOptions& o) {
  if (auto err = format::TableView::open(bytes, t.view_, {o.verify_checksums}))
    return Error{ErrorCode::kInvalidTable, t.name_ + ": invalid table file: " + err->to_string()};
  for (const auto& f : t.view_.frustums()) {
    auto& init = t.initial_state_.emplace_back(f.voxels.records.size(), std::uint8_t{0});
    for (std::size_t v = 0; v < init.size(); ++v)
      if (f.is_occluder(v)) init[v] = YawFrame::kUncounted;
    // H(u) from the verified O(v) lists (every index < voxel_count): count,
    // then fill in ascending v.
    const std::size_t n = f.voxels.records.size();
    auto& end = t.hiders_end_.emplace_back(n, 0u);
    for (const auto u : f.occlusion.records) ++end[u];
    std::uint32_t total = 0;
    for (auto& e : end) e = total += e;
    auto& hiders = t.hiders_.emplace_back(total);
    std::vector<std::uint32_t> next(n);
    for (std::size_t u = 1; u < n; ++u) next[u] = end[u - 1];
    for (std::uint32_t v = 0; v < n; ++v)
      for (const auto u : f.occluded_by(v)) hiders[next[u]++] = v;
    auto& narrow = t.hiders16_.emplace_back();
    if (o.narrow_hiders && n <= std::size_t{std::numeric_limits<std::uint16_t>::max()} + 1) {
      narrow.assign(hiders.begin(), hiders.end());  // every index < n
      std::vector<std::uint32_t>().swap(hiders);
    }
  }
  for (const auto& y : t.view_.yaws()) {
    YawFrame fr{};
    fr.frustum = &t.view_.frustums()[y.frustum];
    fr.quarter_turns = y.quarter_turns;
    constexpr auto lo = std::numeric_limits<std::int32_t>::min(), hi = std::numeric_limits<std::int32_t>::max();
    KeyBox b{{hi, hi, hi}, {lo, lo, lo}};
    for (const auto& r : fr.frustum->voxels.records) {
      const VoxelKey k = rotated_offset(r, y.quarter_turns);
      b = b.hull(k);
    }
    if (fr.frustum->voxels.records.empty()) b = {{0, 0, 0}, {0, 0, 0}};
    fr.box = {{b.min.x - 1, b.min.y - 1, b.min.z - 1}, {b.max.x + 1, b.max.y + 1, b.max.z + 1}};
    fr.size_x = fr.box.max.x - fr.box.min.x + 1;
    fr.size_y = fr.box.max.y - fr.box.min.y + 1;
    fr.size_z = fr.box.max.z - fr.box.min.z + 1;
    auto& idx = t.dense_index_.emplace_back();
    idx.reserve(fr.frustum->voxels.records.size());
    for (const auto& r : fr.frustum->voxels.records) {
      const VoxelKey k = rotated_offset(r, y.quarter_turns);
      idx.push_back(static_cast<std::uint32_t>(((k.z - fr.box.min.z) * fr.size_y + (k.y - fr.box.min.y)) * fr.size_x +
                                               (k.x - fr.box.min.x)));
    }
    t.max_box_ = std::max(t.max_box_, fr.box_volume());
    t.frames_.push_back(fr);
  }
  // The inner vectors' buffers do not move when the outer one grows or when
  // Tables is moved, so the spans stay valid.
  for (std::size_t i = 0; i < t.frames_.size(); ++i) {
    t.frames_[i].dense_index = t.dense_index_[i];
    const std::size_t f = t.view_.yaws()[i].frustum;
    t.frames_[i].initial_state = t.initial_state_[f];
    t.frames_[i].hiders_end = t.hiders_end_[f];
    t.frames_[i].hiders = t.hiders_[f];
    t.frames_[i].hiders16 = t.hiders16_[f];
  }
  return t;
}

std::size_t Tables::derived_bytes() const {
  std::size_t n = frames_.capacity() * sizeof(YawFrame);
  for (const auto& v : dense_index_) n += v.capacity() * sizeof(std::uint32_t);
  for (const auto& v : initial_state_) n += v.capacity();
  for (const auto& v : hiders_end_) n += v.capacity() * sizeof(std::uint32_t);
  for (const auto& v : hiders_) n += v.capacity() * sizeof(std::uint32_t);
  for (const auto& v : hiders16_) n += v.capacity() * sizeof(std::uint16_t);
  return n;
}

}  // namespace excov
