// Goal selection, the paper's U1: the next exploration goal is the candidate
// state s maximising U1(s) = I(s) * exp(-lambda * l_min(a, s)), l in seconds
// from the current state a along the lattice (known free space only).
//
// Candidates: reachable states within one lattice step of a frontier voxel
// (a known-free voxel with an unknown face neighbour inside the flight
// volume), every yaw. The MAV can stand only where its whole body is known
// free, so a frontier voxel is never closer to a reachable position than
// the body's half extent: "within one lattice step" is measured from the
// body, i.e. no coordinate of the frontier voxel differs from the
// position's by more than (body half extent + lattice spacing) voxels
// (`candidate_reach`). The current state a itself is no candidate: the MAV
// has just looked from there; nor, optionally, is any state it has looked
// from before (GoalOptions::looked_from). With GoalOptions::frontier_candidates
// off, every other reachable state is a candidate (far goals: states that
// see unknown space from afar, through a gap the body does not pass).
//
// The lazy evaluation visits states in Dijkstra order from a and stops as
// soon as max|V_psi| * exp(-lambda * l) falls below the best U1 found: no
// later state can beat it, since I(s) <= max|V_psi|. Ties go to the state
// settled first (lower cost, then key order), so the lazy and the exhaustive
// evaluation choose the same goal. With a GainBound (gain_bound.hpp) or
// cached bounds, a candidate whose bound B(s) >= I(s) cannot beat the best
// U1 found (or is no more than min_gain) is skipped, and the others are
// walked in the order of bound * exp(-lambda l), each once no unsettled
// state could rank above it (detail::select_goal): the same choice again,
// with fewer I(s) calls. The I(s) it does evaluate stop early where they
// cannot win (information_gain_above with that floor); the cache keeps such
// an answer as an upper bound.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <vector>

#include "excov/planner/detail/split_mix.hpp"
#include "excov/planner/frontier_index.hpp"
#include "excov/planner/gain_bound.hpp"
#include "excov/planner/gain_cache.hpp"
#include "excov/planner/gain_labels.hpp"
#include "excov/planner/gain_view.hpp"
#include "excov/planner/lattice_search.hpp"
#include "excov/planner/state_index.hpp"
#include "excov/runtime/queries.hpp"

