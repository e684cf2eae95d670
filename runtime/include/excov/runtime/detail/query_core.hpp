// The integer-only cores of the queries, compiled in their own translation
// unit with floating point forbidden in generated code (see runtime/CMakeLists.txt
// and the `query_core_is_integer_only` test). They read a dense box of packed
// map cells gathered by the templates in queries.hpp.
#pragma once

#include <cstdint>

#include "excov/runtime/tables.hpp"

namespace excov::detail {

// How Alg. 1 applies occlusion: forward, each occupied v marks its O(v)
// (the paper's); backward, each unknown u looks for an occupied voxel among
// its hiders H(u) (YawFrame::hiders). The same count; kCheaper goes
// backward when the frustum holds fewer counted unknown voxels than
// occupied ones (a list has the same length on average either way), which
// is late in an exploration.
enum class OcclusionPass { kCheaper, kForward, kBackward };

// Alg. 1: unknown voxels of the frustum not in O(v) of any occupied v.
// `state` has room for one byte per frustum voxel. With a floor, a count
// above it is exact, and a count at or below it is only an upper bound
// (the walk stops there): floor 0 gives the exact count always.
std::uint32_t information_gain_core(const YawFrame& yaw, const std::uint8_t* cells, std::uint8_t* state, std::uint32_t floor,
                                    OcclusionPass pass = OcclusionPass::kCheaper);

struct CoverageBuffers {
  std::uint64_t* rows;        // height * words_per_row bits
  std::uint16_t* row_filled;  // full 64-bit words per row
  std::uint32_t* seen;        // nullable: receives (voxel << 3 | world dir) of counted faces
};

// Alg. 2: good, not yet observed, visible faces of occupied voxels; every
// drawn face occludes. Faces whose neighbour across them is occupied are
// interior: never drawn, never counted. Returns the count; `seen_count`
// receives how many entries went to `seen`.
std::uint32_t coverage_core(const YawFrame& yaw, const format::TableMetadata& m, const std::uint8_t* cells,
                            const CoverageBuffers& buffers, std::uint32_t* seen_count);

}  // namespace excov::detail
