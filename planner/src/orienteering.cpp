// Orienteering: checks, the iterated-local-search heuristic, and the two file
// formats (orienteering.hpp). Standard library only.
#include "excov/planner/orienteering.hpp"

#include "excov/planner/detail/split_mix.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace excov {

namespace {

// Shortest decimal form that reads back to the same double (messages).
std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// The off-diagonal and diagonal entries alike: >= 0 or +inf.
bool valid_cost(double c) { return !std::isnan(c) && c >= 0; }

}  // namespace

double route_cost(const OrienteeringProblem& p, const std::vector<std::uint32_t>& nodes) {
  double c = 0;
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i) c += p.at(nodes[i], nodes[i + 1]);
  return c;
}

std::uint64_t route_score(const OrienteeringProblem& p, const std::vector<std::uint32_t>& nodes) {
  std::uint64_t s = 0;
  for (const auto n : nodes) s += p.score[n];
  return s;
}

std::string problem_error(const OrienteeringProblem& p) {
  if (p.size < 2) return "size: expected >= 2 (start and end), got " + std::to_string(p.size);
  const std::uint64_t cells = std::uint64_t{p.size} * p.size;
  if (p.cost.size() != cells)
    return "cost: expected size*size = " + std::to_string(cells) + " entries, got " + std::to_string(p.cost.size());
  if (p.score.size() != p.size)
    return "score: expected size = " + std::to_string(p.size) + " entries, got " + std::to_string(p.score.size());
  if (p.start >= p.size) return "start: expected < size = " + std::to_string(p.size) + ", got " + std::to_string(p.start);
  if (p.end >= p.size) return "end: expected < size = " + std::to_string(p.size) + ", got " + std::to_string(p.end);
  if (p.start == p.end) return "end: expected != start = " + std::to_string(p.start) + ", got " + std::to_string(p.end);
  if (!(p.budget >= 0)) return "budget: expected a number >= 0, got " + num(p.budget);
  for (std::uint32_t i = 0; i < p.size; ++i)
    for (std::uint32_t j = 0; j < p.size; ++j)
      if (!valid_cost(p.at(i, j)))
        return "cost[" + std::to_string(i) + "][" + std::to_string(j) + "]: expected >= 0 or inf, got " + num(p.at(i, j));
  std::uint64_t total = 0;
  for (std::uint32_t i = 0; i < p.size; ++i) {
    if (p.score[i] > ~std::uint64_t{0} - total)
      return "score[" + std::to_string(i) + "]: the total score overflows 64 bits";
    total += p.score[i];
  }
  return {};
}

std::string route_error(const OrienteeringProblem& p, const OrienteeringRoute& r) {
  if (auto e = problem_error(p); !e.empty()) return "problem: " + e;
  const auto& v = r.nodes;
  if (v.empty()) return "empty route";
  if (v.size() < 2) return "route: expected at least start and end, got 1 node";
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] >= p.size)
      return "node at position " + std::to_string(i) + ": expected < size = " + std::to_string(p.size) + ", got " +
             std::to_string(v[i]);
  if (v.front() != p.start)
    return "first node: expected start = " + std::to_string(p.start) + ", got " + std::to_string(v.front());
  if (v.back() != p.end) return "last node: expected end = " + std::to_string(p.end) + ", got " + std::to_string(v.back());
  std::vector<std::size_t> seen(p.size, ~std::size_t{0});
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (seen[v[i]] != ~std::size_t{0})
      return "node " + std::to_string(v[i]) + " is visited twice (positions " + std::to_string(seen[v[i]]) + " and " +
             std::to_string(i) + ")";
    seen[v[i]] = i;
  }
  for (std::size_t i = 0; i + 1 < v.size(); ++i)
    if (p.at(v[i], v[i + 1]) == OrienteeringProblem::kNoEdge)
      return "no edge " + std::to_string(v[i]) + " -> " + std::to_string(v[i + 1]) + " (position " + std::to_string(i) + ")";
  const double c = route_cost(p, v);
  if (!within_budget(c, p.budget))
    return "cost " + num(c) + " exceeds the budget " + num(p.budget) + " (tolerance " + num(kBudgetTolerance) + " relative)";
  if (std::abs(r.cost - c) > 1e-12 * std::max(1.0, c))
    return "cost: expected the recomputed " + num(c) + ", got " + num(r.cost);
  if (const auto s = route_score(p, v); r.score != s)
    return "score: expected the recomputed " + std::to_string(s) + ", got " + std::to_string(r.score);
  return {};
}

