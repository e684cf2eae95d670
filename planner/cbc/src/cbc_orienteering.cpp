// The orienteering MIP on CBC (cbc_orienteering.hpp). CBC 2.10's C++ API:
// an OsiClpSolverInterface loaded from a CoinPackedMatrix, a CbcModel on it,
// the warm start given by column name (CbcModel::setMIPStart, what CBC's C
// interface and python-mip use), then CbcMain0/CbcMain1, the stand-alone
// solver's defaults (preprocessing, cuts, heuristics) driven by arguments.
#include "excov/planner/cbc_orienteering.hpp"

#include <CbcModel.hpp>
#include <CbcSolver.hpp>
#include <CoinPackedMatrix.hpp>
#include <CoinPackedVector.hpp>
#include <OsiClpSolverInterface.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace excov {

namespace {

constexpr int kNoColumn = -1;

struct Model {
  std::vector<std::uint32_t> nodes;  // usable nodes, the ones with y and u columns
  std::vector<int> y, u;             // per problem node: its column, or kNoColumn
  struct Edge {
    std::uint32_t from, to;
  };
  std::vector<Edge> edges;  // column e is edges[e]
  std::vector<int> edge_of;  // per (from * size + to): its column, or kNoColumn
  int columns = 0;
};

// Columns: x for every edge some route within the budget can use, then y
// and u for every node some route can visit.
Model columns_of(const OrienteeringProblem& p, const OrienteeringReach& reach) {
  Model m;
  const std::uint32_t n = p.size;
  m.y.assign(n, kNoColumn);
  m.u.assign(n, kNoColumn);
  m.edge_of.assign(std::size_t{n} * n, kNoColumn);
  std::vector<char> in(n, 0);
  in[p.start] = in[p.end] = 1;
  for (std::uint32_t k = 0; k < n; ++k)
    if (reach.usable(p, k)) {
      in[k] = 1;
      m.nodes.push_back(k);
    }
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!in[i] || i == p.end) continue;
    for (std::uint32_t j = 0; j < n; ++j) {
      if (!in[j] || j == i || j == p.start) continue;
      const double c = p.at(i, j);
      if (c == OrienteeringProblem::kNoEdge ||
          !(reach.from_start[i] + c + reach.to_end[j] <= p.budget * (1 + 2 * kBudgetTolerance)))
        continue;
      m.edge_of[std::size_t{i} * n + j] = static_cast<int>(m.edges.size());
      m.edges.push_back({i, j});
    }
  }
  m.columns = static_cast<int>(m.edges.size());
  for (const auto k : m.nodes) m.y[k] = m.columns++;
  for (const auto k : m.nodes) m.u[k] = m.columns++;
  return m;
}

// The column values of a route (u: the position along it).
bool values_of(const OrienteeringProblem& p, const Model& m, const OrienteeringRoute& r, std::vector<double>& x) {
  x.assign(static_cast<std::size_t>(m.columns), 0);
  for (const auto k : m.nodes) x[static_cast<std::size_t>(m.u[k])] = 1;
  for (std::size_t i = 0; i + 1 < r.nodes.size(); ++i) {
    const int e = m.edge_of[std::size_t{r.nodes[i]} * p.size + r.nodes[i + 1]];
    if (e == kNoColumn) return false;  // pruned: cannot happen for a route within the budget
    x[static_cast<std::size_t>(e)] = 1;
  }
  for (std::size_t i = 1; i + 1 < r.nodes.size(); ++i) {
    const auto k = r.nodes[i];
    if (m.y[k] == kNoColumn) return false;
    x[static_cast<std::size_t>(m.y[k])] = 1;
    x[static_cast<std::size_t>(m.u[k])] = static_cast<double>(i);
  }
  return true;
}

