// Goal selection by a tour (the `tour` planner; ours, beyond the paper): all
// that is left to do, in one order, instead of the best single goal.
//  - Exploration goals: frontier candidates (goal_selection.hpp's test)
//    grouped into clusters (cubes of TourGoalOptions::cluster_voxels), each
//    with the viewpoint of most I(s) in it, evaluated lazily against the
//    cluster's best (the gain cache and the bound on I(s) as U1 uses them).
//    When no frontier cluster is left, the far goal (the coverage planner's:
//    the state of best U1 among all reachable states) stands in for them.
//  - Coverage goals: reachable states sampled as the finishing phase does,
//    those seeing at least min_faces unobserved good faces (C(s|S)),
//    grouped the same way, the best C(s|S) of each cluster its viewpoint;
//    last tour's coverage viewpoints are evaluated again first, so a goal
//    stays while it still sees enough. They join the tour while exploring
//    too (cover_while_exploring): left for the end, the faces exploration
//    passed by cost a second crossing of the building (docs/benchmarks.md,
//    "The tour planner", has the variants measured).
//  - The order: an open tour from the MAV's state over every goal
//    (tour.hpp), costs from the MAV by the lattice search (exact), between
//    goals by a coarse search over the reachable free space (cubes of two
//    lattice steps, the straight-line time at the fastest move's speed
//    between neighbours). Warm-started from the last replan's order, by
//    cluster: the order changes where the goals did.
// The first goal of the tour is the one to fly to now. Deterministic for a
// map, state, seed and memory; standard library only.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <queue>
#include <unordered_map>
#include <vector>

#include "excov/planner/goal_selection.hpp"
#include "excov/planner/tour.hpp"

