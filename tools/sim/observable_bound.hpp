// The upper bound of any run's score: the exposed faces that the coverage
// metric would count from at least one lattice state reachable from the
// start by collision-free moves. No planner flying the lattice can observe
// a face outside this set, so a run's observed faces are always a subset,
// and "observed / observable" says how close a planner got to the best the
// lattice allows. Computed once per world and config (it renders every
// reachable state), and saved to a file to reuse.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <unordered_set>
#include <vector>

#include "config.hpp"
#include "coverage_metric.hpp"
#include "truth_lattice.hpp"
#include "world_grid.hpp"

namespace excov::sim {

// The config's signature without its sensor_model section (the canonical
// config's FNV-1a 64 with the sensor model at its defaults): the bound
// depends on the camera, the body, the lattice and the coverage rules, not
// on how the MAV maps, so tuning the sensor model keeps a cached bound.
std::uint64_t bound_signature(const gen::Config& config);

struct ObservableBound {
  std::uint64_t world_fingerprint = 0;  // WorldGrid::fingerprint()
  std::uint64_t config_signature = 0;   // bound_signature(config): what of the config the bound depends on
  std::uint64_t start_key = 0;          // start_key(first state's position): the start decides what is reachable
  std::uint64_t volume_key = 0;         // volume_key_of(flight volume): so does the flight volume
  std::size_t states = 0;               // reachable lattice states rendered
  std::size_t exposed_faces = 0;
  std::unordered_set<std::uint64_t> faces;  // CoverageMetric::key of each observable exposed face

  [[nodiscard]] bool observable(const Face& f) const { return faces.count(CoverageMetric::key(f)) != 0; }
  static std::uint64_t start_key_of(VoxelKey start) { return CoverageMetric::key({start, 0}); }
  static std::uint64_t volume_key_of(const KeyBox& v) {
    return CoverageMetric::key({v.min, 0}) * 0x100000001B3ull ^ CoverageMetric::key({v.max, 0});
  }
  [[nodiscard]] double percent() const {
    return exposed_faces ? 100.0 * static_cast<double>(faces.size()) / static_cast<double>(exposed_faces) : 0.0;
  }
};

// Called now and then with (states done, states total).
using BoundProgress = std::function<void(std::size_t, std::size_t)>;

// Renders every state of `states` with `metric` (its faces_seen) on `threads`
// threads and keeps the exposed faces seen.
ObservableBound compute_observable_bound(const WorldGrid& truth, const gen::Config& config, const CoverageMetric& metric,
                                         const std::vector<LatticeState>& states, unsigned threads,
                                         const BoundProgress& progress = {});

// compute_observable_bound over lattice.reachable({truth.start, yaw 0}),
// reusing `cache_path` when it holds the bound of this very world, start,
// flight volume and config
// (and writing it there otherwise; "" for no cache). *reused says which.
ObservableBound observable_bound(const TruthLattice& lattice, const gen::Config& config, const CoverageMetric& metric, unsigned threads, const std::string& cache_path,
                                 const BoundProgress& progress = {}, bool* reused = nullptr);

// A small binary file: magic, version, fingerprint, signature, start, volume, counts, then
// the sorted face keys, and a CRC-32C of all that. Written atomically.
void save_bound(const ObservableBound& b, const std::string& path);
// Throws BoundFileError naming the file and what is wrong (bad magic,
// size, checksum); the caller compares fingerprint and signature.
struct BoundFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// A sound bound file of another version (made by an older excov-sim, whose
// metric differed): a cache miss, not damage.
struct StaleBoundFile : BoundFileError {
  using BoundFileError::BoundFileError;
};
ObservableBound load_bound(const std::string& path);

}  // namespace excov::sim
