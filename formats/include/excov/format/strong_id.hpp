// Small strong integer types: a yaw bin is not a primitive id is not a voxel
// index, and the compiler should say so. Zero-cost wrappers over the integer
// that is stored on disk.
#pragma once

#include <compare>
#include <cstdint>

namespace excov {

template <class Tag, class Rep>
class StrongId {
 public:
  using rep = Rep;
  constexpr StrongId() = default;
  constexpr explicit StrongId(Rep v) : v_(v) {}
  [[nodiscard]] constexpr Rep value() const { return v_; }
  constexpr auto operator<=>(const StrongId&) const = default;

 private:
  Rep v_{};
};

struct YawBinTag;
struct PrimitiveIdTag;
struct FrustumIdTag;
struct FrustumVoxelTag;

// Index into the table's yaw set, 0 .. yaw_count-1, counter-clockwise.
using YawBin = StrongId<YawBinTag, std::uint16_t>;
// Index into the primitive list (all start yaws together).
using PrimitiveId = StrongId<PrimitiveIdTag, std::uint32_t>;
// Index of a stored (canonical) frustum; several yaws may share one.
using FrustumId = StrongId<FrustumIdTag, std::uint16_t>;
// Index of a voxel inside one frustum, in increasing distance order.
using FrustumVoxelIndex = StrongId<FrustumVoxelTag, std::uint32_t>;

}  // namespace excov