namespace {

// Dense Dijkstra (the matrix is dense anyway); ties by node index. Nothing
// is relaxed out of `barrier` (routes do not pass through it).
std::vector<double> dijkstra(const OrienteeringProblem& p, std::uint32_t src, std::uint32_t barrier, bool reverse,
                             std::vector<std::uint32_t>* parent) {
  const std::uint32_t n = p.size;
  std::vector<double> d(n, OrienteeringProblem::kNoEdge);
  std::vector<char> done(n, 0);
  if (parent) parent->assign(n, OrienteeringReach::kNoParent);
  d[src] = 0;
  for (;;) {
    std::uint32_t u = OrienteeringReach::kNoParent;
    for (std::uint32_t v = 0; v < n; ++v)
      if (!done[v] && d[v] != OrienteeringProblem::kNoEdge && (u == OrienteeringReach::kNoParent || d[v] < d[u])) u = v;
    if (u == OrienteeringReach::kNoParent) break;
    done[u] = 1;
    if (u == barrier) continue;
    for (std::uint32_t v = 0; v < n; ++v) {
      if (done[v] || v == u) continue;
      const double nd = d[u] + (reverse ? p.at(v, u) : p.at(u, v));
      if (nd < d[v]) {
        d[v] = nd;
        if (parent) (*parent)[v] = u;
      }
    }
  }
  return d;
}

}  // namespace

OrienteeringReach orienteering_reach(const OrienteeringProblem& p) {
  OrienteeringReach r;
  r.from_start = dijkstra(p, p.start, p.end, false, &r.parent);
  r.to_end = dijkstra(p, p.end, p.start, true, nullptr);
  return r;
}

// ---- the heuristic -----------------------------------------------------------

namespace {

using detail::SplitMix64;  // the planner's one generator (detail/split_mix.hpp)

constexpr std::uint32_t kNone = ~std::uint32_t{0};

struct Tour {
  std::vector<std::uint32_t> seq;  // start ... end
  std::vector<char> in;            // per node: on seq
  std::vector<char> look;          // per node: its neighbours changed since a cost move last failed from it
  double cost = 0;
  std::uint64_t score = 0;
};

// Cost changes smaller than this are rounding, not improvement (keeps the
// local search from cycling on ties).
double noise_floor(double cost) { return 1e-10 * std::max(1.0, cost); }

// More score, then less cost.
bool better(const Tour& a, const Tour& b) {
  return a.score > b.score || (a.score == b.score && a.cost < b.cost - noise_floor(b.cost));
}

class Heuristic {
 public:
  Heuristic(const OrienteeringProblem& p, const OrienteeringOptions& o)
      : p_(p), o_(o), n_(p.size), rng_{o.seed}, t0_(std::chrono::steady_clock::now()) {}

  OrienteeringRoute run() {
    bounds();
    Tour cur;
    if (!initial(cur)) return {};
    removed_.assign(n_, 0);
    local_search(cur, 0);
    Tour best = cur;
    std::uint32_t stall = 0;
    for (std::uint32_t it = 0; it < o_.iterations; ++it) {
      if (scoring_on(best) == scoring_) break;  // every node that scores and can be reached is on it: optimal
      if (out_of_time()) break;
      Tour next = cur;
      // Stuck since the last return to the best tour: shake harder.
      if (!perturb(next, stall >= kRestart)) continue;
      local_search(next, kShake);
      if (better(next, best)) {
        best = next;
        stall = 0;
      } else {
        ++stall;
      }
      // A walk over local optima, back to the best one now and then.
      cur = std::move(next);
      if (stall > 0 && stall % kRestart == 0) cur = best;
    }
    return {best.seq, best.score, best.cost};
  }

  // The cost moves alone on a given route (improve_route_cost).
  std::vector<std::uint32_t> improve(std::vector<std::uint32_t> seq) {
    Tour t;
    t.in.assign(n_, 0);
    t.look.assign(n_, 1);
    old_next_.assign(n_, kNone);
    old_prev_.assign(n_, kNone);
    if (!commit(t, seq)) return seq;
    reduce_cost(t);
    return t.seq;
  }

 private:
  // Tuned on the Tsiligirides sets (docs/benchmarks.md): strong noise on
  // the refill, and barring the removed nodes from it, is what moves the
  // tour to another region of the map; smaller runs or less noise leave it
  // where the greedy start put it. kLongRun is for the planner's instances
  // (few one-way edges between samples, at most 7 nodes between start and
  // end): there half a route is 1-3 nodes, the refill puts the same
  // blockers back (a node on the way, free, goes in first and takes the
  // cheap place), and the walk stays among a handful of local optima while
  // the optimum can need 3-5 nodes changed at once (docs/benchmarks.md,
  // "planner instances"). Only once stuck, so that Tsiligirides' routes,
  // and the search near a good tour, stay as they were.
  static constexpr double kShake = 4;            // refill ratios times a random factor in [1, 1 + kShake)
  static constexpr double kRunFraction = 0.5;    // a perturbation removes up to this fraction of the nodes,
  static constexpr std::size_t kLongRun = 5;     // or up to this many (all of a short route) after kRestart idle rounds
  static constexpr std::uint32_t kRestart = 20;  // non-improving rounds before going back to the best tour