namespace excov {

// kUtility: the paper's U1 (its "gain" planner and the goal of the
// coverage planner). kNearest: classic frontier exploration, the nearest
// candidate (lowest l_min, then key order) with I(s) > min_gain.
enum class GoalRule { kUtility, kNearest };

// A candidate goal the selection evaluated (for pictures, paper Fig. 2).
struct CandidateScore {
  LatticeState state;
  std::uint32_t gain = 0;    // I(s)
  std::uint64_t cost_ms = 0; // l_min(a, s)
  double utility = 0;        // U1(s)
  // Not evaluated to the end: an upper bound on I(s) (GoalOptions::bound's
  // B(s), a cached bound, or a floored evaluation that stopped early) ruled
  // it out. `gain` then holds that bound, and `utility` bound * exp(-lambda l),
  // which could not beat the best candidate at that point.
  bool bounded = false;
};

struct GoalOptions {
  GoalRule rule = GoalRule::kUtility;
  double lambda_per_s = 0.25;     // the paper's lambda, per second of flight
  std::uint32_t min_gain = 0;     // a goal needs I(s) > min_gain (the paper: 0)
  std::uint64_t max_cost_ms = kUnreachable - 1;  // search horizon
  // States the MAV has already looked from: no candidates (a voxel a scan
  // could not resolve must not draw the MAV back forever). Optional.
  const StateSet* looked_from = nullptr;
  // When set, every candidate evaluated is appended here. Optional.
  std::vector<CandidateScore>* trace = nullptr;
  // When set, I(s) is looked up here first and stored after evaluation; the
  // owner keeps it exact by invalidating where the map changed. Optional.
  GainCache* gains = nullptr;
  // When set, the lazy evaluation skips a candidate whose upper bound on
  // I(s) cannot beat the best (the trace lists it, marked `bounded`); the
  // owner keeps it exact like `gains`. Optional.
  GainBound* bound = nullptr;
  // When set, the far goals' selection (every reachable state a candidate)
  // uses this bound instead of `bound`: one that also leaves out the
  // sealed pockets (PlannerCaches::far_bounds). Optional.
  GainBound* far_bound = nullptr;
  // When set, I(s) reads the labels here in place (the same answers as
  // through the map, without gathering each frustum's box). Optional.
  GainLabels* labels = nullptr;
  // When set, the candidate test reads frontier voxels from here instead of
  // the map (the same answers); the owner keeps it exact like `gains`. Optional.
  FrontierIndex* frontier = nullptr;
  // Candidates must be near a frontier voxel (the paper). Off: every
  // reachable state but a is one (ExplorationPlanner's far goals).
  bool frontier_candidates = true;
};

struct GoalChoice {
  std::optional<LatticeState> goal;  // none: no candidate with I(s) > min_gain
  double utility = 0;
  std::uint32_t gain = 0;            // I(goal)
  std::uint64_t cost_ms = 0;         // l_min(a, goal)
  std::size_t gain_queries = 0;      // I(s) evaluations made
  std::size_t gain_lookups = 0;      // I(s) values taken from GoalOptions::gains instead
  std::size_t gain_skipped = 0;      // candidates GoalOptions::bound ruled out unevaluated
  std::size_t gain_floored = 0;      // of gain_queries, those that stopped at their floor (could not win)
  std::size_t candidates_seen = 0;   // candidate states the search reached
  std::size_t states_settled = 0;
  // The search was never stopped early: the SearchScratch holds every state
  // within GoalOptions::max_cost_ms, as dijkstra() alone would leave it
  // (select_coverage_goal_among can reuse it). True whenever no goal is found.
  bool search_complete = false;
};

// How far (Chebyshev, voxels) a frontier voxel may be from a candidate's
// position: the body's half extent plus one lattice step.
inline std::int32_t candidate_reach(const Lattice& lat) {
  std::int32_t extent = 0;
  for (const auto& b : lat.body()) extent = std::max({extent, std::abs(int{b.dx}), std::abs(int{b.dy}), std::abs(int{b.dz})});
  return extent + static_cast<std::int32_t>(lat.tables().metadata().lattice_spacing_voxels);
}

// Some frontier voxel within `reach` (Chebyshev) of p. `cells` is scratch.
template <OccupancyMap M>
bool near_frontier(const M& map, VoxelKey p, std::int32_t reach, const KeyBox& volume, std::vector<std::uint8_t>& cells) {
  // The box of candidate voxels grown by one for their neighbours, read once.
  const std::int32_t r = reach + 1, n = 2 * r + 1;
  const KeyBox box{p + VoxelKey{-r, -r, -r}, p + VoxelKey{r, r, r}};
  cells.resize(static_cast<std::size_t>(n) * n * n);
  gather_cells(map, box, cells.data());
  auto label = [&](std::int32_t x, std::int32_t y, std::int32_t z) {
    return static_cast<Label>(cells[(static_cast<std::size_t>(z + r) * n + (y + r)) * n + (x + r)] & 3u);
  };
  for (std::int32_t z = -reach; z <= reach; ++z)
    for (std::int32_t y = -reach; y <= reach; ++y)
      for (std::int32_t x = -reach; x <= reach; ++x) {
        if (label(x, y, z) != Label::kFree || !volume.contains(p + VoxelKey{x, y, z})) continue;
        for (const auto& d : kFaceSteps)
          if (label(x + d.x, y + d.y, z + d.z) == Label::kUnknown && volume.contains(p + VoxelKey{x, y, z} + d))
            return true;
      }
  return false;
}

namespace detail {
// What information_gain checks before it reads the map (GainBound's precondition).
template <OccupancyMap M>
bool frustum_in_range(const M& map, const Tables& t, LatticeState s) {
  if (!t.valid(s.yaw)) return false;
  const KeyBox range = map.key_range();
  const KeyBox& b = t.yaw(s.yaw).box;
  return range.contains(s.position + b.min) && range.contains(s.position + b.max);
}

// The largest I a candidate at `discount` may have and still not be chosen:
// min_gain, and for U1 every I with I * discount <= the best U1 so far (a
// candidate settled after the best must beat it strictly; with `tie_wins`,
// one settled before it wins a tie, so only I * discount < best is ruled
// out). Exact in floating point, since x -> x * discount is monotone.
inline std::uint32_t floor_to_beat(const GoalOptions& o, const GoalChoice& best, double discount, bool tie_wins = false) {
  if (o.rule != GoalRule::kUtility || !best.goal) return o.min_gain;
  constexpr std::uint32_t kAll = ~0u;
  if (!(discount > 0) || best.utility / discount >= 4e9) return kAll;
  const auto loses = [&](double i) { return tie_wins ? i * discount < best.utility : i * discount <= best.utility; };
  auto t = static_cast<std::uint32_t>(best.utility / discount);
  while (t > 0 && !loses(t)) --t;
  while (t < kAll && loses(t + 1.0)) ++t;
  if (!loses(t)) return o.min_gain;  // t = 0 and even I = 0 would tie a best U1 of 0 (an underflowed discount)
  return std::max(t, o.min_gain);
}

// One pass of goal selection; `lazy` stops at the bound.
//
// The lazy U1 pass defers what it cannot settle cheaply. A candidate whose
// I(s) the cache knows counts at once; one with an upper bound (the
// cache's, or GainBound's B(s)) that cannot beat the best so far is
// skipped; the others wait in a queue by bound * exp(-lambda l), and the
// queue's top is evaluated once no state still unsettled could have a
// higher one (max|V_psi| exp(-lambda l) at the search's front is no more
// than it). So the I(s) walks go in the order of what they could be worth,
// the best U1 rises early, and a candidate whose bound falls below it is
// never walked: the same choice as evaluating in settle order (ties to the
// candidate settled first), and every walk has a bound that reaches the
// chosen U1 (not always fewer walks than settle order: a candidate settled
// early with a low bound may be skipped there by a best it has not met yet
// here). Without a bound a candidate's is max|V_psi| and the order is the
// settle order.
template <OccupancyMap M>
GoalChoice select_goal(const FreeSpace<M>& space, LatticeState a, const GoalOptions& o, SearchScratch* search_scratch,
                       const SearchScratch* settled, QueryScratch& query_scratch, bool lazy) {
  GoalChoice best;
  const Tables& t = space.lattice.tables();
  const double max_gain = t.max_frustum_voxels();
  // I(s) and its bounds count only unknown space inside the flight volume.
  const GainView<M> view{space.map, space.volume};
  const std::int32_t reach = candidate_reach(space.lattice);
  std::vector<std::uint8_t> cells;
  // The last position tested for frontier voxels (the yaws of one position
  // are usually settled close together, so this saves most re-tests).
  std::optional<VoxelKey> last_pos;
  bool last_near = false;
  best.search_complete = true;
  // Settle order of the best so far (ties go to the lower).
  std::uint32_t best_order = 0, order = 0;
  const auto offer = [&](LatticeState s, std::uint32_t gain, std::uint64_t cost, double u, std::uint32_t at) {
    if (gain <= o.min_gain) return;
    if (!best.goal || u > best.utility || (u == best.utility && at < best_order)) {
      best.goal = s;
      best.utility = u;
      best.gain = gain;
      best.cost_ms = cost;
      best_order = at;
    }
  };
  // The caches are asked by state id when the search runs on their index
  // (the planner's), else by state.
  const bool gains_by_id = o.gains && space.ids() == &o.gains->index();
  const bool looked_by_id = o.looked_from && space.ids() == &o.looked_from->index();
  const auto looked = [&](const SearchNode& n) {
    return o.looked_from && (looked_by_id ? o.looked_from->contains(n.id) : o.looked_from->contains(n.state));
  };
  // A candidate waiting for its walk: `key` = its bound * discount.
  struct Deferred {
    double key, discount;
    std::uint64_t cost;
    LatticeState state;
    std::uint32_t id;
    std::uint32_t order;
    std::optional<std::uint32_t> bound;  // I(s) <= bound
    bool cached_bound;                   // the cache had a bound: walk to the end
    bool operator<(const Deferred& b) const { return key != b.key ? key < b.key : order > b.order; }
  };
  std::vector<Deferred> queue;  // a max-heap
  const bool defer = lazy && o.rule == GoalRule::kUtility;
  // A candidate ruled out unwalked by its bound.
  const auto skip = [&](LatticeState s, std::uint32_t bound, std::uint64_t cost, double discount) {
    ++best.gain_skipped;
    if (o.trace) o.trace->push_back({s, bound, cost, bound * discount, true});
  };
  // Walks candidate d (settled at d.order): floored where it cannot win.
  const auto evaluate = [&](const Deferred& d) {
    const std::uint32_t floor = lazy ? floor_to_beat(o, best, d.discount, d.order < best_order) : 0;
    if (lazy && d.bound && *d.bound <= floor) return skip(d.state, *d.bound, d.cost, d.discount);  // cannot win now
    // A state whose cached bound no longer suffices is evaluated to the end:
    // its exact I(s) is then a lookup at every later replan until the map
    // changes there (floored again, it could be evaluated once per replan).
    // Where a goal needs I(s) > min_gain > 0 (the far goals), every walk
    // stops at min_gain instead: a state at or below it is never chosen, so
    // that bound rules it out in every later far replan as its exact value
    // would, for less; a bound at the moment's higher floor would be walked
    // again once the MAV comes nearer and the floor falls.
    const std::uint32_t walk_floor = o.min_gain > 0 ? std::min(floor, o.min_gain) : d.cached_bound ? 0 : floor;
    const Result<std::uint32_t> gain = o.labels ? o.labels->gain_above(view, d.state, walk_floor, query_scratch)
                                                : information_gain_above(view, t, d.state, walk_floor, query_scratch);
    // Above the floor (or 0) the answer is I(s); else only I(s) <= it.
    const bool exact = gain && (gain.value() > walk_floor || gain.value() == 0);
    ++best.gain_queries;
    if (o.gains && gain) {
      if (gains_by_id) {
        if (exact) o.gains->store(d.id, gain.value());
        else o.gains->store_at_most(d.id, gain.value());
      } else {
        if (exact) o.gains->store(d.state, gain.value());
        else o.gains->store_at_most(d.state, gain.value());
      }
    }
    if (gain && !exact) {  // a bound that cannot win
      ++best.gain_floored;
      if (o.trace) o.trace->push_back({d.state, gain.value(), d.cost, gain.value() * d.discount, true});
      return;
    }
    if (!gain) return;
    if (o.trace) o.trace->push_back({d.state, gain.value(), d.cost, gain.value() * d.discount});
    offer(d.state, gain.value(), d.cost, gain.value() * d.discount, d.order);
  };
  // Walks every waiting candidate that no unsettled state can outrank.
  const auto drain = [&](double front) {
    while (!queue.empty() && queue.front().key >= front) {
      std::pop_heap(queue.begin(), queue.end());
      const Deferred d = queue.back();
      queue.pop_back();
      evaluate(d);
    }
  };
  bool nearest_found = false;
  const auto visit = [&](const SearchNode& n) {
    ++best.states_settled;
    const double discount = std::exp(-o.lambda_per_s * static_cast<double>(n.cost) / 1000.0);
    if (lazy) {
      drain(max_gain * discount);
      if (best.goal && max_gain * discount < best.utility) return best.search_complete = false;
    }
    if (n.parent == SearchNode::kNoParent) return true;  // a: the MAV has just looked from there
    if (o.frontier_candidates) {
      if (!last_pos || *last_pos != n.state.position) {
        last_pos = n.state.position;
        last_near = o.frontier ? o.frontier->near(space.map, n.state.position, reach, space.volume)
                               : near_frontier(space.map, n.state.position, reach, space.volume, cells);
      }
      if (!last_near) return true;
    }
    // After the frontier test, which rules out most states for less than a hash lookup.
    if (looked(n)) return true;
    ++best.candidates_seen;
    const std::uint32_t at = order++;
    // What the cache knows: I(s), or (a floored evaluation of an earlier
    // replan) an upper bound on it.
    const std::optional<GainCache::Known> cached =
        !o.gains ? std::nullopt : gains_by_id ? o.gains->find(n.id) : o.gains->find(n.state);
    if (cached && cached->exact) {
      ++best.gain_lookups;
      if (o.trace) o.trace->push_back({n.state, cached->value, n.cost, cached->value * discount});
      offer(n.state, cached->value, n.cost, cached->value * discount, at);
    } else {
      // Every candidate settled so far came first: this one must beat the best strictly.
      const std::uint32_t floor = lazy ? floor_to_beat(o, best, discount) : 0;
      std::optional<std::uint32_t> bound;
      if (lazy) {
        if (cached) bound = cached->value;
        if ((!bound || *bound > floor) && o.bound && frustum_in_range(view, t, n.state))
          bound = std::min(bound.value_or(~0u), o.bound->upper_bound(view, n.state));
        if (bound && *bound <= floor) {
          skip(n.state, *bound, n.cost, discount);
          return true;
        }
      }
      const double key = (bound ? std::min<double>(*bound, max_gain) : max_gain) * discount;
      const Deferred d{key, discount, n.cost, n.state, n.id, at, bound, cached.has_value()};
      if (defer) {
        queue.push_back(d);
        std::push_heap(queue.begin(), queue.end());
        drain(max_gain * discount);
      } else {
        evaluate(d);
      }
    }
    // The nearest: the first one found.
    if (o.rule == GoalRule::kNearest && best.goal) nearest_found = true;
    return best.search_complete = !nearest_found;
  };
  if (settled) {  // the search made already: its states in the order it settled them
    for (const std::uint32_t i : settled->settled_order())
      if (!visit(settled->node(i))) break;
  } else {
    dijkstra(space, a, o.max_cost_ms, *search_scratch, visit);
  }
  // The search is over: whatever still waits could only win now by its bound.
  drain(-1.0);
  return best;
}
}  // namespace detail

// U1 by lazy evaluation (the planner's).
template <OccupancyMap M>
GoalChoice select_goal(const FreeSpace<M>& space, LatticeState a, const GoalOptions& o, SearchScratch& search_scratch,
                       QueryScratch& query_scratch) {
  return detail::select_goal(space, a, o, &search_scratch, nullptr, query_scratch, true);
}

// The same over a search already made: `settled` is dijkstra from a within
// o.max_cost_ms on this space, run whole (a select_goal whose
// GoalChoice::search_complete is set). The far goals after U1 found none
// visit the states that search settled, in its order, instead of settling
// them again: the same choice.
template <OccupancyMap M>
GoalChoice select_goal_among(const FreeSpace<M>& space, LatticeState a, const GoalOptions& o, const SearchScratch& settled,
                             QueryScratch& query_scratch) {
  return detail::select_goal(space, a, o, nullptr, &settled, query_scratch, true);
}

// U1 over every candidate: the reference the lazy evaluation must equal.
template <OccupancyMap M>
GoalChoice select_goal_exhaustive(const FreeSpace<M>& space, LatticeState a, const GoalOptions& o, SearchScratch& search_scratch,
                                  QueryScratch& query_scratch) {
  return detail::select_goal(space, a, o, &search_scratch, nullptr, query_scratch, false);
}

// Coverage goals, for finishing what exploration leaves unseen (our
// extension of the paper, which stops when no candidate has I(s) > 0): among
// `samples` states drawn (seeded, uniformly without replacement) from those
// reachable within o.max_cost_ms, the one maximising
// C(s|S) exp(-lambda l_min(a, s)) with C(s|S) >= min_faces. `gain` of the
// choice holds C(goal|S). States looked from are no candidates.
// select_coverage_goal_among does the same from a search already made
// (`settled`: dijkstra from a within o.max_cost_ms, say a select_goal whose
// GoalChoice::search_complete is set), which saves the second search when
// U1 has just found no goal.
template <OccupancyMap M>
GoalChoice select_coverage_goal_among(const FreeSpace<M>& space, const GoalOptions& o, std::uint32_t samples,
                                      std::uint32_t min_faces, std::uint64_t seed, const SearchScratch& settled,
                                      QueryScratch& query_scratch) {
  GoalChoice best;
  // Positions in the settle order (node indices are opaque).
  const std::vector<std::uint32_t>& order = settled.settled_order();
  std::vector<std::uint32_t> pool;
  for (std::uint32_t k = 0; k < order.size(); ++k) {
    const SearchNode& node = settled.node(order[k]);
    const bool looked = o.looked_from && (settled.index() == &o.looked_from->index() ? o.looked_from->contains(node.id)
                                                                                      : o.looked_from->contains(node.state));
    if (node.parent == SearchNode::kNoParent || looked) continue;
    pool.push_back(k);
  }
  best.states_settled = order.size();
  best.search_complete = true;
  detail::sample_without_replacement(pool, samples, seed);
  std::sort(pool.begin(), pool.end());  // settle order: ties go to the cheaper state, then the lower key
  for (const std::uint32_t k : pool) {
    const SearchNode& node = settled.node(order[k]);
    ++best.candidates_seen;
    const auto c = coverage_gain(space.map, space.lattice.tables(), node.state, query_scratch);
    ++best.gain_queries;
    if (!c || c.value() < min_faces || c.value() == 0) continue;
    const double u = c.value() * std::exp(-o.lambda_per_s * static_cast<double>(node.cost) / 1000.0);
    if (o.trace) o.trace->push_back({node.state, c.value(), node.cost, u});
    if (!best.goal || u > best.utility) {
      best.goal = node.state;
      best.utility = u;
      best.gain = c.value();
      best.cost_ms = node.cost;
    }
  }
  return best;
}

template <OccupancyMap M>
GoalChoice select_coverage_goal(const FreeSpace<M>& space, LatticeState a, const GoalOptions& o, std::uint32_t samples,
                                std::uint32_t min_faces, std::uint64_t seed, SearchScratch& search_scratch,
                                QueryScratch& query_scratch) {
  dijkstra(space, a, o.max_cost_ms, search_scratch);
  return select_coverage_goal_among(space, o, samples, min_faces, seed, search_scratch, query_scratch);
}

}  // namespace excov
