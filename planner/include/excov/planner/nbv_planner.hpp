// A receding-horizon next-best-view planner in the style of NBVP (Bircher,
// Kamel, Alexis, Oleynikova, Siegwart, "Receding Horizon Next-Best-View
// Planner for 3D Exploration", ICRA 2016): an exploration planner beside
// the paper's three, for comparison. It is our re-implementation of NBVP's
// idea on our lattice and our I(s), not NBVP's code; it keeps the planner
// contract (planner.hpp).
//
// Every call to next() plans afresh from the current state a (the root):
//  1. Best branch seeding (NBVP's): when the MAV flew the first edge of the
//     last best branch, the rest of that branch is inserted first, edge by
//     edge, as far as its edges are still usable; so the planner keeps
//     heading where it was going instead of oscillating between branches of
//     similar value.
//  2. RRT-like growth on the lattice: draw a point uniformly in the flight
//     volume, take the tree node nearest to it (squared Euclidean distance
//     of positions, ties to the earlier node) that has moves left to try,
//     and try one of its yaw's primitives at random. The edge joins the tree
//     when it is usable (FreeSpace: swath known free, end in the volume, the
//     body at a free) and its end is no state of the tree yet. Each (node,
//     primitive) pair is tried once, so the growth ends by itself when the
//     tree holds every state it can reach, and "nearest" gives RRT's
//     Voronoi bias: the tree grows outwards, towards the unexplored volume,
//     rather than thickening around a.
//  3. Score of a node s: score(parent) + I(s) exp(-lambda l(a -> s)), l the
//     tree path's cost in seconds (the table's integer milliseconds); the
//     root scores 0 (the MAV has just looked from there). A node's score is
//     the value of the branch that ends there. A state the MAV has looked
//     from before gains 0 too, as the paper's planners skip such goals
//     (GoalOptions::looked_from); NBVP does not. What a look left unknown,
//     the same look leaves unknown again, and without the rule the tree
//     sends the MAV back to it: on the FR-079 scan nbv turned in place
//     between two yaws from step 336 to the step limit, both keeping I(s) >
//     0 (docs/runtime.md).
//  4. The tree grows to `tree_nodes` states besides the root (seeded ones
//     included); while no node scores above `min_gain`, on to at most
//     `max_tree_nodes` (NBVP's initial and cut-off iterations).
//  5. The first edge of the branch to the best-scoring node (ties to the
//     earlier node) is flown; the rest is kept for step 1.
// It stops (nothing, with StopReason::kNoBranch) when even the largest tree has no
// node scoring above min_gain. Like NBVP it has no global fallback: when the
// unexplored space is farther than the tree reaches, the exploration ends
// there (ExplorationPlanner instead searches every reachable state for a
// goal); that difference is what the comparison measures.
//
// Deterministic: the project's splitmix64 seeded by seed + replan count, and
// no unordered container decides anything. Standard library only: it runs
// on the flight computer. The tree, its index and the try marks are sized
// once; the caches (NbvOptions::caches) grow with what the MAV has seen.
//
// The caches (planner_caches.hpp, as ExplorationPlanner's) keep I(s) and
// edge usability between replans, where consecutive trees hold many of the
// same states. The trees are the same with them as without. (The bound on
// I(s) does not help here: every node's I(s) enters its branch's score, and
// the bound is almost never 0, since unknown space behind walls counts.)
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "excov/planner/detail/split_mix.hpp"
#include "excov/planner/gain_view.hpp"
#include "excov/planner/planner.hpp"

namespace excov {

struct NbvOptions {
  // The discount per second of flight along the branch; 0.25, the paper's
  // planners' default, so that the four planners weigh distance alike.
  double lambda_per_s = 0.25;
  // States a tree holds besides the root before its best branch is taken.
  // A reference-table move is a short step or a turn in place, much shorter
  // than NBVP's 1 m edges, and a position holds 16 states (yaws): 60 states
  // reach about the depth camera's range (the sampling's Voronoi bias
  // stretches the tree; docs/runtime.md, "nbv").
  std::uint32_t tree_nodes = 60;
  // When no node of the tree scores above min_gain, it grows on to this
  // many before the planner gives up (NBVP's cut-off): ten times the
  // horizon, so that a dead end of a few metres is looked past.
  std::uint32_t max_tree_nodes = 600;
  // A branch is worth flying when its score exceeds this (NBVP's g_zero).
  std::uint32_t min_gain = 0;
  std::uint64_t seed = 1;
  KeyBox volume = kKeyRange;  // the flight volume: states outside are unreachable
  // Keep I(s) and edge usability between replans (exact when every change
  // of the map is a scan passed to observe(), or a box to map_changed()).
  bool caches = true;
};

// A state of the last tree.
struct NbvNode {
  static constexpr std::uint32_t kNoParent = std::numeric_limits<std::uint32_t>::max();
  LatticeState state;
  std::uint32_t parent = kNoParent;  // node index; kNoParent for the root
  PrimitiveId via{};                 // the primitive from the parent to this state
  std::uint64_t cost_ms = 0;         // l(root -> state) along the tree
  std::uint32_t gain = 0;            // I(state) (0 for the root, or when the query failed)
  double score = 0;                  // the branch's: parent's + gain exp(-lambda cost)
};

class NbvPlanner : public PlannerCore {
 public:
  NbvPlanner(const Lattice& lattice, NbvOptions options);