  double at(std::uint32_t i, std::uint32_t j) const { return p_.at(i, j); }
  // The time limit, checked between rounds and inside the setup and each
  // search's passes (their cost grows with the instance: the metric test is
  // cubic, a greedy fill quadratic): past it every step stops where it is,
  // and the tour so far, always valid, is the answer.
  bool out_of_time() {
    if (o_.time_limit_ms <= 0) return false;
    if (!timed_out_)
      timed_out_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0_).count() > o_.time_limit_ms;
    return timed_out_;
  }
  std::size_t scoring_on(const Tour& t) const {
    std::size_t c = 0;
    for (const auto v : t.seq) c += v != p_.start && v != p_.end && p_.score[v] > 0;
    return c;
  }
  bool fits(double cost) const { return within_budget(cost, p_.budget); }

  // Only nodes on some start -> end path within the budget are worth considering.
  void bounds() {
    reach_ = orienteering_reach(p_);
    usable_.assign(n_, 0);
    scoring_ = 0;
    for (std::uint32_t k = 0; k < n_; ++k)
      if (reach_.usable(p_, k)) {
        usable_[k] = 1;
        scoring_ += p_.score[k] > 0;
      }
    // The triangle inequality where a route can use it (into a node other
    // than the start, out of one other than the end), to rounding.
    metric_ = true;
    for (std::uint32_t j = 0; j < n_ && metric_; ++j) {
      if (!usable_[j]) continue;
      if (out_of_time()) break;  // the rest untested: taken as metric (no pair moves, which cost a factor n more)
      for (std::uint32_t i = 0; i < n_ && metric_; ++i) {
        if (i == j || i == p_.end || (!usable_[i] && i != p_.start)) continue;
        for (std::uint32_t k = 0; k < n_; ++k) {
          if (k == i || k == j || k == p_.start || (!usable_[k] && k != p_.end)) continue;
          if (at(i, k) > (at(i, j) + at(j, k)) * (1 + kBudgetTolerance)) {
            metric_ = false;
            break;
          }
        }
      }
    }
  }

  // {start, end}, or the cheapest start -> end path when the direct edge
  // does not fit; false when nothing fits.
  bool initial(Tour& t) {
    t.in.assign(n_, 0);
    t.look.assign(n_, 1);
    old_next_.assign(n_, kNone);
    old_prev_.assign(n_, kNone);
    std::vector<std::uint32_t> seq;
    if (fits(at(p_.start, p_.end))) {
      seq = {p_.start, p_.end};
    } else {
      if (!fits(reach_.from_start[p_.end])) return false;
      for (std::uint32_t v = p_.end; v != kNone; v = reach_.parent[v]) seq.push_back(v);
      std::reverse(seq.begin(), seq.end());
    }
    return commit(t, std::move(seq));
  }

  // Makes seq the tour when it fits the budget (exact cost, recomputed).
  // Nodes whose predecessor or successor changed are looked at again by the
  // cost moves (don't-look bits: after a perturbation the local search
  // works where the tour changed, not over all of it).
  bool commit(Tour& t, std::vector<std::uint32_t> seq) {
    const double c = route_cost(p_, seq);
    if (!fits(c)) return false;
    for (std::size_t i = 0; i < t.seq.size(); ++i) {
      const auto v = t.seq[i];
      old_prev_[v] = i ? t.seq[i - 1] : kNone;
      old_next_[v] = i + 1 < t.seq.size() ? t.seq[i + 1] : kNone;
      t.in[v] = 0;
    }
    for (std::size_t i = 0; i < seq.size(); ++i) {
      const auto v = seq[i];
      const auto prev = i ? seq[i - 1] : kNone, next = i + 1 < seq.size() ? seq[i + 1] : kNone;
      if (old_prev_[v] != prev || old_next_[v] != next) t.look[v] = 1;
      t.in[v] = 1;
    }
    t.seq = std::move(seq);
    t.cost = c;
    t.score = route_score(p_, t.seq);
    return true;
  }

  void local_search(Tour& t, double shake) {
    for (;;) {
      if (out_of_time()) return;
      reduce_cost(t);
      bool grew = false;
      while (!out_of_time() && insert_one(t, shake)) grew = true;
      if (shake > 0) std::fill(removed_.begin(), removed_.end(), 0);
      shake = 0;  // only the first refill is steered
      if (grew) continue;
      if (replace_one(t)) continue;
      break;
    }
  }

  // 2-opt and or-opt until neither improves. Each pass takes, for every
  // position in turn, the best move starting there (first improvement over
  // positions, best over the rest: fewer full scans than best improvement).
  void reduce_cost(Tour& t) {
    while (!out_of_time() && two_opt(t)) {
    }
    if (!out_of_time() && or_opt(t))
      while (!out_of_time() && two_opt(t)) {
      }
  }

