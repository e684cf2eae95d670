// The known-map reference: what a planner that knew the world beforehand
// could do on the same lattice, to measure planners against. It reads the
// truth, so it lives in the simulator, never in the runtime.
//
//  1. Views: a greedy set cover of the observable faces by reachable
//     lattice states, each state's faces rendered by the metric's own
//     renderer (the upper bound's, observable_bound.hpp), once each. Lazy
//     greedy: the state with the most faces not yet covered, its count
//     recounted when stale (submodular, so a stale count is an upper
//     bound). Ties go to the state a search from the start settles first,
//     so the views do not depend on the threads.
//     Then views whose every face another view also sees are dropped, the
//     last chosen first.
//  2. Distances: flight time between every two views (and from the start)
//     by lattice searches on the truth, the moves a planner would fly.
//  3. Order: an open tour over the views from the start (tour.hpp). Then
//     faces seen on the way: a view whose every face the rest of the
//     flight sees too (the states between views see faces as well) is
//     dropped, checked on the legs as they would be flown around it, the
//     greatest saving in flight time first; the rest is ordered again, and
//     so on until no view goes.
//  4. Flight: OraclePilot flies the tour leg by leg along cheapest lattice
//     paths, through the same simulator loop as every pilot, so the same
//     metric scores it.
// What it optimises: the number of views, then the order of those views.
// It does not trade a view's faces against its detour (a view far off that
// adds a few faces is kept), and views are whole lattice states, so it is
// a reference, not a proven optimum of flight time.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "config.hpp"
#include "coverage_metric.hpp"
#include "excov/planner/tour.hpp"
#include "pilot.hpp"
#include "truth_lattice.hpp"

namespace excov::sim {

struct OracleOptions {
  unsigned threads = 2;
  // A view is chosen only while it adds at least this many faces (1: until
  // every observable face is covered).
  std::size_t min_new_faces = 1;
  // Memory for every candidate's face list (compressed), so that the greedy
  // re-counts without rendering again; lists beyond it are rendered again.
  std::size_t cache_bytes = std::size_t{2} << 30;
  TourOptions tour;
  // (stage, done, total): "rendering", "covering", "distances", "ordering".
  std::function<void(const std::string&, std::size_t, std::size_t)> progress;
};

struct OraclePlan {
  LatticeState start{};
  std::vector<LatticeState> views;         // in tour order
  std::vector<std::uint64_t> claimed;      // CoverageMetric keys the views see together, ascending
  std::size_t candidates = 0;              // reachable states considered
  std::size_t renders = 0;                 // states rendered, counts and re-evaluations together
  std::size_t dropped = 0;                 // views the reverse pass found redundant
  std::size_t dropped_en_route = 0;        // views whose faces the flight between the others sees
  std::size_t cache_bytes = 0;             // the face lists kept
  double tour_ms = 0;                      // the tour's flight time by the lattice distances
  double cover_s = 0, distances_s = 0, order_s = 0;  // wall time of each stage
};

// The views and their order for `lattice`'s world from its start (yaw 0).
OraclePlan plan_oracle(const TruthLattice& lattice, const gen::Config& config, const CoverageMetric& metric,
                       const OracleOptions& o = {});

// oracle.json: the plan's figures and its views in tour order (voxel key
// and yaw bin each).
std::string to_json(const OraclePlan& plan);

// Flies a plan's views in order along cheapest lattice paths on the truth;
// stops when the last view is reached.
class OraclePilot final : public Pilot {
 public:
  OraclePilot(const TruthLattice& truth, OraclePlan plan);
  ~OraclePilot() override;
  [[nodiscard]] std::string name() const override { return "oracle"; }
  std::optional<PrimitiveId> next(VoxelMap& map, LatticeState state) override;
  [[nodiscard]] std::string stop_reason() const override { return reason_; }
  [[nodiscard]] std::size_t replans() const override { return legs_; }
  [[nodiscard]] const OraclePlan& plan() const { return plan_; }

 private:
  struct Search;
  const TruthLattice& truth_;
  OraclePlan plan_;
  std::unique_ptr<Search> search_;
  std::size_t target_ = 0, legs_ = 0;
  std::vector<PrimitiveId> path_;  // the current leg's remaining moves, next last
  std::string reason_;
};

}  // namespace excov::sim
