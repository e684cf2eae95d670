// What a planner keeps between replans: the state ids every search and
// cache of the planner uses (StateIndex: one numbering of the lattice's
// states), I(s) per state (GainCache), the unknown voxels per cell behind
// the bound on I(s) (GainBound; and a second one that also leaves out the
// sealed pockets, for the far goals), edge usability per state (EdgeCache) and
// the frontier voxels per block (FrontierIndex), and the labels I(s) reads,
// dense over the flight volume (GainLabels). Each is exact as long as every change
// of the map's labels is reported here: after each scan, map_observed()
// (from the map itself when it tracks its label changes, as VoxelMap does;
// else everything within the camera's range + 0.5 m of the scan's state),
// and map_changed(box) for any other change (a scan from off the lattice, a
// map merge). In level flight (no primitive changes height) the bounds
// count only the heights a frustum of the scans' height reaches. The
// planners' choices are the same with the caches as without; only faster. Standard library only.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "excov/planner/edge_cache.hpp"
#include "excov/planner/frontier_index.hpp"
#include "excov/planner/gain_bound.hpp"
#include "excov/planner/gain_cache.hpp"
#include "excov/planner/gain_labels.hpp"
#include "excov/planner/lattice.hpp"
#include "excov/planner/state_index.hpp"

namespace excov {

class PlannerCaches {
 public:
  // `volume`: the planner's flight volume (where GainBound counts).
  PlannerCaches(const Lattice& lattice, const KeyBox& volume)
      : index(lattice), gains(lattice.tables(), index), bounds(lattice.tables(), volume), labels(lattice.tables(), volume),
        edges(lattice, index),
        scan_reach_(static_cast<std::int32_t>((std::uint64_t{lattice.tables().metadata().depth_far_um} + kScanMarginUm +
                                               lattice.tables().voxel_size_um() - 1) /
                                              lattice.tables().voxel_size_um())),
        level_(level(lattice)) {
    if (camera_in_body(lattice.tables(), lattice.body())) far_bounds.emplace(lattice.tables(), volume, true);
  }
  PlannerCaches(const PlannerCaches&) = delete;
  PlannerCaches& operator=(const PlannerCaches&) = delete;

  // The map after a scan from `state` has been integrated into it.
  template <OccupancyMap M>
  void map_observed(M& map, LatticeState state) {
    if (level_) {  // no move changes height: every state the planner asks of is at this one's
      bounds.level_flight(state.position.z, state.position.z);
      if (far_bounds) far_bounds->level_flight(state.position.z, state.position.z);
    }
    if constexpr (LabelChangeTrackingMap<M>) {
      const LabelChanges c = map.take_label_changes();
      gains.invalidate(c.changed, c.opened);
      bounds.invalidate(c.changed);
      labels.invalidate(c.changed);
      if (far_bounds) far_bounds->invalidate(c.changed);
      edges.invalidate(c);
      frontier.invalidate(c.changed);
    } else {
      const VoxelKey r{scan_reach_, scan_reach_, scan_reach_};
      map_changed({state.position + VoxelKey{-r.x, -r.y, -r.z}, state.position + r});
    }
  }
  // The map's labels may have changed inside `box`, any way.
  void map_changed(const KeyBox& box) {
    const std::span<const KeyBox> changed(&box, 1);
    gains.invalidate(changed);
    bounds.invalidate(changed);
    labels.invalidate(changed);
    if (far_bounds) far_bounds->invalidate(changed);
    edges.invalidate(changed);
    frontier.invalidate(changed);
  }

  [[nodiscard]] std::size_t bytes() const {
    return index.bytes() + gains.bytes() + bounds.bytes() + labels.bytes() + (far_bounds ? far_bounds->bytes() : 0) +
           edges.bytes() + frontier.bytes();
  }

  // Declared first: the caches hold references to it. Not movable: they
  // point into it.
  StateIndex index;
  GainCache gains;
  GainBound bounds;
  GainLabels labels;
  EdgeCache edges;
  FrontierIndex frontier;
  // For the far goals: `bounds` with the sealed pockets left out too, when
  // the camera's voxels are in the body (else none); its first bound after
  // a change searches the volume.
  std::optional<GainBound> far_bounds;

 private:
  static constexpr std::uint64_t kScanMarginUm = 500000;  // the camera's offset and the sensor model's band
  static bool level(const Lattice& lattice) {
    for (const auto& p : lattice.tables().view().primitives())
      if (p.dz != 0) return false;
    return true;
  }
  std::int32_t scan_reach_;  // voxels: how far from its state a scan may change the map
  bool level_;               // no primitive changes height
};

}  // namespace excov