  // Reverse seq[i..j]. Asymmetric costs: the reversed run costs the sum of
  // the backward edges, accumulated with j.
  bool two_opt(Tour& t) {
    bool any = false;
    for (std::size_t i = 1; i + 2 < t.seq.size(); ++i) {
      const auto& s = t.seq;
      if (!t.look[s[i]]) continue;
      const std::size_t len = s.size();
      double best = -noise_floor(t.cost);
      std::size_t bj = 0;
      double fwd = 0, bwd = 0;
      for (std::size_t j = i + 1; j + 1 < len; ++j) {
        fwd += at(s[j - 1], s[j]);
        bwd += at(s[j], s[j - 1]);
        if (bwd == OrienteeringProblem::kNoEdge) break;
        const double before = at(s[i - 1], s[i]) + fwd + at(s[j], s[j + 1]);
        const double after = at(s[i - 1], s[j]) + bwd + at(s[i], s[j + 1]);
        if (after - before < best) best = after - before, bj = j;
      }
      if (bj == 0) continue;  // look[s[i]] stays for or-opt, which clears it
      auto seq = s;
      std::reverse(seq.begin() + static_cast<std::ptrdiff_t>(i), seq.begin() + static_cast<std::ptrdiff_t>(bj) + 1);
      any |= commit(t, std::move(seq));
    }
    return any;
  }

  // Move a run of 1-3 nodes elsewhere, as it is or reversed.
  bool or_opt(Tour& t) {
    bool any = false;
    for (std::size_t i = 1; i + 1 < t.seq.size(); ++i) {
      const auto& s = t.seq;
      if (!t.look[s[i]]) continue;
      const std::size_t len = s.size();
      double best = -noise_floor(t.cost);
      std::size_t bl = 0, bk = 0;
      bool brev = false;
      for (std::size_t l = 1; l <= 3 && i + l < len; ++l) {
        const std::uint32_t prev = s[i - 1], first = s[i], last = s[i + l - 1], next = s[i + l];
        const double bridge = at(prev, next);
        if (bridge == OrienteeringProblem::kNoEdge) continue;
        double inner = 0, inner_rev = 0;
        for (std::size_t q = i; q + 1 < i + l; ++q) {
          inner += at(s[q], s[q + 1]);
          inner_rev += at(s[q + 1], s[q]);
        }
        const double removed = at(prev, first) + at(last, next) - bridge;
        for (std::size_t k = 0; k + 1 < len; ++k) {
          if (k + 1 >= i && k < i + l) continue;  // an edge touching the run
          const std::uint32_t a = s[k], b = s[k + 1];
          const double fwd = at(a, first) + at(last, b) - at(a, b) - removed;
          if (fwd < best) best = fwd, bl = l, bk = k, brev = false;
          if (l > 1) {
            const double rev = at(a, last) + at(first, b) - at(a, b) - removed + inner_rev - inner;
            if (rev < best) best = rev, bl = l, bk = k, brev = true;
          }
        }
      }
      if (bl == 0) {
        t.look[s[i]] = 0;
        continue;
      }
      std::vector<std::uint32_t> run(s.begin() + static_cast<std::ptrdiff_t>(i), s.begin() + static_cast<std::ptrdiff_t>(i + bl));
      if (brev) std::reverse(run.begin(), run.end());
      std::vector<std::uint32_t> seq;
      seq.reserve(len);
      for (std::size_t k = 0; k < len; ++k) {
        if (k >= i && k < i + bl) continue;
        seq.push_back(s[k]);
        if (k == bk) seq.insert(seq.end(), run.begin(), run.end());
      }
      any |= commit(t, std::move(seq));
    }
    return any;
  }

  // The best unvisited node by score per added cost, at its cheapest place.
  // `shake` > 0 (the refill after a perturbation) multiplies each ratio by a
  // random factor in [1, 1 + shake) and bars the nodes just removed: both
  // push the tour away from the local optimum it came from.
  bool insert_one(Tour& t, double shake) {
    const auto& s = t.seq;
    double best_ratio = -1;
    std::uint32_t bn = kNone;
    std::size_t bk = 0;
    for (std::uint32_t v = 0; v < n_; ++v) {
      if (!usable_[v] || t.in[v] || p_.score[v] == 0 || (shake > 0 && removed_[v])) continue;
      double cheapest = OrienteeringProblem::kNoEdge;
      std::size_t ck = 0;
      for (std::size_t k = 0; k + 1 < s.size(); ++k) {
        const double d = at(s[k], v) + at(v, s[k + 1]) - at(s[k], s[k + 1]);
        if (d < cheapest) cheapest = d, ck = k;
      }
      if (!fits(t.cost + cheapest)) continue;
      double ratio = cheapest <= 0 ? OrienteeringProblem::kNoEdge : static_cast<double>(p_.score[v]) / cheapest;
      if (shake > 0 && cheapest > 0) ratio *= 1 + shake * rng_.unit();
      if (ratio > best_ratio) best_ratio = ratio, bn = v, bk = ck;
    }
    std::uint32_t px = kNone, py = kNone;
    std::size_t pk = 0;
    if (!metric_ && best_pair(t, best_ratio, shake > 0, px, py, pk)) {
      auto seq = s;
      seq.insert(seq.begin() + static_cast<std::ptrdiff_t>(pk) + 1, {px, py});
      return commit(t, std::move(seq));
    }
    if (bn == kNone) return false;
    auto seq = s;
    seq.insert(seq.begin() + static_cast<std::ptrdiff_t>(bk) + 1, bn);
    return commit(t, std::move(seq));
  }

