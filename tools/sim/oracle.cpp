#include "oracle.hpp"

#include <algorithm>
#include <cstdio>
#include <atomic>
#include <chrono>
#include <queue>
#include <unordered_map>
#include <unordered_set>

#include "depth_camera.hpp"
#include "excov/planner/edge_cache.hpp"
#include "excov/planner/lattice_search.hpp"
#include "excov/planner/state_index.hpp"
#include "parallel_for.hpp"

namespace excov::sim {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The truth lattice's searches with their own ids and edge cache (one per
// thread: the cache fills as it is asked).
struct TruthSearch {
  explicit TruthSearch(const TruthLattice& t) : index(t.lattice()), edges(t.lattice(), index), space(t.space()) {
    space.edges = &edges;
  }
  StateIndex index;
  EdgeCache edges;
  FreeSpace<TruthMap> space;
  SearchScratch scratch;
};

}  // namespace

struct OraclePilot::Search : TruthSearch {
  using TruthSearch::TruthSearch;
};

OraclePlan plan_oracle(const TruthLattice& lattice, const gen::Config& config, const CoverageMetric& metric, const OracleOptions& o) {
  auto report = [&](const char* stage, std::size_t done, std::size_t total) {
    if (o.progress) o.progress(stage, done, total);
  };
  OraclePlan plan;
  plan.start = {lattice.truth().start, YawBin(0)};
  const auto t_cover = std::chrono::steady_clock::now();
  const std::vector<LatticeState> cand = lattice.reachable(plan.start);
  plan.candidates = cand.size();
  // Exposed faces by dense id (their keys in ascending order).
  std::vector<std::uint64_t> face_key(metric.exposed_keys().begin(), metric.exposed_keys().end());
  std::sort(face_key.begin(), face_key.end());
  auto seen = [&](std::size_t i) {  // the exposed faces candidate i observes, by id, ascending
    std::vector<std::uint32_t> ids;
    for (const Face& f : metric.faces_seen(lattice_camera_pose(config, cand[i].position, cand[i].yaw.value()))) {
      const auto it = std::lower_bound(face_key.begin(), face_key.end(), CoverageMetric::key(f));
      if (it != face_key.end() && *it == CoverageMetric::key(f)) ids.push_back(static_cast<std::uint32_t>(it - face_key.begin()));
    }
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    return ids;
  };
  // Every candidate's faces, rendered once and kept as varint deltas (views
  // see neighbouring faces, so most deltas take a byte) while they fit in
  // o.cache_bytes; a list that does not fit is rendered again when needed.
  std::vector<std::vector<std::uint8_t>> packed(cand.size());
  std::vector<std::uint32_t> count(cand.size());
  std::atomic<std::size_t> rendered{0}, kept_bytes{0};
  parallel_for(cand.size(), o.threads, [&](std::size_t i, unsigned t) {
    const auto ids = seen(i);
    count[i] = static_cast<std::uint32_t>(ids.size());
    std::vector<std::uint8_t> bytes;
    for (std::uint32_t k = 0, last = 0; k < ids.size(); last = ids[k++])
      for (std::uint32_t d = ids[k] - last;; d >>= 7) {
        if (d < 0x80) {
          bytes.push_back(static_cast<std::uint8_t>(d));
          break;
        }
        bytes.push_back(static_cast<std::uint8_t>(d | 0x80));
      }
    if (kept_bytes.fetch_add(bytes.size()) + bytes.size() <= o.cache_bytes) packed[i] = std::move(bytes);
    const std::size_t d = rendered.fetch_add(1) + 1;
    if (t == 0 && d % 256 == 0) report("rendering", d, cand.size());
  });
  report("rendering", cand.size(), cand.size());
  plan.renders = cand.size();
  auto faces_of = [&](std::size_t i) {
    if (packed[i].empty() && count[i] > 0) {
      ++plan.renders;
      return seen(i);
    }
    std::vector<std::uint32_t> ids;
    ids.reserve(count[i]);
    std::uint32_t at = 0, d = 0, shift = 0;
    for (const std::uint8_t b : packed[i]) {
      d |= static_cast<std::uint32_t>(b & 0x7f) << shift;
      if (b & 0x80) {
        shift += 7;
        continue;
      }
      at += d;
      ids.push_back(at);
      d = shift = 0;
    }
    return ids;
  };
  struct Entry {
    std::uint32_t bound, index;
    std::uint32_t epoch;  // views chosen when `bound` was counted: exact while it equals chosen.size()
  };
  // The most faces first; among equal counts the candidate settled first.
  auto lower = [](const Entry& a, const Entry& b) { return a.bound < b.bound || (a.bound == b.bound && a.index > b.index); };
  std::priority_queue<Entry, std::vector<Entry>, decltype(lower)> heap(lower);
  for (std::uint32_t i = 0; i < cand.size(); ++i)
    if (count[i] > 0) heap.push({count[i], i, 0});
  std::vector<char> covered(face_key.size(), 0);
  std::size_t covered_count = 0;
  std::vector<std::uint32_t> chosen;  // candidate indices, in the order chosen
  const std::size_t least = std::max<std::size_t>(1, o.min_new_faces);
  while (!heap.empty() && heap.top().bound >= least) {
    Entry e = heap.top();
    heap.pop();
    const auto epoch = static_cast<std::uint32_t>(chosen.size());
    if (e.epoch != epoch) {  // stale: count it again and put it back
      e.bound = 0;
      for (auto id : faces_of(e.index)) e.bound += !covered[id];
      e.epoch = epoch;
      if (e.bound > 0) heap.push(e);
      continue;
    }
    // Exact, and no bound in the heap beats it (ties: the one settled first).
    chosen.push_back(e.index);
    for (auto id : faces_of(e.index)) covered_count += !covered[id], covered[id] = 1;
    report("covering", covered_count, 0);
  }
  // Views whose every face some other view also sees, the last chosen first.
  std::vector<std::uint32_t> seers(face_key.size(), 0);
  for (auto c : chosen)
    for (auto id : faces_of(c)) ++seers[id];
  std::vector<char> keep(chosen.size(), 1);
  for (std::size_t v = chosen.size(); v-- > 0;) {
    const auto ids = faces_of(chosen[v]);
    if (std::all_of(ids.begin(), ids.end(), [&](std::uint32_t id) { return seers[id] > 1; })) {
      keep[v] = 0;
      ++plan.dropped;
      for (auto id : ids) --seers[id];
    }
  }
  std::vector<LatticeState> views;
  for (std::size_t v = 0; v < chosen.size(); ++v)
    if (keep[v]) views.push_back(cand[chosen[v]]);
  for (std::size_t id = 0; id < face_key.size(); ++id)
    if (covered[id]) plan.claimed.push_back(face_key[id]);
  plan.cache_bytes = std::min<std::size_t>(kept_bytes, o.cache_bytes);
  plan.cover_s = seconds_since(t_cover);

  // Flight time from the start and every view to every view.
  const auto t_dist = std::chrono::steady_clock::now();
  const std::uint32_t n = static_cast<std::uint32_t>(views.size()) + 1;
  TourProblem tp;
  tp.size = n;
  tp.start = 0;
  tp.cost.assign(std::size_t{n} * n, TourProblem::kNoEdge);
  auto node = [&](std::uint32_t i) { return i == 0 ? plan.start : views[i - 1]; };
  std::vector<std::unique_ptr<TruthSearch>> searches;
  for (unsigned t = 0; t < std::max(1u, o.threads); ++t) searches.push_back(std::make_unique<TruthSearch>(lattice));
  std::atomic<std::size_t> done{0};
  parallel_for(n, o.threads, [&](std::size_t i, unsigned t) {
    TruthSearch& s = *searches[t];
    dijkstra(s.space, node(static_cast<std::uint32_t>(i)), kUnreachable - 1, s.scratch);
    for (std::uint32_t j = 0; j < n; ++j) {
      const std::uint64_t c = s.scratch.cost(node(j));
      if (j != i && c != kUnreachable) tp.cost[i * n + j] = static_cast<double>(c);
    }
    const std::size_t d = done.fetch_add(1) + 1;
    if (t == 0) report("distances", d, n);
  });
  report("distances", n, n);
  plan.distances_s = seconds_since(t_dist);

  const auto t_order = std::chrono::steady_clock::now();
  report("ordering", 0, 1);
  TourRoute route = solve_tour(tp, o.tour);
  if (route.nodes.empty() && n > 1) throw std::runtime_error("oracle: no order of its views is flyable (a view unreachable from another)");

  // Faces seen on the way: flying from view to view the MAV passes states
  // that see faces too, so a view whose every face the rest of the flight
  // also sees can go. Each removal is checked on the flight as it would be
  // flown: the two legs through the view replaced by the cheapest path
  // around it. Then the tour is ordered again (warm) and the check
  // repeated, until nothing more goes.
  std::unordered_map<std::uint64_t, std::uint32_t> index_of;  // state -> candidate index
  auto state_key = [](const LatticeState& st) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(st.position.x) & 0xfffff) << 44) ^
           (static_cast<std::uint64_t>(static_cast<std::uint32_t>(st.position.y) & 0xfffff) << 24) ^
           (static_cast<std::uint64_t>(static_cast<std::uint32_t>(st.position.z) & 0xfffff) << 4) ^ st.yaw.value();
  };
  for (std::uint32_t i = 0; i < cand.size(); ++i) index_of.emplace(state_key(cand[i]), i);
  TruthSearch& legs_search = *searches[0];
  auto leg = [&](LatticeState a, LatticeState b) {  // candidate indices after a, b included
    std::vector<std::uint32_t> out;
    if (a == b) return out;
    if (astar(legs_search.space, a, b, legs_search.scratch) == kUnreachable) throw std::logic_error("oracle: a leg became unreachable");
    LatticeState at = a;
    for (const PrimitiveId p : legs_search.scratch.path(b)) {
      at = lattice.lattice().apply(at, p);
      out.push_back(index_of.at(state_key(at)));
    }
    return out;
  };
  std::vector<std::uint32_t> stops(route.nodes.begin(), route.nodes.end());  // node ids, the start (0) first
  // The legs of a tour and how many flown states see each face; whether
  // every covered face is still seen.
  std::vector<std::vector<std::uint32_t>> legs;  // legs[i]: from stops[i - 1] to stops[i]
  std::vector<std::uint32_t> flown_count;
  auto fly = [&](const std::vector<std::uint32_t>& order) {
    legs.assign(order.size(), {});
    flown_count.assign(face_key.size(), 0);
    for (auto id : faces_of(0)) ++flown_count[id];  // the start, candidate 0
    for (std::size_t i = 1; i < order.size(); ++i) {
      legs[i] = leg(node(order[i - 1]), node(order[i]));
      for (auto c : legs[i])
        for (auto id : faces_of(c)) ++flown_count[id];
    }
    for (std::size_t id = 0; id < face_key.size(); ++id)
      if (covered[id] && flown_count[id] == 0) return false;
    return true;
  };
  std::vector<std::uint32_t> flown = stops;  // the last order checked to see every covered face (the first sees them at its views)
  bool reorder = true;
  for (int pass = 0; pass < 8 && stops.size() > 1; ++pass) {
    if (!fly(stops)) {  // the new order lost faces the old one saw on the way: keep the old one
      stops = flown;
      fly(stops);
      reorder = false;
    }
    flown = stops;
    const std::size_t k = stops.size();
    std::vector<std::size_t> prev(k), next(k);
    for (std::size_t i = 0; i < k; ++i) prev[i] = i - 1, next[i] = i + 1;  // next k: none
    std::vector<std::size_t> try_order;
    for (std::size_t i = 1; i < k; ++i) try_order.push_back(i);
    auto saving = [&](std::size_t i) {
      const double in = tp.at(stops[prev[i]], stops[i]);
      return next[i] < k ? in + tp.at(stops[i], stops[next[i]]) - tp.at(stops[prev[i]], stops[next[i]]) : in;
    };
    std::stable_sort(try_order.begin(), try_order.end(), [&](std::size_t a, std::size_t b) { return saving(a) > saving(b); });
    std::vector<std::int32_t> delta(face_key.size(), 0);
    std::vector<std::uint32_t> touched;
    std::size_t removed = 0;
    for (const std::size_t i : try_order) {
      const std::size_t a = prev[i], b = next[i];
      std::vector<std::uint32_t> around;
      if (b < k) around = leg(node(stops[a]), node(stops[b]));
      touched.clear();
      auto add = [&](std::uint32_t c, int sign) {
        for (auto id : faces_of(c)) {
          if (delta[id] == 0) touched.push_back(id);
          delta[id] += sign;
        }
      };
      for (auto c : legs[i]) add(c, -1);
      if (b < k)
        for (auto c : legs[b]) add(c, -1);
      for (auto c : around) add(c, +1);
      const bool keeps = std::all_of(touched.begin(), touched.end(), [&](std::uint32_t id) {
        return !covered[id] || static_cast<std::int64_t>(flown_count[id]) + delta[id] > 0;
      });
      for (auto id : touched) {
        if (keeps) flown_count[id] = static_cast<std::uint32_t>(static_cast<std::int64_t>(flown_count[id]) + delta[id]);
        delta[id] = 0;
      }
      if (!keeps) continue;
      legs[i].clear();
      if (b < k) legs[b] = std::move(around), prev[b] = a;
      next[a] = b;
      ++removed;
    }
    if (removed == 0) break;
    plan.dropped_en_route += removed;
    std::vector<std::uint32_t> kept;  // node ids still flown, in order: checked above, leg by leg
    for (std::size_t i = 0; i < k; i = next[i]) kept.push_back(stops[i]);
    flown = kept;
    stops = kept;
    if (!reorder) continue;
    // Order the rest again, warm from the order they are in (checked at the next pass).
    TourProblem sub;
    sub.size = static_cast<std::uint32_t>(kept.size());
    sub.cost.resize(std::size_t{sub.size} * sub.size);
    for (std::uint32_t x = 0; x < sub.size; ++x)
      for (std::uint32_t y = 0; y < sub.size; ++y) sub.cost[std::size_t{x} * sub.size + y] = tp.at(kept[x], kept[y]);
    std::vector<std::uint32_t> warm(sub.size);
    for (std::uint32_t x = 0; x < sub.size; ++x) warm[x] = x;
    const TourRoute r = solve_tour(sub, o.tour, warm);
    stops.clear();
    for (auto x : r.nodes) stops.push_back(kept[x]);
  }
  if (stops != flown && !fly(stops)) stops = flown;  // a last reordering not checked yet
  report("ordering", 1, 1);
  plan.order_s = seconds_since(t_order);
  for (std::size_t k = 1; k < stops.size(); ++k) plan.views.push_back(node(stops[k]));
  for (std::size_t k = 1; k < stops.size(); ++k) plan.tour_ms += tp.at(stops[k - 1], stops[k]);
  return plan;
}

