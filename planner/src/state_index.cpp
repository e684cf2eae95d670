#include "excov/planner/state_index.hpp"

#include <algorithm>

#include "excov/planner/detail/hashed_bytes.hpp"

namespace excov {

StateIndex::StateIndex(const Lattice& lattice) {
  for (std::size_t y = 0; y < lattice.yaw_count(); ++y) {
    const YawBin yaw(static_cast<std::uint16_t>(y));
    const auto [first, last] = lattice.moves_from(yaw);
    out_stride_ = std::max(out_stride_, last.value() - first.value());
    in_stride_ = std::max(in_stride_, static_cast<std::uint32_t>(lattice.moves_into(yaw).size()));
  }
}

void StateIndex::grow() {
  slots_.assign(std::max<std::size_t>(std::size_t{1} << 12, slots_.size() * 2), Slot{});
  const std::size_t mask = slots_.size() - 1;
  for (std::uint32_t id = 0; id < states_.size(); ++id) {
    std::size_t i = detail::local_slot(states_[id], mask);
    while (slots_[i].id != kNoId) i = (i + 1) & mask;
    slots_[i] = {id, detail::slot_tag(states_[id])};
  }
}

std::size_t StateIndex::bytes() const {
  std::size_t n = states_.capacity() * sizeof(LatticeState) + slots_.capacity() * sizeof(Slot) +
                  (successors_.capacity() + predecessors_.capacity()) * sizeof(std::uint32_t) +
                  detail::hashed_bytes(by_block_, sizeof(std::uint64_t) + sizeof(std::vector<std::uint32_t>));
  for (const auto& [block, ids] : by_block_) n += ids.capacity() * sizeof(std::uint32_t);
  return n;
}

}  // namespace excov