  // Two unvisited nodes next to each other with a better ratio than
  // `ratio`; one of them may score nothing (a bridge). Only for instances
  // that break the triangle inequality: elsewhere a pair fits only if its
  // scoring node fits alone, at a better ratio.
  bool best_pair(const Tour& t, double ratio, bool refill, std::uint32_t& bx, std::uint32_t& by, std::size_t& bk) const {
    const auto& s = t.seq;
    bool found = false;
    for (std::uint32_t u = 0; u < n_; ++u) {
      if (!usable_[u] || t.in[u] || p_.score[u] == 0 || (refill && removed_[u])) continue;
      for (std::uint32_t z = 0; z < n_; ++z) {
        if (!usable_[z] || t.in[z] || z == u || (p_.score[z] != 0 && z < u) || (refill && removed_[z])) continue;  // scoring pairs once
        const double gain = static_cast<double>(p_.score[u] + p_.score[z]);
        for (int order = 0; order < 2; ++order) {
          const std::uint32_t x = order ? z : u, y = order ? u : z;
          const double inner = at(x, y);
          if (inner == OrienteeringProblem::kNoEdge) continue;
          for (std::size_t k = 0; k + 1 < s.size(); ++k) {
            const double d = at(s[k], x) + inner + at(y, s[k + 1]) - at(s[k], s[k + 1]);
            if (!fits(t.cost + d)) continue;
            const double r = d <= 0 ? OrienteeringProblem::kNoEdge : gain / d;
            if (r > ratio) ratio = r, bx = x, by = y, bk = k, found = true;
          }
        }
      }
    }
    return found;
  }

  // Swap a visited node for an unvisited one of at least its score (more
  // score, or the same for less cost), the newcomer at its cheapest place.
  bool replace_one(Tour& t) {
    const auto& s = t.seq;
    const std::size_t len = s.size();
    if (len < 3) return false;
    Tour probe;  // only score and cost, for `better`
    probe.score = t.score;
    probe.cost = t.cost;
    std::uint32_t bu = kNone;
    std::size_t bi = 0, bk = 0;  // remove s[bi]; insert after position bk of the shortened sequence
    struct Slot {
      double d;
      std::size_t k;
    };
    for (std::uint32_t u = 0; u < n_; ++u) {
      if (!usable_[u] || t.in[u] || p_.score[u] == 0) continue;
      // The three cheapest places in the current tour: removing one node
      // spoils at most two of them.
      Slot top[3] = {{OrienteeringProblem::kNoEdge, 0}, {OrienteeringProblem::kNoEdge, 0}, {OrienteeringProblem::kNoEdge, 0}};
      for (std::size_t k = 0; k + 1 < len; ++k) {
        const double d = at(s[k], u) + at(u, s[k + 1]) - at(s[k], s[k + 1]);
        if (d < top[2].d) {
          top[2] = {d, k};
          if (top[2].d < top[1].d) std::swap(top[2], top[1]);
          if (top[1].d < top[0].d) std::swap(top[1], top[0]);
        }
      }
      for (std::size_t i = 1; i + 1 < len; ++i) {
        const std::uint32_t v = s[i];
        if (p_.score[v] > p_.score[u]) continue;
        const double without_v = t.cost - at(s[i - 1], v) - at(v, s[i + 1]);
        // In v's place (position i-1 once v is out; needs no bridge edge) ...
        double cost = without_v + at(s[i - 1], u) + at(u, s[i + 1]);
        std::size_t k = i - 1;
        // ... or into an untouched edge (positions after v shift by one).
        if (const double bridge = at(s[i - 1], s[i + 1]); bridge != OrienteeringProblem::kNoEdge)
          for (const auto& slot : top)
            if (slot.k != i - 1 && slot.k != i) {
              if (without_v + bridge + slot.d < cost) cost = without_v + bridge + slot.d, k = slot.k < i ? slot.k : slot.k - 1;
              break;  // top is sorted
            }
        Tour cand;
        cand.score = t.score - p_.score[v] + p_.score[u];
        cand.cost = cost;
        if (fits(cand.cost) && better(cand, probe)) {
          probe.score = cand.score;
          probe.cost = cand.cost;
          bu = u, bi = i, bk = k;
        }
      }
    }
    if (bu == kNone) return false;
    auto seq = s;
    seq.erase(seq.begin() + static_cast<std::ptrdiff_t>(bi));
    seq.insert(seq.begin() + static_cast<std::ptrdiff_t>(bk) + 1, bu);
    return commit(t, std::move(seq));
  }