std::string to_json(const OraclePlan& p) {
  std::string s = "{\"candidates\":" + std::to_string(p.candidates) + ",\"renders\":" + std::to_string(p.renders) +
                  ",\"views\":" + std::to_string(p.views.size()) + ",\"dropped\":" + std::to_string(p.dropped) + ",\"dropped_en_route\":" + std::to_string(p.dropped_en_route) +
                  ",\"claimed_faces\":" + std::to_string(p.claimed.size());
  char b[160];
  std::snprintf(b, sizeof b, ",\"tour_s\":%.3f,\"cover_s\":%.2f,\"distances_s\":%.2f,\"order_s\":%.2f", p.tour_ms / 1000,
                p.cover_s, p.distances_s, p.order_s);
  s += b;
  s += ",\"start\":[" + std::to_string(p.start.position.x) + "," + std::to_string(p.start.position.y) + "," +
       std::to_string(p.start.position.z) + "," + std::to_string(p.start.yaw.value()) + "],\"tour\":[";
  for (std::size_t i = 0; i < p.views.size(); ++i) {
    const auto& v = p.views[i];
    s += (i ? ",[" : "[") + std::to_string(v.position.x) + "," + std::to_string(v.position.y) + "," + std::to_string(v.position.z) +
         "," + std::to_string(v.yaw.value()) + "]";
  }
  return s + "]}\n";
}

OraclePilot::OraclePilot(const TruthLattice& truth, OraclePlan plan)
    : truth_(truth), plan_(std::move(plan)), search_(std::make_unique<Search>(truth)) {}
OraclePilot::~OraclePilot() = default;

std::optional<PrimitiveId> OraclePilot::next(VoxelMap& /*map*/, LatticeState state) {
  if (path_.empty()) {
    while (target_ < plan_.views.size() && plan_.views[target_] == state) ++target_;
    if (target_ == plan_.views.size()) {
      reason_ = "oracle: flew its tour of " + std::to_string(plan_.views.size()) + " views";
      return std::nullopt;
    }
    if (astar(search_->space, state, plan_.views[target_], search_->scratch) == kUnreachable) {
      reason_ = "oracle: view " + std::to_string(target_ + 1) + " is unreachable from the MAV's state";
      return std::nullopt;
    }
    path_ = search_->scratch.path(plan_.views[target_]);
    std::reverse(path_.begin(), path_.end());
    ++legs_;
  }
  const PrimitiveId p = path_.back();
  path_.pop_back();
  return p;
}

}  // namespace excov::sim
