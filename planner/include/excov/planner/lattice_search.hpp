// Searches of the implicit lattice (lattice.hpp) with integer edge costs
// (milliseconds, from the table):
//   dijkstra        from a state to every state within a cost bound, settled
//                   in order of cost; a visitor sees each settled state and
//                   may stop the search (goal selection's lazy evaluation)
//   backward        the same on reversed edges: l(s, goal) for every s
//   astar           from a state to one goal, with the admissible heuristic
//                   distance / the fastest move's speed
//   dijkstra_toward and backward_toward
//                   dijkstra and backward within a budget for a path that
//                   goes on to (comes from) a second state: states from
//                   which even the straight line to it exceeds the budget
//                   are never expanded (the budget region's ellipse)
// Ties are broken by the state's key order, so every search is
// deterministic. Searches without a goal keep their open states in a
// bucket queue (detail/bucket_queue.hpp: integer costs, every move > 0 ms),
// A* in a binary heap; both settle in (cost, state) order. Every search
// runs on state ids (state_index.hpp): the FreeSpace's index when it has
// one (the planner's, shared with its caches), else one the scratch keeps;
// its nodes are kept by id, and a state's successors and predecessors come
// from the index without a probe once the index has seen them. The caller
// owns the SearchScratch (like QueryScratch): after it has grown to the
// size of a search, a search allocates nothing.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "excov/planner/detail/bucket_queue.hpp"
#include "excov/planner/free_space.hpp"
#include "excov/planner/state_index.hpp"

namespace excov {

inline constexpr std::uint64_t kUnreachable = std::numeric_limits<std::uint64_t>::max();

// A settled state of the last search: its cost from the search's source (or
// to its goal, for a backward search), and the edge it was reached by.
struct SearchNode {
  LatticeState state;
  std::uint64_t cost = kUnreachable;
  std::uint32_t parent = kNoParent;  // the parent's node (its state id)
  PrimitiveId via{};                 // the primitive from parent to this state (to child, backward)
  std::uint32_t id = 0;              // the state's id in the index the search ran on
  bool settled = false;
  std::uint16_t stamp = 0;  // the search of its scratch that wrote it (internal)
  static constexpr std::uint32_t kNoParent = std::numeric_limits<std::uint32_t>::max();
};

class SearchScratch {
 public:
  SearchScratch() = default;
  SearchScratch(const SearchScratch&) = delete;
  SearchScratch& operator=(const SearchScratch&) = delete;
  SearchScratch(SearchScratch&&) = default;
  SearchScratch& operator=(SearchScratch&&) = default;

  // The node of `s` in the last search, or nullptr when it was never reached.
  // It asks the index that search ran on, which must still exist (find,
  // cost and path).
  [[nodiscard]] const SearchNode* find(LatticeState s) const {
    if (!index_) return nullptr;
    const std::uint32_t id = index_->find(s);
    if (id >= nodes_.size()) return nullptr;  // kNoId too
    const SearchNode& n = nodes_[id];
    return n.stamp == stamp_ ? &n : nullptr;
  }
  [[nodiscard]] std::uint64_t cost(LatticeState s) const {
    const SearchNode* n = find(s);
    return n && n->settled ? n->cost : kUnreachable;
  }
  // The same for the state with id `id` in the index the last search ran on.
  [[nodiscard]] std::uint64_t cost_of_id(std::uint32_t id) const {
    return id < nodes_.size() && nodes_[id].stamp == stamp_ && nodes_[id].settled ? nodes_[id].cost : kUnreachable;
  }
  // The primitives from the source to `s` (forward search) or from `s` to
  // the goal (backward search), in the order they are flown.
  [[nodiscard]] std::vector<PrimitiveId> path(LatticeState s) const {
    std::vector<PrimitiveId> out;
    const SearchNode* n = find(s);
    if (!n || !n->settled) return out;
    for (; n->parent != SearchNode::kNoParent; n = &nodes_[n->parent]) out.push_back(n->via);
    if (!backward_) std::reverse(out.begin(), out.end());
    return out;
  }
  // Settled nodes of the last search, in the order they were settled (their
  // state ids in the index it ran on, for node()).
  [[nodiscard]] const std::vector<std::uint32_t>& settled_order() const { return order_; }
  [[nodiscard]] const SearchNode& node(std::uint32_t i) const { return nodes_[i]; }
  [[nodiscard]] std::size_t expanded() const { return order_.size(); }
  // The index the last search ran on (nullptr before the first).
  [[nodiscard]] const StateIndex* index() const { return index_; }
  // Memory held (capacity, the scratch's own index included), bytes.
  [[nodiscard]] std::size_t bytes() const {
    return nodes_.capacity() * sizeof(SearchNode) + heap_.capacity() * sizeof(HeapItem) + buckets_.bytes() +
           order_.capacity() * sizeof(std::uint32_t) + (own_ ? own_->bytes() : 0);
  }
  // Searches without a goal keep their open states in a bucket queue when
  // the table's largest move cost is below this (a ring of that many
  // buckets); A* and tables with longer moves use the binary heap. Both
  // settle in the same order.
  static constexpr std::uint32_t kMaxBucketSpan = 1u << 16;