// Following the chosen edges from the start; empty when they do not form one path.
std::vector<std::uint32_t> route_of(const OrienteeringProblem& p, const Model& m, const double* x) {
  std::vector<std::uint32_t> out(p.size, OrienteeringReach::kNoParent);
  for (std::size_t e = 0; e < m.edges.size(); ++e)
    if (x[e] > 0.5) {
      if (out[m.edges[e].from] != OrienteeringReach::kNoParent) return {};
      out[m.edges[e].from] = m.edges[e].to;
    }
  std::vector<std::uint32_t> seq{p.start};
  while (seq.back() != p.end) {
    const auto next = out[seq.back()];
    if (next == OrienteeringReach::kNoParent || seq.size() > p.size) return {};
    seq.push_back(next);
  }
  return seq;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Result<CbcResult> solve_orienteering_cbc(const OrienteeringProblem& p, const CbcOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (auto e = problem_error(p); !e.empty()) return Error{ErrorCode::kBadArgument, "problem: " + e};
  if (o.warm_start)
    if (auto e = route_error(p, *o.warm_start); !e.empty()) return Error{ErrorCode::kBadArgument, "warm start: " + e};
  if (!(o.time_limit_s > 0) || !std::isfinite(o.time_limit_s))
    return Error{ErrorCode::kBadArgument, "time_limit_s: expected a number > 0, got " + std::to_string(o.time_limit_s)};

  CbcResult res;
  const OrienteeringReach reach = orienteering_reach(p);
  if (!within_budget(reach.from_start[p.end], p.budget)) {
    res.proven_optimal = true;  // the cheapest start -> end path does not fit: no route at all
    res.status = "no route fits the budget";
    res.ms = ms_since(t0);
    return res;
  }
  const Model m = columns_of(p, reach);
  const double bonus = static_cast<double>(p.score[p.start] + p.score[p.end]);

  // Columns: bounds, objective (CBC minimises: -score), integrality.
  const auto nc = static_cast<std::size_t>(m.columns);
  std::vector<double> lo(nc, 0), hi(nc, 1), obj(nc, 0);
  const double mtz = static_cast<double>(m.nodes.size());
  for (const auto k : m.nodes) {
    obj[static_cast<std::size_t>(m.y[k])] = -static_cast<double>(p.score[k]);
    lo[static_cast<std::size_t>(m.u[k])] = 1;
    hi[static_cast<std::size_t>(m.u[k])] = std::max(1.0, mtz);
  }
  // Rows.
  CoinPackedMatrix rows(false, 0, 0);
  rows.setDimensions(0, m.columns);
  std::vector<double> rlo, rhi;
  auto add = [&](const CoinPackedVector& v, double l, double h) {
    rows.appendRow(v);
    rlo.push_back(l);
    rhi.push_back(h);
  };
  {
    CoinPackedVector out_of_start, into_end, budget;
    for (std::size_t e = 0; e < m.edges.size(); ++e) {
      if (m.edges[e].from == p.start) out_of_start.insert(static_cast<int>(e), 1);
      if (m.edges[e].to == p.end) into_end.insert(static_cast<int>(e), 1);
      budget.insert(static_cast<int>(e), p.at(m.edges[e].from, m.edges[e].to));
    }
    add(out_of_start, 1, 1);
    add(into_end, 1, 1);
    if (std::isfinite(p.budget)) add(budget, -COIN_DBL_MAX, p.budget * (1 + kBudgetTolerance));
  }
  std::vector<CoinPackedVector> in(p.size), out(p.size);
  for (std::size_t e = 0; e < m.edges.size(); ++e) {
    out[m.edges[e].from].insert(static_cast<int>(e), 1);
    in[m.edges[e].to].insert(static_cast<int>(e), 1);
  }
  for (const auto k : m.nodes) {
    in[k].insert(m.y[k], -1);  // in(k) - y_k = 0
    out[k].insert(m.y[k], -1);
    add(in[k], 0, 0);
    add(out[k], 0, 0);
  }
  for (std::size_t e = 0; e < m.edges.size(); ++e) {
    const auto [i, j] = m.edges[e];
    if (m.u[i] == kNoColumn || m.u[j] == kNoColumn) continue;
    CoinPackedVector v;  // u_i - u_j + m x_ij <= m - 1
    v.insert(m.u[i], 1);
    v.insert(m.u[j], -1);
    v.insert(static_cast<int>(e), mtz);
    add(v, -COIN_DBL_MAX, mtz - 1);
    if (i < j)
      if (const int back = m.edge_of[std::size_t{j} * p.size + i]; back != kNoColumn) {
        CoinPackedVector two;  // x_ij + x_ji <= 1
        two.insert(static_cast<int>(e), 1);
        two.insert(back, 1);
        add(two, -COIN_DBL_MAX, 1);
      }
  }

  OsiClpSolverInterface solver;
  solver.loadProblem(rows, lo.data(), hi.data(), obj.data(), rlo.data(), rhi.data());
  for (int c = 0; c < m.columns; ++c)
    if (c < static_cast<int>(m.edges.size()) + static_cast<int>(m.nodes.size())) solver.setInteger(c);
  if (!o.log) {
    solver.messageHandler()->setLogLevel(0);
    solver.getModelPtr()->setLogLevel(0);
  }
  CbcModel model(solver);
  if (!o.log) model.setLogLevel(0);

  std::vector<double> warm;
  bool warm_given = false;
  if (o.warm_start && values_of(p, m, *o.warm_start, warm)) {
    std::vector<std::string> names(nc);
    std::vector<const char*> name_ptrs(nc);
    for (std::size_t c = 0; c < nc; ++c) {
      names[c] = model.solver()->getColName(static_cast<int>(c));
      name_ptrs[c] = names[c].c_str();
    }
    model.setMIPStart(m.columns, name_ptrs.data(), warm.data());
    warm_given = true;
  }

  CbcSolverUsefulData data;
  data.noPrinting_ = !o.log;
  data.useSignalHandler_ = false;  // the caller's process: leave SIGINT alone
  CbcMain0(model, data);
  // Wall-clock limit, no threads, and no CglPreProcess: with a MIP start and
  // a short limit, CBC 2.10.8 crashes in CglPreProcess::postProcess (seen
  // on a Tsiligirides instance), and without it the Tsiligirides instances
  // solve faster and the limit is kept closely (docs/benchmarks.md).
  const std::string seconds = std::to_string(o.time_limit_s);
  const char* argv[] = {"excov",   "-log", o.log ? "1" : "0", "-timeMode", "elapsed", "-seconds", seconds.c_str(),
                        "-threads", "0",    "-preprocess",     "off",       "-solve",  "-quit"};
  CbcMain1(static_cast<int>(std::size(argv)), argv, model, [](CbcModel*, int) { return 0; }, data);

  res.nodes = static_cast<std::size_t>(std::max(0, model.getNodeCount()));
  res.proven_optimal = model.isProvenOptimal();
  const bool time_up = model.isSecondsLimitReached() || model.secondaryStatus() == 4;
  res.status = res.proven_optimal ? "optimal" : time_up ? "time limit" : "stopped (status " + std::to_string(model.status()) +
                                                                             ", secondary " + std::to_string(model.secondaryStatus()) + ")";
  // The bound in score units: CBC's lower bound on -score, rounded to the
  // integer it must be (scores are integers) within CBC's tolerance.
  const double lower = model.getBestPossibleObjValue();
  res.best_bound = bonus + std::floor(-lower + 1e-6);

  OrienteeringRoute found;
  if (model.bestSolution() && model.getNumCols() == m.columns) {
    found.nodes = route_of(p, m, model.bestSolution());
    found.score = route_score(p, found.nodes);
    found.cost = route_cost(p, found.nodes);
    if (const auto e = found.nodes.empty() ? std::string("no single path in CBC's edges") : route_error(p, found); !e.empty()) {
      res.status += "; CBC's route failed the check (" + e + ")";
      found = {};
      res.proven_optimal = false;
    }
  }
  if (o.warm_start && (found.nodes.empty() || found.score < o.warm_start->score)) {
    if (!found.nodes.empty() || !warm_given) res.status += "; the warm start kept";
    found = *o.warm_start;
  }
  res.route = std::move(found);
  if (res.proven_optimal) res.best_bound = static_cast<double>(res.route.score);
  res.ms = ms_since(t0);
  return res;
}

}  // namespace excov
