#include "observable_bound.hpp"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "depth_camera.hpp"
#include "parallel_for.hpp"
#include "excov/format/crc32c.hpp"
#include "excov/format/writer.hpp"
#include "provenance.hpp"

namespace excov::sim {

std::uint64_t bound_signature(const gen::Config& config) {
  gen::Config c = config;
  c.sensor = {};
  return gen::config_signature(c);
}

ObservableBound compute_observable_bound(const WorldGrid& truth, const gen::Config& config, const CoverageMetric& metric,
                                         const std::vector<LatticeState>& states, unsigned threads,
                                         const BoundProgress& progress) {
  ObservableBound b;
  b.world_fingerprint = truth.fingerprint();
  b.config_signature = bound_signature(config);
  b.start_key = ObservableBound::start_key_of(states.empty() ? truth.start : states.front().position);
  b.states = states.size();
  b.exposed_faces = metric.exposed_count();
  std::atomic<std::size_t> done{0};
  std::vector<std::unordered_set<std::uint64_t>> local(std::max(1u, threads));  // a set a thread, merged after
  parallel_for(states.size(), threads, [&](std::size_t i, unsigned t) {
    const auto& s = states[i];
    for (const Face& f : metric.faces_seen(lattice_camera_pose(config, s.position, s.yaw.value())))
      if (metric.exposed(f)) local[t].insert(CoverageMetric::key(f));
    const std::size_t d = done.fetch_add(1) + 1;
    if (t == 0 && progress && d % 64 == 0) progress(d, states.size());  // the caller's thread reports
  });
  for (const auto& l : local) b.faces.insert(l.begin(), l.end());
  if (progress) progress(states.size(), states.size());
  return b;
}

ObservableBound observable_bound(const TruthLattice& lattice, const gen::Config& config, const CoverageMetric& metric, unsigned threads,
                                 const std::string& cache_path, const BoundProgress& progress, bool* reused) {
  const WorldGrid& truth = lattice.truth();
  const std::uint64_t volume_key = ObservableBound::volume_key_of(lattice.volume());
  if (reused) *reused = false;
  if (!cache_path.empty() && std::filesystem::exists(cache_path)) {
    ObservableBound b;
    try {
      b = load_bound(cache_path);  // a damaged cache is an error, not silently redone
    } catch (const StaleBoundFile&) {
      b.world_fingerprint = ~truth.fingerprint();  // another version's: recompute and replace it
    }
    if (b.world_fingerprint == truth.fingerprint() && b.config_signature == bound_signature(config) &&
        b.start_key == ObservableBound::start_key_of(truth.start) && b.volume_key == volume_key &&
        b.exposed_faces == metric.exposed_count()) {
      if (reused) *reused = true;
      return b;
    }
  }
  const auto states = lattice.reachable({truth.start, YawBin(0)});
  ObservableBound b = compute_observable_bound(truth, config, metric, states, threads, progress);
  b.volume_key = volume_key;
  if (!cache_path.empty()) save_bound(b, cache_path);
  return b;
}

namespace {
constexpr char kMagic[8] = {'\x89', 'E', 'X', 'B', 'N', 'D', '\r', '\n'};
// 2: the start joined the key; 3: the metric draws faces nearer than the
// near plane; 4: the flight volume joined the key.
constexpr std::uint32_t kVersion = 4;
// magic, version, reserved, fingerprint, signature, start, volume, states, exposed, count; keys; crc
constexpr std::size_t kHead = 8 + 4 + 4 + 8 * 7;

void put64(std::vector<unsigned char>& v, std::uint64_t x) {
  for (int i = 0; i < 8; ++i) v.push_back(static_cast<unsigned char>(x >> (8 * i)));
}
std::uint64_t get64(const unsigned char* p) {
  std::uint64_t x = 0;
  for (int i = 7; i >= 0; --i) x = x << 8 | p[i];
  return x;
}
}  // namespace

void save_bound(const ObservableBound& b, const std::string& path) {
  std::vector<std::uint64_t> keys(b.faces.begin(), b.faces.end());
  std::sort(keys.begin(), keys.end());  // the same bound gives the same bytes
  std::vector<unsigned char> v(kMagic, kMagic + 8);
  for (int i = 0; i < 4; ++i) v.push_back(static_cast<unsigned char>(kVersion >> (8 * i)));
  v.insert(v.end(), 4, 0);
  put64(v, b.world_fingerprint);
  put64(v, b.config_signature);
  put64(v, b.start_key);
  put64(v, b.volume_key);
  put64(v, b.states);
  put64(v, b.exposed_faces);
  put64(v, keys.size());
  for (auto k : keys) put64(v, k);
  const std::uint32_t crc = format::crc32c(v.data(), v.size());
  for (int i = 0; i < 4; ++i) v.push_back(static_cast<unsigned char>(crc >> (8 * i)));
  format::TableWriter::write_file_atomically(path, std::span<const std::byte>(reinterpret_cast<const std::byte*>(v.data()), v.size()));
}

ObservableBound load_bound(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BoundFileError(path + ": cannot open");
  const std::vector<unsigned char> v((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto bad = [&](const std::string& why) { return BoundFileError(path + ": not a valid bound file: " + why); };
  if (v.size() < kHead + 4) throw bad("size " + std::to_string(v.size()) + " is below the " + std::to_string(kHead + 4) + "-byte minimum");
  if (std::memcmp(v.data(), kMagic, 8) != 0) throw bad("bad magic");
  const std::uint32_t version = v[8] | v[9] << 8 | v[10] << 16 | static_cast<std::uint32_t>(v[11]) << 24;
  if (version != kVersion)
    throw StaleBoundFile(path + ": bound file of version " + std::to_string(version) + ", expected " + std::to_string(kVersion));
  const std::uint64_t count = get64(&v[kHead - 8]);
  if (count > (v.size() - kHead - 4) / 8 || v.size() != kHead + 8 * count + 4)
    throw bad("size " + std::to_string(v.size()) + " does not match its face count " + std::to_string(count));
  const std::uint32_t stored = v[v.size() - 4] | v[v.size() - 3] << 8 | v[v.size() - 2] << 16 |
                               static_cast<std::uint32_t>(v[v.size() - 1]) << 24;
  if (format::crc32c(v.data(), v.size() - 4) != stored) throw bad("checksum mismatch");
  ObservableBound b;
  b.world_fingerprint = get64(&v[16]);
  b.config_signature = get64(&v[24]);
  b.start_key = get64(&v[32]);
  b.volume_key = get64(&v[40]);
  b.states = get64(&v[48]);
  b.exposed_faces = get64(&v[56]);
  for (std::uint64_t i = 0; i < count; ++i) b.faces.insert(get64(&v[kHead + 8 * i]));
  if (b.faces.size() > b.exposed_faces) throw bad("more observable faces than exposed ones");
  return b;
}

}  // namespace excov::sim