  // The first edge of the best branch of a new tree from `state`, or
  // nothing: the exploration is over (stop() says why). Its timings put the
  // tree's time in goal_ms and total_ms, solver "nbv"; observe() records
  // the faces observed as for every planner (NBVP does not use them).
  template <OccupancyMap M>
  std::optional<PrimitiveId> next(const M& map, LatticeState state);

  [[nodiscard]] std::size_t scratch_bytes() const {
    return core_bytes() + tree_.capacity() * sizeof(NbvNode) + (node_of_id_.capacity() + tree_ids_.capacity()) * sizeof(std::uint32_t) +
           tried_.capacity() + untried_.capacity() * sizeof(std::uint16_t) + branch_.capacity() * sizeof(PrimitiveId);
  }
  // Over all replans: I(s) evaluated, and taken from the cache.
  [[nodiscard]] std::size_t gain_queries_total() const { return gain_queries_; }
  [[nodiscard]] std::size_t gain_lookups_total() const { return gain_lookups_; }
  [[nodiscard]] GainWork gain_work() const { return {gain_queries_, gain_lookups_, 0}; }
  // The moves of the best branch of the last tree, from its root; its end.
  [[nodiscard]] const std::vector<PrimitiveId>& path() const { return branch_; }
  [[nodiscard]] std::optional<LatticeState> goal() const {
    return branch_.empty() ? std::nullopt : std::optional<LatticeState>(tree_[best_].state);
  }
  [[nodiscard]] const ReplanTrace* trace_if_any() const { return nullptr; }
  // The last tree (node 0 is the root; a parent precedes its children).
  [[nodiscard]] const std::vector<NbvNode>& tree() const { return tree_; }
  // The best node of the last tree (0 when none scored above min_gain).
  [[nodiscard]] std::uint32_t best() const { return best_; }
  // The branch to it from the root, in flight order (empty: stopped).
  [[nodiscard]] const std::vector<PrimitiveId>& branch() const { return branch_; }
  // The last tree holds every state it could reach (no move left to try).
  [[nodiscard]] bool exhausted() const { return exhausted_; }

 private:
  // Enters tree node `node`, whose state has id `id` in caches_.index.
  void index(std::uint32_t node, std::uint32_t id);
  void reset(LatticeState root);
  // Marks move k of `node` tried (k indexes its yaw's primitives).
  void mark_tried(std::uint32_t node, std::uint32_t k) {
    tried_[static_cast<std::size_t>(node) * moves_per_yaw_ + k] = 1;
    --untried_[node];
  }
  // I(t) for a new node (through GainView: inside the flight volume), through the caches when on.
  template <OccupancyMap M>
  std::uint32_t gain_of(const M& map, std::uint32_t id, LatticeState t);
  // Tries edge `p` (move k of its yaw) from `node`; true when it joined.
  template <OccupancyMap M>
  bool try_edge(const FreeSpace<M>& space, std::uint32_t node, std::uint32_t k);
  // One RRT step; false when no node has a move left to try.
  template <OccupancyMap M>
  bool grow_once(const FreeSpace<M>& space, detail::SplitMix64& rng);