 private:
  template <OccupancyMap M, class Visit>
  friend void search(const FreeSpace<M>&, LatticeState, bool, std::uint64_t, SearchScratch&, Visit&&,
                     std::optional<LatticeState>, std::optional<LatticeState>);

  struct HeapItem {
    std::uint64_t key;  // cost + heuristic
    LatticeState state;
    std::uint32_t node;
    // std::push_heap keeps the largest on top: invert, with the state as tie-break.
    bool operator<(const HeapItem& o) const { return key != o.key ? key > o.key : state > o.state; }
  };
  struct BucketItem {  // the key is the bucket's
    LatticeState state;
    std::uint32_t node;
    bool operator<(const BucketItem& o) const { return state < o.state; }
  };

  // The index a search on `space` runs on: the space's, else the scratch's
  // own (made for the space's lattice).
  template <class Space>
  StateIndex& index_for(const Space& space) {
    if (StateIndex* i = space.ids()) return *i;
    if (!own_ || own_lattice_ != &space.lattice) {
      own_ = std::make_unique<StateIndex>(space.lattice);
      own_lattice_ = &space.lattice;
    }
    return *own_;
  }
  void reset(bool backward, const StateIndex* index) {
    backward_ = backward;
    index_ = index;
    heap_.clear();
    order_.clear();
    if (++stamp_ == 0) {  // wrapped: clear the stamps once
      for (auto& n : nodes_) n.stamp = 0;
      stamp_ = 1;
    }
  }
  // The node of the state with id `id` (which is s), created unreached if
  // not of this search.
  std::uint32_t node_of(std::uint32_t id, LatticeState s) {
    if (id >= nodes_.size()) nodes_.resize(std::size_t{id} + 1);  // stamp 0: of no search
    SearchNode& n = nodes_[id];
    if (n.stamp != stamp_) {
      n = SearchNode{s};
      n.id = id;
      n.stamp = stamp_;
    }
    return id;
  }