  // Remove a random run of interior nodes (up to half of them; when
  // `long_run`, up to kLongRun if that is more: a short route may go
  // entirely); they are barred from the refill that follows.
  bool perturb(Tour& t, bool long_run) {
    const std::size_t interior = t.seq.size() - 2;
    if (interior == 0) return false;
    const std::size_t half = std::max<std::size_t>(1, static_cast<std::size_t>(static_cast<double>(interior) * kRunFraction + 0.5));
    const std::size_t longest = long_run ? std::min(interior, std::max(half, kLongRun)) : half;
    for (int attempt = 0; attempt < 4; ++attempt) {
      const auto k = 1 + rng_.below(static_cast<std::uint32_t>(longest));
      const auto i = 1 + rng_.below(static_cast<std::uint32_t>(interior - k + 1));
      auto seq = t.seq;
      seq.erase(seq.begin() + i, seq.begin() + i + k);
      std::fill(removed_.begin(), removed_.end(), 0);
      for (auto q = i; q < i + k; ++q) removed_[t.seq[q]] = 1;
      if (commit(t, std::move(seq))) return true;  // false: the bridge edge is missing or too long
    }
    std::fill(removed_.begin(), removed_.end(), 0);
    return false;
  }

  const OrienteeringProblem& p_;
  const OrienteeringOptions& o_;
  const std::uint32_t n_;
  SplitMix64 rng_;
  OrienteeringReach reach_;
  std::vector<std::uint32_t> old_prev_, old_next_;  // commit's scratch
  std::vector<char> usable_;
  std::size_t scoring_ = 0;  // usable nodes with a score
  bool metric_ = true;
  std::vector<char> removed_;  // by the last perturbation
  std::chrono::steady_clock::time_point t0_;
  bool timed_out_ = false;
};

}  // namespace

OrienteeringRoute solve_orienteering(const OrienteeringProblem& p, const OrienteeringOptions& o) {
  if (!problem_error(p).empty()) return {};
  return Heuristic(p, o).run();
}

std::vector<std::uint32_t> improve_route_cost(const OrienteeringProblem& p, std::vector<std::uint32_t> nodes, double time_limit_ms) {
  OrienteeringOptions o;
  o.time_limit_ms = time_limit_ms;
  return Heuristic(p, o).improve(std::move(nodes));
}

// ---- file formats ----------------------------------------------------------

namespace {

constexpr std::string_view kMagic = "excov-orienteering";

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

struct Line {
  std::size_t number = 0;  // 1-based
  std::vector<std::string_view> tokens;
};

// Lines with their tokens (split on blanks; CR, tabs and a missing final
// newline are fine); blank lines dropped, and '#' lines when `comments`.
std::vector<Line> split_lines(std::string_view text, bool comments) {
  std::vector<Line> out;
  std::size_t number = 0, pos = 0;
  while (pos < text.size()) {
    const std::size_t eol = std::min(text.find('\n', pos), text.size());
    const std::string_view raw = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++number;
    Line l{number, {}};
    std::size_t i = 0;
    while (i < raw.size()) {
      while (i < raw.size() && is_blank(raw[i])) ++i;
      const std::size_t b = i;
      while (i < raw.size() && !is_blank(raw[i])) ++i;
      if (i > b) l.tokens.push_back(raw.substr(b, i - b));
    }
    if (l.tokens.empty() || (comments && l.tokens[0].front() == '#')) continue;
    out.push_back(std::move(l));
  }
  return out;
}

class Parser {
 public:
  Parser(const std::string& name, std::uint32_t max_nodes) : name_(name), max_nodes_(max_nodes) {}

  Error bad(std::size_t line, std::string_view field, std::string_view expected, std::string_view got) const {
    return {ErrorCode::kInvalidTable, name_ + ":" + std::to_string(line) + ": field '" + std::string(field) +
                                          "': expected " + std::string(expected) + ", got '" + std::string(got) + "'"};
  }