  NbvOptions options_;
  std::uint32_t capacity_ = 0;       // most nodes a tree holds, root included
  std::uint32_t moves_per_yaw_ = 0;  // most primitives any yaw has
  std::size_t gain_queries_ = 0, gain_lookups_ = 0;
  std::vector<NbvNode> tree_;
  std::vector<std::uint32_t> node_of_id_;  // by state id (caches_.index): its tree node, kNoParent when not in the tree
  std::vector<std::uint32_t> tree_ids_;    // by tree node: its state's id
  std::vector<std::uint8_t> tried_;   // node * moves_per_yaw_ + k
  std::vector<std::uint16_t> untried_;
  std::vector<PrimitiveId> branch_;
  std::optional<LatticeState> expected_;  // where the last first edge leads
  std::uint32_t best_ = 0;
  bool exhausted_ = false;
};

// ---------------------------------------------------------------------------

inline NbvPlanner::NbvPlanner(const Lattice& lattice, NbvOptions options)
    : PlannerCore(lattice, options.volume), options_(options) {
  options_.max_tree_nodes = std::max(options_.max_tree_nodes, options_.tree_nodes);
  capacity_ = options_.max_tree_nodes + 1;
  for (std::size_t y = 0; y < lattice.yaw_count(); ++y) {
    const auto [first, last] = lattice.moves_from(YawBin(static_cast<std::uint16_t>(y)));
    moves_per_yaw_ = std::max(moves_per_yaw_, last.value() - first.value());
  }
  tree_.reserve(capacity_);
  tree_ids_.reserve(capacity_);
  tried_.reserve(static_cast<std::size_t>(capacity_) * moves_per_yaw_);
  untried_.reserve(capacity_);
  branch_.reserve(capacity_);
}

inline void NbvPlanner::index(std::uint32_t node, std::uint32_t id) {
  if (id >= node_of_id_.size()) node_of_id_.resize(std::max<std::size_t>(std::size_t{id} + 1, caches_.index.size()), NbvNode::kNoParent);
  node_of_id_[id] = node;
  tree_ids_.push_back(id);
}

inline void NbvPlanner::reset(LatticeState root) {
  for (const std::uint32_t id : tree_ids_) node_of_id_[id] = NbvNode::kNoParent;  // the last tree's
  tree_ids_.clear();
  tree_.clear();
  tried_.clear();
  untried_.clear();
  tree_.push_back({root});
  tried_.resize(moves_per_yaw_, 0);
  const auto [first, last] = lattice_.moves_from(root.yaw);
  untried_.push_back(static_cast<std::uint16_t>(last.value() - first.value()));
  index(0, caches_.index.id_of(root));
}

template <OccupancyMap M>
std::uint32_t NbvPlanner::gain_of(const M& map, std::uint32_t id, LatticeState t) {
  if (options_.caches) {
    if (const auto cached = caches_.gains.find(id); cached && cached->exact) {
      ++gain_lookups_;
      return cached->value;
    }
  }
  ++gain_queries_;
  const auto gain = information_gain(map, lattice_.tables(), t, queries_);
  if (!gain) return 0;  // a frustum leaving the map's key range: nothing to learn there
  if (options_.caches) caches_.gains.store(id, gain.value());
  return gain.value();
}

template <OccupancyMap M>
bool NbvPlanner::try_edge(const FreeSpace<M>& space, std::uint32_t node, std::uint32_t k) {
  mark_tried(node, k);
  const LatticeState s = tree_[node].state;
  const PrimitiveId p(lattice_.moves_from(s.yaw).first.value() + k);
  if (!space.usable_move(tree_ids_[node], s, k)) return false;
  const LatticeState t = lattice_.apply(s, p);
  const std::uint32_t tid = caches_.index.successor(tree_ids_[node], k, t);  // no probe once the index has been here
  if (tid < node_of_id_.size() && node_of_id_[tid] != NbvNode::kNoParent) return false;
  NbvNode n{t, node, p, tree_[node].cost_ms + lattice_.primitive(p).cost_ms};
  n.gain = looked_.contains(tid) ? 0 : gain_of(GainView<M>{space.map, space.volume}, tid, t);
  n.score = tree_[node].score + n.gain * std::exp(-options_.lambda_per_s * static_cast<double>(n.cost_ms) / 1000.0);
  const auto id = static_cast<std::uint32_t>(tree_.size());
  tree_.push_back(n);
  tried_.resize(tried_.size() + moves_per_yaw_, 0);  // within the reserved capacity
  const auto [first, last] = lattice_.moves_from(t.yaw);
  untried_.push_back(static_cast<std::uint16_t>(last.value() - first.value()));
  index(id, tid);
  return true;
}

template <OccupancyMap M>
bool NbvPlanner::grow_once(const FreeSpace<M>& space, detail::SplitMix64& rng) {
  const KeyBox& v = options_.volume;
  auto coord = [&](std::int32_t lo, std::int32_t hi) {
    return static_cast<std::int64_t>(lo) + static_cast<std::int64_t>(rng.below(static_cast<std::uint64_t>(hi - lo) + 1));
  };
  const std::int64_t qx = coord(v.min.x, v.max.x), qy = coord(v.min.y, v.max.y), qz = coord(v.min.z, v.max.z);
  std::uint32_t nearest = NbvNode::kNoParent;
  std::int64_t best = std::numeric_limits<std::int64_t>::max();
  for (std::uint32_t i = 0; i < tree_.size(); ++i) {
    if (!untried_[i]) continue;
    const VoxelKey& p = tree_[i].state.position;
    const std::int64_t dx = p.x - qx, dy = p.y - qy, dz = p.z - qz, d = dx * dx + dy * dy + dz * dz;
    if (d < best) {
      best = d;
      nearest = i;
    }
  }
  if (nearest == NbvNode::kNoParent) return false;
  // The r-th move of the node's yaw not tried yet.
  auto r = rng.below(untried_[nearest]);
  const std::uint8_t* tried = &tried_[static_cast<std::size_t>(nearest) * moves_per_yaw_];
  std::uint32_t k = 0;
  for (;; ++k)
    if (!tried[k] && r-- == 0) break;
  (void)try_edge(space, nearest, k);
  return true;
}

template <OccupancyMap M>
std::optional<PrimitiveId> NbvPlanner::next(const M& map, LatticeState state) {
  if (!accepts(state, options_.volume)) return std::nullopt;
  const auto t0 = std::chrono::steady_clock::now();
  const FreeSpace<M> space{map,
                           options_.volume,
                           lattice_,
                           body_needs_exemption(map, lattice_, state.position),
                           state.position,
                           options_.caches ? &caches_.edges : nullptr,
                           &caches_.index};
  detail::SplitMix64 rng{options_.seed + replans_};
  ++replans_;
  looked_.insert(state);  // the caller has just scanned from here
  reset(state);
  // 1. The rest of the last best branch, when the MAV flew its first edge.
  if (expected_ && *expected_ == state) {
    std::uint32_t at = 0;
    for (std::size_t i = 1; i < branch_.size(); ++i) {
      const PrimitiveId p = branch_[i];
      if (lattice_.primitive(p).start_yaw != tree_[at].state.yaw.value()) break;
      const std::uint32_t k = p.value() - lattice_.moves_from(tree_[at].state.yaw).first.value();
      if (tried_[static_cast<std::size_t>(at) * moves_per_yaw_ + k] || !try_edge(space, at, k)) break;
      at = static_cast<std::uint32_t>(tree_.size() - 1);
    }
  }
  // 2-4. Grow until the horizon is reached with a branch worth flying, or
  // the largest tree is, or nothing is left to try.
  best_ = 0;
  for (std::uint32_t i = 1; i < tree_.size(); ++i)
    if (tree_[i].score > tree_[best_].score) best_ = i;
  exhausted_ = false;
  auto worth = [&] { return best_ != 0 && tree_[best_].score > options_.min_gain; };
  while (tree_.size() - 1 < options_.max_tree_nodes && (tree_.size() - 1 < options_.tree_nodes || !worth())) {
    const std::size_t before = tree_.size();
    if (!grow_once(space, rng)) {
      exhausted_ = true;
      break;
    }
    if (tree_.size() != before && tree_.back().score > tree_[best_].score) best_ = static_cast<std::uint32_t>(before);
  }
  // 5. The branch to the best node; fly its first edge.
  branch_.clear();
  expected_.reset();
  ReplanTiming timing;
  timing.solver = "nbv";
  if (worth()) {
    for (std::uint32_t n = best_; n != 0; n = tree_[n].parent) branch_.push_back(tree_[n].via);
    std::reverse(branch_.begin(), branch_.end());
    expected_ = lattice_.apply(state, branch_.front());
  } else {
    best_ = 0;
    stop_with(StopReason::kNoBranch, "no branch of the tree (" + std::to_string(tree_.size() - 1) + " states" +
                                         (exhausted_ ? ", every state it could reach" : ", the most max_tree_nodes allows") +
                                         ") has a gain above " + std::to_string(options_.min_gain));
  }
  timing.goal_ms = timing.total_ms = detail::ms_since(t0);
  timings_.push_back(timing);
  if (branch_.empty()) return std::nullopt;
  return branch_.front();
}

}  // namespace excov