namespace excov {

struct TourGoalOptions {
  std::int32_t cluster_voxels = 20;  // the cubes goals are grouped in (2 m at 0.1 m voxels)
  // Coverage goals join the tour while exploration goals are left too; off:
  // only once none is (the coverage paths still see faces on the way).
  bool cover_while_exploring = true;
  // An exploration cluster's viewpoint must see more than this many
  // unknown voxels (and more than GoalOptions::min_gain).
  std::uint32_t explore_min_gain = 50;
  // And at least this fraction of the best cluster's I(s): early on the
  // tour runs over the big views, later over the small ones too.
  double explore_fraction = 0.25;
  std::uint32_t coverage_samples = 200;
  std::uint32_t min_faces = 50;  // a coverage goal sees at least this many unobserved good faces
  bool far_goals = true;
  std::uint32_t far_min_gain = 50;
  TourOptions tour{.seed = 1, .iterations = 100, .time_limit_ms = 0, .exact_max_nodes = 12};
};

enum class TourGoalKind : std::uint8_t { kExplore, kCover };

struct TourGoal {
  LatticeState state;
  TourGoalKind kind;
  std::uint32_t value;    // I(s) or C(s|S)
  std::uint64_t cost_ms;  // from the MAV, by the lattice search
  std::uint64_t cluster;  // the cluster's key (its cube and kind)
};

// What a tour keeps between replans: the last order, by cluster key, and
// the coverage goals' viewpoints, evaluated again before new samples so
// that a goal stays in the tour while it still sees enough.
struct TourMemory {
  std::vector<std::uint64_t> order;
  std::vector<LatticeState> cover;
};

struct TourChoice {
  GoalChoice choice;              // the first goal (goal_selection.hpp's fields; gain: its I or C)
  TourGoalKind kind = TourGoalKind::kExplore;
  std::vector<TourGoal> goals;    // every goal, in tour order
  double tour_ms = 0;             // the tour's cost, coarse between goals
  double order_ms = 0;            // the time spent ordering (coarse searches and the tour)
};

namespace detail {

inline std::int64_t floor_div(std::int64_t a, std::int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// A cube's key: 20 bits a coordinate, one bit the kind.
inline std::uint64_t cluster_key(VoxelKey p, std::int32_t size, TourGoalKind kind) {
  const auto c = [&](std::int32_t v) { return static_cast<std::uint64_t>(floor_div(v, size) & 0xfffff); };
  return c(p.x) << 41 | c(p.y) << 21 | c(p.z) << 1 | static_cast<std::uint64_t>(kind);
}

// Coarse flight times between goals: Dijkstra over the cubes of two lattice
// steps that hold a reachable state, 26 neighbours, each step the
// straight-line time between cube centres at the fastest move's speed.
class CoarseDistances {
 public:
  CoarseDistances(const SearchScratch& settled, const Lattice& lat) {
    cell_ = 2 * std::max<std::int32_t>(1, static_cast<std::int32_t>(lat.tables().metadata().lattice_spacing_voxels));
    ms_per_voxel_ = static_cast<double>(lat.voxel_size_um()) / std::max(1e-9, lat.max_speed_um_per_ms());
    for (const std::uint32_t n : settled.settled_order()) {
      const VoxelKey c = cube(settled.node(n).state.position);
      if (ids_.emplace(pack(c), static_cast<std::uint32_t>(cubes_.size())).second) cubes_.push_back(c);
    }
    // The graph once, as lists (each search then touches no hash table).
    first_.assign(cubes_.size() + 1, 0);
    for (std::uint32_t i = 0; i < cubes_.size(); ++i) {
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            if (!dx && !dy && !dz) continue;
            const auto nb = ids_.find(pack(cubes_[i] + VoxelKey{dx, dy, dz}));
            if (nb == ids_.end()) continue;
            edges_.push_back({nb->second, std::sqrt(static_cast<double>(dx * dx + dy * dy + dz * dz)) * cell_ * ms_per_voxel_});
          }
      first_[i + 1] = static_cast<std::uint32_t>(edges_.size());
    }
  }
  // The cube of `p`, or kNone when no reachable state is in it.
  static constexpr std::uint32_t kNone = ~std::uint32_t{0};
  [[nodiscard]] std::uint32_t cube_of(VoxelKey p) const {
    const auto it = ids_.find(pack(cube(p)));
    return it == ids_.end() ? kNone : it->second;
  }
  // Times from the cube of `from` to every cube (+inf: not connected); with
  // `targets` (cube_of's answers), exact for those, the search stopping once
  // it has settled them all.
  [[nodiscard]] std::vector<double> from(VoxelKey p, const std::vector<std::uint32_t>& targets = {}) const {
    std::vector<double> d(cubes_.size(), TourProblem::kNoEdge);
    const std::uint32_t start = cube_of(p);
    if (start == kNone) return d;
    std::vector<std::uint8_t> wanted;
    std::size_t left = 0;
    if (!targets.empty()) {
      wanted.assign(cubes_.size(), 0);
      for (const std::uint32_t t : targets)
        if (t != kNone && !wanted[t]) wanted[t] = 1, ++left;
    }
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
    d[start] = 0;
    q.push({0, start});
    while (!q.empty()) {
      const auto [c, i] = q.top();
      q.pop();
      if (c > d[i]) continue;
      if (!wanted.empty() && wanted[i] && (wanted[i] = 0, --left == 0)) break;
      for (std::uint32_t e = first_[i]; e < first_[i + 1]; ++e) {
        const double to = c + edges_[e].ms;
        if (to < d[edges_[e].to]) d[edges_[e].to] = to, q.push({to, edges_[e].to});
      }
    }
    return d;
  }
  [[nodiscard]] double at(const std::vector<double>& d, std::uint32_t cube) const {
    return cube == kNone ? TourProblem::kNoEdge : d[cube];
  }

 private:
  struct Edge {
    std::uint32_t to;
    double ms;
  };
  [[nodiscard]] VoxelKey cube(VoxelKey p) const {
    return {static_cast<std::int32_t>(floor_div(p.x, cell_)), static_cast<std::int32_t>(floor_div(p.y, cell_)),
            static_cast<std::int32_t>(floor_div(p.z, cell_))};
  }
  static std::uint64_t pack(VoxelKey c) {
    return static_cast<std::uint64_t>(c.x & 0xfffff) << 40 | static_cast<std::uint64_t>(c.y & 0xfffff) << 20 |
           static_cast<std::uint64_t>(c.z & 0xfffff);
  }
  std::int32_t cell_ = 4;
  double ms_per_voxel_ = 1;
  std::unordered_map<std::uint64_t, std::uint32_t> ids_;
  std::vector<VoxelKey> cubes_;
  std::vector<std::uint32_t> first_;  // cube i's edges: edges_[first_[i], first_[i + 1])
  std::vector<Edge> edges_;
};

}  // namespace detail

// The tour's goals and their order from `a` (see the top of this file).
// `search` is left holding the full search from `a` (paths to every goal);
// `far_search` is scratch for the far goal's own search.
template <OccupancyMap M>
TourChoice select_tour_goal(const FreeSpace<M>& space, LatticeState a, const GoalOptions& o, const TourGoalOptions& to,
                            std::uint64_t seed, TourMemory& memory, SearchScratch& search, SearchScratch& far_search,
                            QueryScratch& queries) {
  TourChoice out;
  GoalChoice& work = out.choice;
  const Tables& t = space.lattice.tables();
  const GainView<M> view{space.map, space.volume};
  const std::int32_t reach = candidate_reach(space.lattice);
  const bool gains_by_id = o.gains && space.ids() == &o.gains->index();
  const bool looked_by_id = o.looked_from && space.ids() == &o.looked_from->index();
  const auto looked = [&](const SearchNode& n) {
    return o.looked_from && (looked_by_id ? o.looked_from->contains(n.id) : o.looked_from->contains(n.state));
  };
  // Frontier candidates by cluster, in settle order.
  std::map<std::uint64_t, std::vector<std::uint32_t>> explore;  // cluster -> node indices
  std::vector<std::uint8_t> cells;
  std::optional<VoxelKey> last_pos;
  bool last_near = false;
  dijkstra(space, a, o.max_cost_ms, search, [&](const SearchNode& n) {
    ++work.states_settled;
    if (n.parent == SearchNode::kNoParent) return true;
    if (!last_pos || *last_pos != n.state.position) {
      last_pos = n.state.position;
      last_near = o.frontier ? o.frontier->near(space.map, n.state.position, reach, space.volume)
                             : near_frontier(space.map, n.state.position, reach, space.volume, cells);
    }
    if (!last_near || looked(n)) return true;
    ++work.candidates_seen;
    explore[detail::cluster_key(n.state.position, to.cluster_voxels, TourGoalKind::kExplore)].push_back(n.id);
    return true;
  });
  work.search_complete = true;
  const auto node_of = [&](std::uint32_t id) -> const SearchNode& { return search.node(id); };
  std::vector<TourGoal> goals;
  // Each cluster's best I(s) (ties: the state settled first): its
  // candidates by their bound, best first, walked while the bound can
  // still beat the best so far. The bounds only skip work, so the caches
  // change no choice.
  for (const auto& [key, ids] : explore) {
    struct Cand {
      std::uint32_t bound, id, order;
      bool exact;  // the bound is the cache's exact I(s)
    };
    std::vector<Cand> cs;
    for (std::uint32_t k = 0; k < ids.size(); ++k) {
      const SearchNode& n = node_of(ids[k]);
      const std::optional<GainCache::Known> cached =
          !o.gains ? std::nullopt : gains_by_id ? o.gains->find(n.id) : o.gains->find(n.state);
      const bool exact = cached && cached->exact;
      std::uint32_t bound = cached ? cached->value : static_cast<std::uint32_t>(t.max_frustum_voxels());
      if (!exact && o.bound && detail::frustum_in_range(view, t, n.state))
        bound = std::min(bound, o.bound->upper_bound(view, n.state));
      cs.push_back({bound, ids[k], k, exact});
    }
    std::stable_sort(cs.begin(), cs.end(), [](const Cand& x, const Cand& y) { return x.bound > y.bound; });
    std::uint32_t best = std::max(o.min_gain, to.explore_min_gain);  // a goal needs I(s) above both
    std::optional<Cand> best_c;
    // Whether `gain` at settle index `order` beats the best so far.
    const auto beats = [&](std::uint32_t gain, std::uint32_t order) {
      return gain > best || (best_c && gain == best && order < best_c->order);
    };
    for (const Cand& c : cs) {
      if (!beats(c.bound, c.order)) {
        ++work.gain_skipped;
        continue;
      }
      const SearchNode& n = node_of(c.id);
      std::uint32_t gain = 0;
      if (c.exact) {  // each state is in one cluster: nothing stored it since
        ++work.gain_lookups;
        gain = c.bound;
      } else {
        // Only a value that beats the best matters: a tie wins for a state settled first.
        const std::uint32_t floor = best_c && c.order < best_c->order && best > 0 ? best - 1 : best;
        const Result<std::uint32_t> g =
            o.labels ? o.labels->gain_above(view, n.state, floor, queries) : information_gain_above(view, t, n.state, floor, queries);
        ++work.gain_queries;
        if (!g) continue;
        const bool exact = g.value() > floor || g.value() == 0;
        if (o.gains) {
          if (gains_by_id) exact ? o.gains->store(n.id, g.value()) : o.gains->store_at_most(n.id, g.value());
          else exact ? o.gains->store(n.state, g.value()) : o.gains->store_at_most(n.state, g.value());
        }
        if (!exact) {
          ++work.gain_floored;
          continue;
        }
        gain = g.value();
      }
      if (beats(gain, c.order)) best = gain, best_c = c;
    }
    if (best_c) goals.push_back({node_of(best_c->id).state, TourGoalKind::kExplore, best, node_of(best_c->id).cost, key});
  }
  if (to.explore_fraction > 0 && !goals.empty()) {
    std::uint32_t top = 0;
    for (const auto& g : goals) top = std::max(top, g.value);
    const double keep = to.explore_fraction * top;
    std::erase_if(goals, [&](const TourGoal& g) { return g.value < keep; });
  }
  // The far goal, when no frontier cluster is left: its own search.
  if (goals.empty() && to.far_goals) {
    GoalOptions fo = o;
    fo.frontier_candidates = false;
    fo.min_gain = std::max(o.min_gain, to.far_min_gain);
    if (fo.far_bound) fo.bound = fo.far_bound;
    const GoalChoice f = select_goal(space, a, fo, far_search, queries);
    work.gain_queries += f.gain_queries, work.gain_lookups += f.gain_lookups, work.gain_skipped += f.gain_skipped;
    work.gain_floored += f.gain_floored;
    if (f.goal)
      goals.push_back({*f.goal, TourGoalKind::kExplore, f.gain, f.cost_ms,
                       detail::cluster_key(f.goal->position, to.cluster_voxels, TourGoalKind::kExplore)});
  }
  // Coverage goals: sampled reachable states, the best C(s|S) a cluster.
  if (goals.empty() || to.cover_while_exploring) {
    const std::vector<std::uint32_t>& order = search.settled_order();
    std::vector<std::uint32_t> pool;
    for (std::uint32_t k = 0; k < order.size(); ++k) {
      const SearchNode& n = search.node(order[k]);
      if (n.parent != SearchNode::kNoParent && !looked(n)) pool.push_back(k);
    }
    detail::sample_without_replacement(pool, to.coverage_samples, seed);
    std::sort(pool.begin(), pool.end());
    // The remembered viewpoints first: a sample replaces one only when it
    // sees more.
    std::vector<const SearchNode*> views;
    for (const LatticeState& s : memory.cover)
      if (const SearchNode* n = search.find(s); n && n->parent != SearchNode::kNoParent && !looked(*n)) views.push_back(n);
    for (const std::uint32_t k : pool) views.push_back(&search.node(order[k]));
    std::map<std::uint64_t, TourGoal> best;
    for (const SearchNode* v : views) {
      const SearchNode& n = *v;
      const auto c = coverage_gain(space.map, t, n.state, queries);
      ++work.gain_queries;
      if (!c || c.value() < std::max(1u, to.min_faces)) continue;
      const std::uint64_t key = detail::cluster_key(n.state.position, to.cluster_voxels, TourGoalKind::kCover);
      const auto it = best.find(key);
      if (it == best.end() || c.value() > it->second.value) best[key] = {n.state, TourGoalKind::kCover, c.value(), n.cost, key};
    }
    for (const auto& [key, g] : best) goals.push_back(g);
  }
  if (goals.empty()) return out;
  // The order: from the MAV, exact; between goals, coarse.
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint32_t n = static_cast<std::uint32_t>(goals.size()) + 1;
  TourProblem tp;
  tp.size = n;
  tp.start = 0;
  tp.cost.assign(std::size_t{n} * n, TourProblem::kNoEdge);
  const detail::CoarseDistances coarse(search, space.lattice);
  std::vector<std::uint32_t> cubes;
  for (const TourGoal& g : goals) cubes.push_back(coarse.cube_of(g.state.position));
  for (std::uint32_t i = 1; i < n; ++i) {
    tp.cost[i] = static_cast<double>(goals[i - 1].cost_ms);
    const auto d = coarse.from(goals[i - 1].state.position, cubes);
    for (std::uint32_t j = 1; j < n; ++j)
      if (j != i) tp.cost[std::size_t{i} * n + j] = coarse.at(d, cubes[j - 1]);
  }
  std::vector<std::uint32_t> warm;
  {
    std::unordered_map<std::uint64_t, std::uint32_t> node_of_cluster;
    for (std::uint32_t i = 1; i < n; ++i) node_of_cluster.emplace(goals[i - 1].cluster, i);
    for (const auto key : memory.order)
      if (const auto it = node_of_cluster.find(key); it != node_of_cluster.end()) warm.push_back(it->second);
  }
  TourOptions tour = to.tour;
  tour.seed = seed;
  TourRoute r = solve_tour(tp, tour, warm);
  if (r.nodes.empty()) {  // goals the coarse search does not join (it sees only reachable cubes): nearest first
    r.nodes.push_back(0);
    std::vector<std::uint32_t> rest(n - 1);
    for (std::uint32_t i = 1; i < n; ++i) rest[i - 1] = i;
    std::stable_sort(rest.begin(), rest.end(), [&](std::uint32_t x, std::uint32_t y) { return goals[x - 1].cost_ms < goals[y - 1].cost_ms; });
    r.nodes.insert(r.nodes.end(), rest.begin(), rest.end());
    r.cost = 0;
  }
  memory.order.clear();
  memory.cover.clear();
  for (std::size_t k = 1; k < r.nodes.size(); ++k) {
    const TourGoal& g = goals[r.nodes[k] - 1];
    out.goals.push_back(g);
    memory.order.push_back(g.cluster);
    if (g.kind == TourGoalKind::kCover) memory.cover.push_back(g.state);
  }
  out.tour_ms = r.cost;
  out.order_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const TourGoal& first = out.goals.front();
  work.goal = first.state;
  work.gain = first.value;
  work.cost_ms = first.cost_ms;
  work.utility = first.value;
  out.kind = first.kind;
  return out;
}

}  // namespace excov