  std::vector<SearchNode> nodes_;  // by state id
  std::vector<HeapItem> heap_;
  detail::BucketQueue<BucketItem> buckets_;
  std::vector<std::uint32_t> order_;
  std::uint16_t stamp_ = 0;
  bool backward_ = false;
  const StateIndex* index_ = nullptr;  // the last search ran on its ids
  std::unique_ptr<StateIndex> own_;    // for spaces without an index
  const Lattice* own_lattice_ = nullptr;
};

// The one search loop behind dijkstra, backward and astar. `visit(node)`
// is called for each settled state in order; returning false stops. With
// `toward`, a state t reached at cost c is dropped when c + straight(t,
// toward) > max_cost. The straight-line bound is consistent (no move is
// faster than the fastest primitive), so every state kept has its exact
// cost and is settled in the same order as without the pruning.
template <OccupancyMap M, class Visit>
void search(const FreeSpace<M>& space, LatticeState source, bool backward, std::uint64_t max_cost, SearchScratch& sc,
            Visit&& visit, std::optional<LatticeState> goal, std::optional<LatticeState> toward) {
  StateIndex& index = sc.index_for(space);
  // Usability through the cache where it can hold a state's moves in a mask.
  EdgeCache* const edges = space.edges && space.edges->enabled() ? space.edges : nullptr;
  sc.reset(backward, &index);
  const Lattice& lat = space.lattice;
  if (!space.volume.contains(source.position) || source.yaw.value() >= lat.yaw_count()) return;
  const double vmax = lat.max_speed_um_per_ms(), s_um = lat.voxel_size_um();
  // A lower bound on the cost between two states: their distance at the
  // fastest primitive's speed, rounded down (and a hair below, against
  // rounding in the square root).
  auto straight = [&](VoxelKey p, VoxelKey q) -> std::uint64_t {
    const double dx = p.x - q.x, dy = p.y - q.y, dz = p.z - q.z;
    return static_cast<std::uint64_t>(std::floor(std::sqrt(dx * dx + dy * dy + dz * dz) * s_um / vmax * (1 - 1e-12)));
  };
  auto h = [&](LatticeState s) -> std::uint64_t { return goal ? straight(s.position, goal->position) : 0; };
  // The open states: by (key, state) from a bucket queue, or for A* (whose
  // keys need not rise) and very long moves from a binary heap.
  const bool buckets = !goal && lat.max_cost_ms() < SearchScratch::kMaxBucketSpan;
  if (buckets) sc.buckets_.reset(lat.max_cost_ms() + 1);
  const auto push = [&](std::uint64_t key, LatticeState t, std::uint32_t node) {
    if (buckets) return sc.buckets_.push(key, {t, node});
    sc.heap_.push_back({key, t, node});
    std::push_heap(sc.heap_.begin(), sc.heap_.end());
  };
  const auto pop = [&]() -> SearchScratch::HeapItem {
    if (buckets) {
      const auto [key, item] = sc.buckets_.pop();
      return {key, item.state, item.node};
    }
    std::pop_heap(sc.heap_.begin(), sc.heap_.end());
    const SearchScratch::HeapItem top = sc.heap_.back();
    sc.heap_.pop_back();
    return top;
  };
  const std::uint32_t n0 = sc.node_of(index.id_of(source), source);
  sc.nodes_[n0].cost = 0;
  push(h(source), source, n0);
  while (buckets ? !sc.buckets_.empty() : !sc.heap_.empty()) {
    const SearchScratch::HeapItem top = pop();
    SearchNode& n = sc.nodes_[top.node];
    if (n.settled || top.key != n.cost + h(n.state)) continue;  // a stale entry
    n.settled = true;
    sc.order_.push_back(top.node);
    const LatticeState s = n.state;
    const std::uint64_t cost = n.cost;
    if (!visit(static_cast<const SearchNode&>(n))) return;
    if (goal && s == *goal) return;
    auto pruned = [&](LatticeState t, std::uint64_t c) {
      return c > max_cost || (toward && c + straight(t.position, toward->position) > max_cost);
    };
    // `m` is t's node (node_of and the index may grow: no references held across them).
    auto relax = [&](std::uint32_t m, LatticeState t, PrimitiveId p, std::uint64_t c) {
      SearchNode& tn = sc.nodes_[m];
      if (tn.settled || c >= tn.cost) return;
      tn.cost = c;
      tn.parent = top.node;
      tn.via = p;
      push(c + h(t), t, m);
    };
    if (!backward) {
      const std::uint32_t first = lat.moves_from(s.yaw).first.value();
      auto expand = [&](std::uint32_t k) {
        const PrimitiveId p(first + k);
        const LatticeState t = lat.apply(s, p);
        const std::uint64_t c = cost + lat.primitive(p).cost_ms;
        if (!pruned(t, c)) relax(sc.node_of(index.successor(top.node, k, t), t), t, p, c);
      };
      if (edges) {
        for (std::uint32_t mask = edges->usable_moves(space, top.node, s); mask; mask &= mask - 1)
          expand(static_cast<std::uint32_t>(std::countr_zero(mask)));
      } else {
        const std::uint32_t last = lat.moves_from(s.yaw).second.value();
        for (std::uint32_t k = 0; first + k < last; ++k)
          if (space.usable_uncached(s, PrimitiveId(first + k))) expand(k);
      }
    } else {
      const auto into = lat.moves_into(s.yaw);
      for (std::uint32_t j = 0; j < into.size(); ++j) {
        const PrimitiveId p = into[j];
        const LatticeState from = lat.unapply(s, p);
        const std::uint64_t c = cost + lat.primitive(p).cost_ms;
        if (!space.volume.contains(from.position) || pruned(from, c)) continue;
        const std::uint32_t f = index.predecessor(top.node, j, from);
        const bool usable = edges ? edges->usable_move(space, f, from, p.value() - lat.moves_from(from.yaw).first.value())
                                  : space.usable_uncached(from, p);
        if (usable) relax(sc.node_of(f, from), from, p, c);
      }
    }
  }
}

// Every state reachable from `source` within `max_cost`; `visit` as above.
template <OccupancyMap M, class Visit>
void dijkstra(const FreeSpace<M>& space, LatticeState source, std::uint64_t max_cost, SearchScratch& scratch, Visit&& visit) {
  search(space, source, false, max_cost, scratch, visit, std::nullopt, std::nullopt);
}
template <OccupancyMap M>
void dijkstra(const FreeSpace<M>& space, LatticeState source, std::uint64_t max_cost, SearchScratch& scratch) {
  search(space, source, false, max_cost, scratch, [](const SearchNode&) { return true; }, std::nullopt, std::nullopt);
}

// l(s, goal) for every s within `max_cost` of the goal (reversed edges).
template <OccupancyMap M>
void backward(const FreeSpace<M>& space, LatticeState goal, std::uint64_t max_cost, SearchScratch& scratch) {
  search(space, goal, true, max_cost, scratch, [](const SearchNode&) { return true; }, std::nullopt, std::nullopt);
}

// dijkstra from `source` over the states s a path on to `toward` within
// `budget` could pass: l(source, s) exact for every s with
// l(source, s) + straight(s, toward) <= budget, in the same settled order.
template <OccupancyMap M>
void dijkstra_toward(const FreeSpace<M>& space, LatticeState source, LatticeState toward, std::uint64_t budget,
                     SearchScratch& scratch) {
  search(space, source, false, budget, scratch, [](const SearchNode&) { return true; }, std::nullopt, toward);
}
// backward from `goal` the same way: l(s, goal) exact for every s with
// straight(from, s) + l(s, goal) <= budget.
template <OccupancyMap M>
void backward_toward(const FreeSpace<M>& space, LatticeState goal, LatticeState from, std::uint64_t budget,
                     SearchScratch& scratch) {
  search(space, goal, true, budget, scratch, [](const SearchNode&) { return true; }, std::nullopt, from);
}

// The cost of a cheapest path from `source` to `goal`, or kUnreachable;
// scratch.path(goal) gives its primitives.
template <OccupancyMap M>
std::uint64_t astar(const FreeSpace<M>& space, LatticeState source, LatticeState goal, SearchScratch& scratch,
                    std::uint64_t max_cost = kUnreachable - 1) {
  search(space, source, false, max_cost, scratch, [](const SearchNode&) { return true; }, goal, std::nullopt);
  return scratch.cost(goal);
}

}  // namespace excov
