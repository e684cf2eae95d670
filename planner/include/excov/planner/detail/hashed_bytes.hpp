// The memory an unordered (node-based) container holds, as the planner's
// scratch_bytes() report it: per entry its payload plus two pointers (the
// node's link and what the library keeps beside it), and one pointer per
// bucket. An estimate, the same one for every hashed container here.
#pragma once

#include <cstddef>

namespace excov::detail {

template <class HashedContainer>
std::size_t hashed_bytes(const HashedContainer& c, std::size_t payload_bytes) {
  return c.size() * (payload_bytes + 2 * sizeof(void*)) + c.bucket_count() * sizeof(void*);
}

}  // namespace excov::detail
