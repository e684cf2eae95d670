// The states a path from a to b within a cost budget B can visit at all,
// the ellipse { s : l(a, s) + l(s, b) <= B }, as an explicit graph over
// known free space. Every state of every path of cost <= B lies in it, so
// the coverage planner's many shortest-path searches between sampled states
// run on this small graph (integer node ids, edges checked once) instead of
// re-checking swaths against the map for each search.
//
// Node ids follow the forward search's settled order from a (a is node 0),
// so everything built on them is deterministic. A state's node is found
// through its id in the StateIndex the searches ran on.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "excov/planner/lattice_search.hpp"
#include "excov/planner/state_index.hpp"

namespace excov {

class BudgetRegion {
 public:
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

  // Builds the region of a -> b within `budget_ms` (two bounded searches:
  // from a, and backward from b). Empty when b is not reachable within it.
  template <OccupancyMap M>
  void build(const FreeSpace<M>& space, LatticeState a, LatticeState b, std::uint64_t budget_ms, SearchScratch& forward,
             SearchScratch& backward_scratch);

  [[nodiscard]] std::uint32_t size() const { return static_cast<std::uint32_t>(states_.size()); }
  [[nodiscard]] std::size_t edge_count() const { return target_.size(); }
  [[nodiscard]] std::uint64_t budget_ms() const { return budget_; }
  [[nodiscard]] LatticeState state(std::uint32_t n) const { return states_[n]; }
  [[nodiscard]] std::uint64_t from_start(std::uint32_t n) const { return from_a_[n]; }  // l(a, n)
  [[nodiscard]] std::uint64_t to_end(std::uint32_t n) const { return to_b_[n]; }        // l(n, b)
  [[nodiscard]] std::uint32_t start() const { return 0; }
  [[nodiscard]] std::uint32_t end() const { return end_; }
  [[nodiscard]] std::uint32_t find(LatticeState s) const { return index_ ? node_at(index_->find(s)) : kNone; }

  // Memory held (capacity), bytes.
  [[nodiscard]] std::size_t bytes() const {
    return states_.capacity() * sizeof(LatticeState) + (from_a_.capacity() + to_b_.capacity()) * 8 +
           (ids_.capacity() + node_of_id_.capacity()) * 4 +
           (first_.capacity() + source_.capacity() + target_.capacity() + cost_.capacity()) * 4 + via_.capacity() * sizeof(PrimitiveId) +
           heap_.capacity() * sizeof(HeapItem);
  }

  // Shortest costs from node `u` to every node, over the region's edges,
  // skipping any node n with l(a, u) + d(u, n) + l(n, b) > B (no path within
  // the budget that reaches u can pass there). `dist` and `parent` are
  // resized to size(); unreached nodes keep kUnreachable. Ties go to the
  // lower node id. Stops early once `stop_at` (if not kNone) is settled.
  void shortest_from(std::uint32_t u, std::vector<std::uint64_t>& dist, std::vector<std::uint32_t>& parent_edge,
                     std::uint32_t stop_at = kNone) const;
  // The primitives of the path shortest_from(u, ...) found to node v.
  [[nodiscard]] std::vector<PrimitiveId> path(std::uint32_t u, std::uint32_t v, const std::vector<std::uint32_t>& parent_edge) const;

 private:
  std::vector<LatticeState> states_;
  std::vector<std::uint64_t> from_a_, to_b_;
  // The node of the state with id `id` in index_, or kNone.
  [[nodiscard]] std::uint32_t node_at(std::uint32_t id) const { return id < node_of_id_.size() ? node_of_id_[id] : kNone; }
  const StateIndex* index_ = nullptr;      // the searches' (the planner's)
  std::vector<std::uint32_t> ids_;         // by node: the state's id in index_
  std::vector<std::uint32_t> node_of_id_;  // by id: its node, kNone when not in the region
  // Edges in CSR form: node n's edges are [first_[n], first_[n + 1]).
  std::vector<std::uint32_t> first_, source_, target_, cost_;
  std::vector<PrimitiveId> via_;
  std::uint32_t end_ = kNone;
  std::uint64_t budget_ = 0;
  struct HeapItem {
    std::uint64_t cost;
    std::uint32_t node;
    bool operator<(const HeapItem& o) const { return cost != o.cost ? cost > o.cost : node > o.node; }
  };
  mutable std::vector<HeapItem> heap_;
};

template <OccupancyMap M>
void BudgetRegion::build(const FreeSpace<M>& space, LatticeState a, LatticeState b, std::uint64_t budget_ms, SearchScratch& fwd,
                         SearchScratch& bwd) {
  for (const std::uint32_t id : ids_) node_of_id_[id] = kNone;  // the last region's
  states_.clear(), from_a_.clear(), to_b_.clear(), ids_.clear();
  first_.clear(), source_.clear(), target_.clear(), cost_.clear(), via_.clear();
  end_ = kNone;
  budget_ = budget_ms;
  // Both searches stay inside the ellipse's straight-line hull instead of
  // filling two balls of radius B (docs/benchmarks.md has the saving).
  dijkstra_toward(space, a, b, budget_ms, fwd);
  index_ = fwd.index();
  if (fwd.cost(b) > budget_ms) return;
  backward_toward(space, b, a, budget_ms, bwd);
  // Both searches ran on the space's index (or the forward scratch's own,
  // when the space has none: then look the backward costs up by state).
  const bool same_ids = bwd.index() == index_;
  for (const std::uint32_t i : fwd.settled_order()) {
    const SearchNode& n = fwd.node(i);
    const std::uint64_t back = same_ids ? bwd.cost_of_id(i) : bwd.cost(n.state);
    if (back == kUnreachable || n.cost + back > budget_ms) continue;
    if (n.id >= node_of_id_.size()) node_of_id_.resize(std::max<std::size_t>(std::size_t{n.id} + 1, index_->size()), kNone);
    node_of_id_[n.id] = static_cast<std::uint32_t>(states_.size());
    ids_.push_back(n.id);
    states_.push_back(n.state);
    from_a_.push_back(n.cost);
    to_b_.push_back(back);
  }
  end_ = find(b);
  const Lattice& lat = space.lattice;
  // The space's own ids (the planner's index): usability without finding them.
  StateIndex* const ids = space.ids() == index_ ? space.ids() : nullptr;
  first_.reserve(states_.size() + 1);
  for (std::uint32_t n = 0; n < states_.size(); ++n) {
    first_.push_back(static_cast<std::uint32_t>(target_.size()));
    const auto [lo, hi] = lat.moves_from(states_[n].yaw);
    for (std::uint32_t p = lo.value(); p < hi.value(); ++p) {
      const PrimitiveId id(p);
      const LatticeState to = lat.apply(states_[n], id);
      const std::uint32_t t = ids ? node_at(ids->successor(ids_[n], p - lo.value(), to)) : find(to);
      if (t == kNone) continue;
      if (!(ids ? space.usable_move(ids_[n], states_[n], p - lo.value()) : space.usable(states_[n], id))) continue;
      source_.push_back(n);
      target_.push_back(t);
      cost_.push_back(lat.primitive(id).cost_ms);
      via_.push_back(id);
    }
  }
  first_.push_back(static_cast<std::uint32_t>(target_.size()));
}

}  // namespace excov
