#include "excov/planner/budget_region.hpp"

#include <algorithm>

namespace excov {

void BudgetRegion::shortest_from(std::uint32_t u, std::vector<std::uint64_t>& dist, std::vector<std::uint32_t>& parent_edge,
                                 std::uint32_t stop_at) const {
  dist.assign(states_.size(), kUnreachable);
  parent_edge.assign(states_.size(), kNone);
  if (u >= states_.size()) return;
  // A path within the budget reaches u at cost >= l(a, u): what is left for
  // the rest is B - l(a, u), and from n it still needs l(n, b).
  const std::uint64_t left = budget_ - from_a_[u];
  heap_.clear();
  dist[u] = 0;
  heap_.push_back({0, u});
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end());
    const HeapItem top = heap_.back();
    heap_.pop_back();
    if (top.cost != dist[top.node]) continue;  // stale
    if (top.node == stop_at) return;
    for (std::uint32_t e = first_[top.node]; e < first_[top.node + 1]; ++e) {
      const std::uint32_t t = target_[e];
      const std::uint64_t c = top.cost + cost_[e];
      if (c + to_b_[t] > left || c >= dist[t]) continue;
      dist[t] = c;
      parent_edge[t] = e;
      heap_.push_back({c, t});
      std::push_heap(heap_.begin(), heap_.end());
    }
  }
}

std::vector<PrimitiveId> BudgetRegion::path(std::uint32_t u, std::uint32_t v, const std::vector<std::uint32_t>& parent_edge) const {
  std::vector<PrimitiveId> out;
  for (std::uint32_t n = v; n != u;) {
    const std::uint32_t e = parent_edge[n];
    if (e == kNone) return {};  // not reached
    out.push_back(via_[e]);
    n = source_[e];
  }
  std::reverse(out.begin(), out.end());
  return out;
}

}  // namespace excov