  template <class T>
  static bool integer(std::string_view s, T& v) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    return r.ec == std::errc{} && r.ptr == s.data() + s.size();
  }
  // from_chars: locale-independent; reads "inf" and "infinity".
  static bool real(std::string_view s, double& v) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    return r.ec == std::errc{} && r.ptr == s.data() + s.size();
  }

  Result<OrienteeringProblem> ours(const std::vector<Line>& lines) {
    OrienteeringProblem p;
    std::size_t li = 0;
    const auto& head = lines[li++];
    if (head.tokens.size() != 2 || head.tokens[1] != "1")
      return bad(head.number, "version", "'excov-orienteering 1'", joined(head));
    // One "key value" line each, in this order.
    auto keyed = [&](std::string_view key, std::string_view& value) {
      if (li == lines.size() || lines[li].tokens.size() != 2 || lines[li].tokens[0] != key) return false;
      value = lines[li++].tokens[1];
      return true;
    };
    auto missing = [&](std::string_view key, std::string_view expected) -> Error {
      if (li == lines.size()) return bad(last_line(lines), key, expected, "end of file");
      return bad(lines[li].number, key, expected, joined(lines[li]));
    };
    std::string_view v;
    if (!keyed("size", v)) return missing("size", "'size N'");
    if (!integer(v, p.size) || p.size < 2) return bad(lines[li - 1].number, "size", "an integer >= 2", v);
    if (p.size > max_nodes_) return too_many(lines[li - 1].number, p.size);
    if (!keyed("start", v)) return missing("start", "'start S'");
    if (!integer(v, p.start) || p.start >= p.size)
      return bad(lines[li - 1].number, "start", "an integer < size = " + std::to_string(p.size), v);
    if (!keyed("end", v)) return missing("end", "'end E'");
    if (!integer(v, p.end) || p.end >= p.size || p.end == p.start)
      return bad(lines[li - 1].number, "end",
                 "an integer < size = " + std::to_string(p.size) + " and != start = " + std::to_string(p.start), v);
    if (!keyed("budget", v)) return missing("budget", "'budget B'");
    if (!real(v, p.budget) || !(p.budget >= 0)) return bad(lines[li - 1].number, "budget", "a number >= 0 or inf", v);

    const std::string n_values = std::to_string(p.size) + " values";
    if (li == lines.size() || lines[li].tokens[0] != "scores") return missing("scores", "'scores' and " + n_values);
    {
      const auto& l = lines[li++];
      if (l.tokens.size() != std::size_t{p.size} + 1)
        return bad(l.number, "scores", n_values, std::to_string(l.tokens.size() - 1) + " values");
      for (std::uint32_t i = 0; i < p.size; ++i) {
        std::uint64_t s = 0;
        if (!integer(l.tokens[i + 1], s))
          return bad(l.number, "scores[" + std::to_string(i) + "]", "an integer >= 0", l.tokens[i + 1]);
        p.score.push_back(s);
      }
    }
    if (li == lines.size() || lines[li].tokens.size() != 1 || lines[li].tokens[0] != "costs")
      return missing("costs", "'costs' alone, then " + std::to_string(p.size) + " rows");
    ++li;
    // Grown row by row: a file that claims a huge size runs out of lines
    // before it can make us allocate for it.
    for (std::uint32_t i = 0; i < p.size; ++i) {
      const std::string row = "costs[" + std::to_string(i) + "]";
      if (li == lines.size()) return bad(last_line(lines), row, n_values, "end of file");
      const auto& l = lines[li++];
      if (l.tokens.size() != p.size) return bad(l.number, row, n_values, std::to_string(l.tokens.size()) + " values");
      for (std::uint32_t j = 0; j < p.size; ++j) {
        double c = 0;
        if (!real(l.tokens[j], c) || !valid_cost(c))
          return bad(l.number, row + "[" + std::to_string(j) + "]", "a number >= 0 or inf", l.tokens[j]);
        p.cost.push_back(c);
      }
    }
    if (li != lines.size())
      return bad(lines[li].number, "costs", std::to_string(p.size) + " rows and nothing after them", joined(lines[li]));
    return checked(std::move(p));
  }

  Result<OrienteeringProblem> tsiligirides(const std::vector<Line>& lines) {
    OrienteeringProblem p;
    const auto& head = lines[0];
    if (head.tokens.size() != 2)
      return bad(head.number, "header", "'excov-orienteering 1' or Tsiligirides' 'Tmax P'", joined(head));
    if (!real(head.tokens[0], p.budget) || !(p.budget >= 0) || !std::isfinite(p.budget))
      return bad(head.number, "Tmax", "a finite number >= 0", head.tokens[0]);
    std::uint32_t paths = 0;
    if (!integer(head.tokens[1], paths) || paths != 1)
      return bad(head.number, "P", "1 (one path: the team orienteering problem is not supported)", head.tokens[1]);
    std::vector<double> x, y;
    if (lines.size() - 1 > max_nodes_) return too_many(lines[max_nodes_ + 1].number, lines.size() - 1);
    for (std::size_t li = 1; li < lines.size(); ++li) {
      const auto& l = lines[li];
      const std::string pt = "point " + std::to_string(li - 1);
      if (l.tokens.size() != 3) return bad(l.number, pt, "'x y score'", joined(l));
      double px = 0, py = 0;
      std::uint64_t s = 0;
      if (!real(l.tokens[0], px) || !std::isfinite(px)) return bad(l.number, pt + " x", "a finite number", l.tokens[0]);
      if (!real(l.tokens[1], py) || !std::isfinite(py)) return bad(l.number, pt + " y", "a finite number", l.tokens[1]);
      if (!integer(l.tokens[2], s)) return bad(l.number, pt + " score", "an integer >= 0", l.tokens[2]);
      x.push_back(px);
      y.push_back(py);
      p.score.push_back(s);
    }
    if (x.size() < 2)
      return bad(last_line(lines), "points", "at least 2 (start and end)", std::to_string(x.size()) + " points");
    p.size = static_cast<std::uint32_t>(x.size());
    p.start = 0;
    p.end = 1;
    p.cost.resize(std::size_t{p.size} * p.size);
    // Euclidean, not rounded; sqrt is correctly rounded, so the same bits everywhere.
    for (std::uint32_t i = 0; i < p.size; ++i)
      for (std::uint32_t j = 0; j < p.size; ++j) {
        const double dx = x[i] - x[j], dy = y[i] - y[j];
        p.cost[std::size_t{i} * p.size + j] = std::sqrt(dx * dx + dy * dy);
      }
    return checked(std::move(p));
  }

 private:
  // What the line-level checks cannot see (the total score's overflow).
  Result<OrienteeringProblem> checked(OrienteeringProblem p) const {
    if (auto e = problem_error(p); !e.empty()) return Error{ErrorCode::kInvalidTable, name_ + ": " + e};
    return p;
  }
  static std::size_t last_line(const std::vector<Line>& lines) { return lines.empty() ? 1 : lines.back().number; }
  static std::string joined(const Line& l) {
    std::string s;
    for (const auto t : l.tokens) {
      if (!s.empty()) s += ' ';
      s += t;
      if (s.size() > 60) return s.substr(0, 60) + "...";
    }
    return s;
  }

  // More nodes than the limit: the cost matrix (8 bytes a pair) is not built.
  Error too_many(std::size_t line, std::size_t n) const {
    return {ErrorCode::kInvalidTable,
            name_ + ":" + std::to_string(line) + ": field 'size': expected at most " + std::to_string(max_nodes_) +
                " nodes (a cost matrix of " + std::to_string(std::size_t{max_nodes_} * max_nodes_ * 8 >> 20) +
                " MiB; the reader's max_nodes raises it), got " + std::to_string(n)};
  }

  const std::string& name_;
  std::uint32_t max_nodes_;
};

