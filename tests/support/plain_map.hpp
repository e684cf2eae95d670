// A VoxelMap seen through the bare OccupancyMap concept: labels one by one,
// no gather(), no label-change tracking. Code with a fast path for richer
// maps must give the same answers through it. Read-only: a write fails the
// test.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>

#include "excov/runtime/voxel_map.hpp"

namespace excov::test {

struct PlainMap {
  const VoxelMap& m;
  [[nodiscard]] std::uint32_t voxel_size_um() const { return m.voxel_size_um(); }
  [[nodiscard]] KeyBox key_range() const { return m.key_range(); }
  [[nodiscard]] Label label(VoxelKey k) const { return m.label(k); }
  [[nodiscard]] std::uint8_t observed_faces(VoxelKey k) const { return m.observed_faces(k); }
  void mark_faces_observed(VoxelKey, std::uint8_t) { ADD_FAILURE() << "a read-only use wrote into its map"; }
};

}  // namespace excov::test
