// libFuzzer target: verify() and every accessor on arbitrary bytes, then the
// queries on whatever verifies. Checksums are off so that mutations reach the
// structural checks instead of dying at the first CRC.
#include <cstdint>
#include <cstring>
#include <vector>

#include "excov/format/verify.hpp"
#include "excov/runtime/queries.hpp"
#include "excov/runtime/voxel_map.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint64_t> words((size + 7) / 8);
  if (size) std::memcpy(words.data(), data, size);
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(words.data()), size);
  excov::format::TableView v;
  if (excov::format::TableView::open(bytes, v, {false})) return 0;
  // Every accessor, every record: must stay in bounds (ASan checks).
  std::uint64_t sum = v.provenance().size();
  for (std::size_t y = 0; y < v.yaws().size(); ++y)
    for (const auto& p : v.primitives_of_yaw(y)) sum += p.cost_ms;
  for (std::size_t p = 0; p < v.primitives().size(); ++p)
    for (const auto& s : v.swath_of(p)) sum += static_cast<std::uint16_t>(s.dx);
  for (const auto& f : v.frustums())
    for (std::size_t u = 0; u < f.voxels.records.size(); ++u) {
      for (auto o : f.occluded_by(u)) sum += o;
      for (std::uint32_t fi = f.face_begin(u); fi < f.voxels.records[u].face_end; ++fi)
        for (const auto& s : f.spans_of_face(fi)) sum += s.x_end;
    }
  // The runtime on top: open, and query every yaw on a map with something in it.
  auto t = excov::Tables::from_memory(bytes, "fuzz", {false});
  if (!t) __builtin_trap();  // verified above, so this must succeed
  excov::VoxelMap map(t->voxel_size_um());
  for (int i = -3; i <= 3; ++i) map.set_label({i, i, 0}, excov::Label::kOccupied);
  excov::QueryScratch scratch(*t);
  for (std::uint16_t y = 0; y < t->yaw_count(); ++y) {
    const excov::LatticeState s{{0, 0, 0}, excov::YawBin(y)};
    if (auto r = excov::information_gain(map, *t, s, scratch)) sum += r.value();
    if (auto r = excov::mark_observed(map, *t, s, scratch)) sum += r.value();
  }
  return sum == 0xFFFFFFFFFFFFFFFFull ? 1 : 0;  // keep `sum` alive
}