void put(std::string& out, double v) {
  char buf[64];
  // %.17g, without the locale.
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
  out.append(buf, r.ptr);
}

}  // namespace

Result<OrienteeringProblem> parse_orienteering(std::string_view text, const std::string& name, std::uint32_t max_nodes) {
  Parser parser(name, max_nodes);
  // Comments are ours; Tsiligirides' files have none, and splitting twice is cheap.
  const auto ours = split_lines(text, true);
  if (!ours.empty() && ours[0].tokens[0] == kMagic) return parser.ours(ours);
  const auto lines = split_lines(text, false);
  if (lines.empty()) return parser.bad(1, "header", "'excov-orienteering 1' or Tsiligirides' 'Tmax P'", "empty file");
  return parser.tsiligirides(lines);
}

Result<OrienteeringProblem> read_orienteering(const std::string& path, std::uint32_t max_nodes) {
  std::error_code ec;
  const auto type = std::filesystem::status(path, ec).type();
  if (type == std::filesystem::file_type::directory) return Error{ErrorCode::kIo, path + ": expected a file, got a directory"};
  if (!ec && type != std::filesystem::file_type::regular && type != std::filesystem::file_type::not_found)
    return Error{ErrorCode::kIo, path + ": expected a regular file, got a FIFO, socket or device"};
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{ErrorCode::kIo, path + ": cannot open: " + std::strerror(errno)};
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return Error{ErrorCode::kIo, path + ": read error"};
  return parse_orienteering(ss.str(), path, max_nodes);
}

std::string write_orienteering(const OrienteeringProblem& p) {
  std::string out;
  out += kMagic;
  out += " 1\nsize " + std::to_string(p.size) + "\nstart " + std::to_string(p.start) + "\nend " + std::to_string(p.end) +
         "\nbudget ";
  put(out, p.budget);
  out += "\nscores";
  for (const auto s : p.score) out += ' ' + std::to_string(s);
  out += "\ncosts\n";
  // Row by row; whatever cost holds (an invalid problem reads back as an error, not a crash here).
  for (std::size_t i = 0; i < p.cost.size(); ++i) {
    put(out, p.cost[i]);
    out += p.size != 0 && (i + 1) % p.size == 0 ? '\n' : ' ';
  }
  return out;
}

}  // namespace excov
