// Query speed on the reference table and a half-explored office map, against
// float references and literal implementations of the paper's Alg. 1 and 2,
// all in the same run. Figures go to docs/benchmarks.md.
//
//   ./build/tools/bench_queries [--benchmark_repetitions=5 ...]
// The reference table is generated into a temporary file on start.
#include <benchmark/benchmark.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <span>
#include <unordered_set>
#include <vector>

#include "config.hpp"
#include "excov/format/writer.hpp"
#include "excov/runtime/queries.hpp"
#include "office_map.hpp"
#include "table_builder.hpp"

namespace {

using namespace excov;

struct World {
  std::filesystem::path path;
  Tables tables;
  VoxelMap map;
  std::vector<LatticeState> states;  // at the explored/unknown boundary, all yaws
  static World& get() {
    static std::unique_ptr<World> w = make();
    return *w;
  }
  static std::unique_ptr<World> make() {
    const auto cfg = gen::load_config(std::string(EXCOV_SOURCE_DIR) + "/data/configs/reference.yaml");
    const auto built = gen::build_table(cfg);
    auto path = std::filesystem::temp_directory_path() / ("excov-bench-" + std::to_string(::getpid()) + ".excov");
    format::TableWriter::write_file_atomically(
        path, {reinterpret_cast<const std::byte*>(built.image.data()), built.image.size() * 8});
    auto t = Tables::open(path.string());
    // The mapping keeps the bytes; unlinked now, nothing is left behind even
    // when the benchmark is interrupted.
    std::error_code ec;
    std::filesystem::remove(path, ec);
    if (!t) throw std::runtime_error(t.error().message);
    const auto voxel_um = t->voxel_size_um();
    auto w = std::unique_ptr<World>(new World{path, std::move(t.value()), bench::half_explored_office(voxel_um), {}});
    for (std::uint16_t y = 0; y < w->tables.yaw_count(); ++y) w->states.push_back({{80, 40, 10}, YawBin(y)});
    return w;
  }
  ~World() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
};

// ---- references -------------------------------------------------------------

// Camera centre of a state in voxel units, from the table (frustum record, rotated).
std::array<double, 3> camera_centre(const Tables& t, LatticeState s) {
  const auto& y = t.yaw(s.yaw);
  int cx = y.frustum->record->camera_um[0], cy = y.frustum->record->camera_um[1];
  format::rotate_quarter(cx, cy, y.quarter_turns);
  const double s_um = t.voxel_size_um();
  return {s.position.x + 0.5 + cx / s_um, s.position.y + 0.5 + cy / s_um,
          s.position.z + 0.5 + y.frustum->record->camera_um[2] / s_um};
}

// I(s) by float ray marching (3D DDA from the camera to each voxel centre)
// through the gathered box: the ray casting the paper avoids.
std::uint32_t information_gain_ray_marching(const VoxelMap& map, const Tables& t, LatticeState s, std::vector<std::uint8_t>& box,
                                            std::vector<std::uint8_t>& /*unused*/) {
  const auto& y = t.yaw(s.yaw);
  const KeyBox b{s.position + y.box.min, s.position + y.box.max};
  box.resize(y.box_volume());
  map.gather(b, box.data());
  const auto c = camera_centre(t, s);
  auto cell = [&](int x, int yy, int z) -> std::size_t {
    return (std::size_t(z - b.min.z) * y.size_y + (yy - b.min.y)) * y.size_x + (x - b.min.x);
  };
  std::uint32_t gain = 0;
  const std::size_t own = b.contains({int(std::floor(c[0])), int(std::floor(c[1])), int(std::floor(c[2]))})
                              ? cell(int(std::floor(c[0])), int(std::floor(c[1])), int(std::floor(c[2])))
                              : SIZE_MAX;  // the camera's voxel never blocks
  for (std::size_t v = 0; v < y.dense_index.size(); ++v) {
    if (y.frustum->is_occluder(v)) continue;  // counted: V_psi only
    const std::size_t target = y.dense_index[v];
    if ((box[target] & 3) != 0) continue;
    const VoxelKey k = s.position + rotated_offset(y.frustum->voxels.records[v], y.quarter_turns);
    const double e[3] = {k.x + 0.5, k.y + 0.5, k.z + 0.5};
    double d[3], tmax[3], tdelta[3];
    int p[3] = {int(std::floor(c[0])), int(std::floor(c[1])), int(std::floor(c[2]))}, step[3];
    for (int a = 0; a < 3; ++a) {
      d[a] = e[a] - c[a];
      step[a] = d[a] > 0 ? 1 : -1;
      tdelta[a] = d[a] != 0 ? std::fabs(1.0 / d[a]) : 1e300;
      const double next = d[a] > 0 ? p[a] + 1 - c[a] : c[a] - p[a];
      tmax[a] = d[a] != 0 ? next * tdelta[a] : 1e300;
    }
    bool blocked = false;
    for (;;) {
      const int a = tmax[0] < tmax[1] ? (tmax[0] < tmax[2] ? 0 : 2) : (tmax[1] < tmax[2] ? 1 : 2);
      if (tmax[a] >= 1.0) break;
      p[a] += step[a];
      tmax[a] += tdelta[a];
      if (!b.contains({p[0], p[1], p[2]})) continue;  // near the camera, outside every frustum voxel
      const std::size_t i = cell(p[0], p[1], p[2]);
      if (i == target) break;
      if (i != own && (box[i] & 3) == 2) {  // any occupied voxel: V_psi, occluder or neither
        blocked = true;
        break;
      }
    }
    gain += !blocked;
  }
  return gain;
}

// Literal Alg. 1: map lookup per voxel, mark O(v) of every occupied v, count.
std::uint32_t information_gain_paper(const VoxelMap& map, const Tables& t, LatticeState s, std::vector<std::uint8_t>& occluded,
                                     std::vector<Label>& labels) {
  const auto& y = t.yaw(s.yaw);
  const auto& f = *y.frustum;
  const std::size_t n = f.voxels.records.size();
  labels.resize(n);
  occluded.assign(n, 0);
  for (std::size_t v = 0; v < n; ++v) {
    labels[v] = map.label(s.position + rotated_offset(f.voxels.records[v], y.quarter_turns));
    if (labels[v] == Label::kOccupied)
      for (auto u : f.occluded_by(v)) occluded[u] = 1;
  }
  std::uint32_t gain = 0;
  for (std::size_t v = 0; v < n; ++v) gain += labels[v] == Label::kUnknown && !occluded[v] && !f.is_occluder(v);
  return gain;
}

// Literal Alg. 2: per-pixel buffer of face ids, then one pass over faces.
std::uint32_t coverage_paper(const VoxelMap& map, const Tables& t, LatticeState s, std::vector<std::int32_t>& buf,
                             std::vector<std::uint8_t>& hit) {
  const auto& y = t.yaw(s.yaw);
  const auto& f = *y.frustum;
  const auto& m = t.metadata();
  buf.assign(std::size_t{m.image_width} * m.image_height, -1);
  hit.assign(f.faces.records.size(), 0);
  for (std::uint32_t v = 0; v < f.record->coverage_voxel_count; ++v) {
    const VoxelKey k = s.position + rotated_offset(f.voxels.records[v], y.quarter_turns);
    if (map.label(k) != Label::kOccupied) continue;
    for (std::uint32_t fi = f.face_begin(v); fi < f.voxels.records[v].face_end; ++fi) {
      const unsigned wd = static_cast<unsigned>(format::rotate_quarter(format::FaceDir(f.faces.records[fi].dir), y.quarter_turns));
      VoxelKey nb = k;
      (wd / 2 == 0 ? nb.x : wd / 2 == 1 ? nb.y : nb.z) += wd % 2 ? 1 : -1;
      if (map.label(nb) == Label::kOccupied) continue;
      for (const auto& sp : f.spans_of_face(fi))
        for (unsigned x = sp.x_begin; x < sp.x_end; ++x) {
          auto& px = buf[std::size_t{sp.row} * m.image_width + x];
          if (px < 0) px = static_cast<std::int32_t>(fi);
        }
    }
  }
  for (auto px : buf)
    if (px >= 0) hit[static_cast<std::size_t>(px)] = 1;
  std::uint32_t n = 0;
  for (std::uint32_t v = 0; v < f.record->coverage_voxel_count; ++v) {
    const VoxelKey k = s.position + rotated_offset(f.voxels.records[v], y.quarter_turns);
    for (std::uint32_t fi = f.face_begin(v); fi < f.voxels.records[v].face_end; ++fi)
      if (hit[fi] && (f.faces.records[fi].flags & format::kFaceGood)) {
        const unsigned wd = static_cast<unsigned>(format::rotate_quarter(format::FaceDir(f.faces.records[fi].dir), y.quarter_turns));
        n += !(map.observed_faces(k) & (1u << wd));
      }
  }
  return n;
}

// C(s|S) by a float z-buffer: project every face of every occupied voxel in
// the frustum with the pinhole model, depth-test every pixel centre.
std::uint32_t coverage_z_buffer(const VoxelMap& map, const Tables& t, LatticeState s, std::vector<float>& depth,
                                std::vector<std::int32_t>& owner, std::vector<std::pair<VoxelKey, int>>& faces,
                                std::vector<char>& good) {
  const auto& y = t.yaw(s.yaw);
  const auto& m = t.metadata();
  const int W = m.image_width, H = m.image_height;
  const double fpx = 525, cx = 319.5, cy = 239.5;  // reference intrinsics
  const double theta = m.theta_max_udeg * 1e-6 * M_PI / 180, cov = m.coverage_far_um / double(m.voxel_size_um);
  const auto c = camera_centre(t, s);
  const double ang = t.view().yaws()[s.yaw.value()].angle_udeg * 1e-6 * M_PI / 180;
  const double ax[3][3] = {{std::sin(ang), -std::cos(ang), 0}, {0, 0, -1}, {std::cos(ang), std::sin(ang), 0}};
  depth.assign(std::size_t(W) * H, 1e30f);
  owner.assign(std::size_t(W) * H, -1);
  faces.clear();
  good.clear();
  for (const auto& r : y.frustum->voxels.records) {
    const VoxelKey k = s.position + rotated_offset(r, y.quarter_turns);
    if (map.label(k) != Label::kOccupied) continue;
    const double kc[3] = {k.x + 0.5, k.y + 0.5, k.z + 0.5};
    const double dc = std::sqrt((kc[0] - c[0]) * (kc[0] - c[0]) + (kc[1] - c[1]) * (kc[1] - c[1]) + (kc[2] - c[2]) * (kc[2] - c[2]));
    if (dc >= cov) continue;
    // Depth of the centre: nearer than the near plane, its faces hide but never count.
    const double near = m.depth_near_um / double(m.voxel_size_um);
    const double zc = (kc[0] - c[0]) * ax[2][0] + (kc[1] - c[1]) * ax[2][1] + (kc[2] - c[2]) * ax[2][2];
    const int kk[3] = {k.x, k.y, k.z};
    for (int dir = 0; dir < 6; ++dir) {
      const int a = dir / 2;
      const bool pos = dir & 1;
      const double plane = pos ? kk[a] + 1 : kk[a];
      if (!(pos ? c[a] > plane : c[a] < plane)) continue;
      VoxelKey nb = k;
      (a == 0 ? nb.x : a == 1 ? nb.y : nb.z) += pos ? 1 : -1;
      if (map.label(nb) == Label::kOccupied) continue;
      double q[4][2];
      const int b = (a + 1) % 3, cc = (a + 2) % 3, bs[4] = {0, 1, 1, 0}, cs[4] = {0, 0, 1, 1};
      double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
      bool behind = false;  // a corner behind the camera: a voxel beside it, in the body (free on this map)
      for (int i = 0; i < 4; ++i) {
        double p[3];
        p[a] = plane;
        p[b] = kk[b] + bs[i];
        p[cc] = kk[cc] + cs[i];
        const double rr[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
        const double X = rr[0] * ax[0][0] + rr[1] * ax[0][1] + rr[2] * ax[0][2];
        const double Y = rr[0] * ax[1][0] + rr[1] * ax[1][1] + rr[2] * ax[1][2];
        const double Zc = rr[0] * ax[2][0] + rr[1] * ax[2][1] + rr[2] * ax[2][2];
        behind = behind || Zc <= 1e-9;
        q[i][0] = fpx * X / Zc + cx;
        q[i][1] = fpx * Y / Zc + cy;
        u0 = std::min(u0, q[i][0]); u1 = std::max(u1, q[i][0]); v0 = std::min(v0, q[i][1]); v1 = std::max(v1, q[i][1]);
      }
      if (behind) continue;
      const double area2 = (q[2][0] - q[0][0]) * (q[3][1] - q[1][1]) - (q[3][0] - q[1][0]) * (q[2][1] - q[0][1]);
      const double sg = area2 > 0 ? 1 : -1;
      const int id = static_cast<int>(faces.size());
      int count = 0;
      for (int py = std::max(0, int(std::floor(v0))); py <= std::min(H - 1, int(std::ceil(v1))); ++py)
        for (int px = std::max(0, int(std::floor(u0))); px <= std::min(W - 1, int(std::ceil(u1))); ++px) {
          bool in = true;
          for (int i = 0; i < 4 && in; ++i)
            in = sg * ((q[(i + 1) % 4][0] - q[i][0]) * (py - q[i][1]) - (q[(i + 1) % 4][1] - q[i][1]) * (px - q[i][0])) >= 0;
          if (!in) continue;
          ++count;
          const double x = (px - cx) / fpx, yy = (py - cy) / fpx;
          const double dw = x * ax[0][a] + yy * ax[1][a] + ax[2][a];
          const float tt = static_cast<float>((plane - c[a]) / dw);
          auto& dd = depth[std::size_t(py) * W + px];
          if (tt < dd) {
            dd = tt;
            owner[std::size_t(py) * W + px] = id;
          }
        }
      faces.push_back({k, dir});
      const double n_dot = (pos ? 1 : -1) * (c[a] - kc[a]);
      good.push_back(zc > near && std::acos(n_dot / dc) < theta && count >= int(m.min_face_pixels));
    }
  }
  std::vector<char> vis(faces.size(), 0);
  for (auto o : owner)
    if (o >= 0) vis[static_cast<std::size_t>(o)] = 1;
  std::uint32_t n = 0;
  for (std::size_t i = 0; i < faces.size(); ++i)
    n += vis[i] && good[i] && !(map.observed_faces(faces[i].first) & (1u << faces[i].second));
  return n;
}

// ---- benchmarks ---------------------------------------------------------------

// The fast queries, cycling through the 16 yaws at the boundary state.
template <class Query>
void sweep(benchmark::State& st, Query query) {
  auto& w = World::get();
  QueryScratch scratch(w.tables);
  std::size_t i = 0;
  std::uint64_t sum = 0;
  for (auto _ : st) {
    auto r = query(w.map, w.tables, w.states[i++ % w.states.size()], scratch);
    benchmark::DoNotOptimize(sum += r.value());
  }
  st.counters["gain_avg"] = double(sum) / double(st.iterations());
}
void BM_InformationGain(benchmark::State& st) { sweep(st, information_gain<VoxelMap>); }
// Goal selection's floored walk: the argument is the floor (a candidate that
// cannot beat it need not be counted to the end).
void BM_InformationGainAbove(benchmark::State& st) {
  const auto floor = static_cast<std::uint32_t>(st.range(0));
  sweep(st, [floor](const VoxelMap& m, const Tables& t, LatticeState s, QueryScratch& q) {
    return information_gain_above(m, t, s, floor, q);
  });
}
BENCHMARK(BM_InformationGainAbove)->Arg(50)->Arg(500)->Arg(3000)->Unit(benchmark::kMicrosecond);
void BM_CoverageGain(benchmark::State& st) { sweep(st, coverage_gain<VoxelMap>); }
// One state over and over: the table's part stays in cache (best case).
template <class Query>
void same_state(benchmark::State& st, Query query) {
  auto& w = World::get();
  QueryScratch scratch(w.tables);
  const auto s = w.states[static_cast<std::size_t>(st.range(0))];
  for (auto _ : st) benchmark::DoNotOptimize(query(w.map, w.tables, s, scratch).value());
}
void BM_InformationGain_SameState(benchmark::State& st) { same_state(st, information_gain<VoxelMap>); }
void BM_CoverageGain_SameState(benchmark::State& st) { same_state(st, coverage_gain<VoxelMap>); }
BENCHMARK(BM_InformationGain_SameState)->Arg(3)->Arg(12)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CoverageGain_SameState)->Arg(3)->Unit(benchmark::kMicrosecond);
void BM_InformationGain_PaperAlg1(benchmark::State& st) {
  auto& w = World::get();
  std::vector<std::uint8_t> occ;
  std::vector<Label> labels;
  std::size_t i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(information_gain_paper(w.map, w.tables, w.states[i++ % w.states.size()], occ, labels));
}
void BM_InformationGain_FloatRayMarching(benchmark::State& st) {
  auto& w = World::get();
  std::vector<std::uint8_t> box, inf;
  std::size_t i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(information_gain_ray_marching(w.map, w.tables, w.states[i++ % w.states.size()], box, inf));
}
void BM_CoverageGain_PaperAlg2(benchmark::State& st) {
  auto& w = World::get();
  std::vector<std::int32_t> buf;
  std::vector<std::uint8_t> hit;
  std::size_t i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(coverage_paper(w.map, w.tables, w.states[i++ % w.states.size()], buf, hit));
}
void BM_CoverageGain_FloatZBuffer(benchmark::State& st) {
  auto& w = World::get();
  std::vector<float> depth;
  std::vector<std::int32_t> owner;
  std::vector<std::pair<VoxelKey, int>> faces;
  std::vector<char> good;
  std::size_t i = 0;
  for (auto _ : st)
    benchmark::DoNotOptimize(coverage_z_buffer(w.map, w.tables, w.states[i++ % w.states.size()], depth, owner, faces, good));
}
// The map half of a query alone: copying the frustum's box out of the VoxelMap.
void BM_GatherBox(benchmark::State& st) {
  auto& w = World::get();
  std::vector<std::uint8_t> box(w.tables.max_box_volume());
  std::size_t i = 0;
  for (auto _ : st) {
    const auto& s = w.states[i++ % w.states.size()];
    const auto& y = w.tables.yaw(s.yaw);
    w.map.gather({s.position + y.box.min, s.position + y.box.max}, box.data());
    benchmark::DoNotOptimize(box.data());
  }
}
BENCHMARK(BM_GatherBox)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InformationGain)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InformationGain_PaperAlg1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InformationGain_FloatRayMarching)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CoverageGain)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CoverageGain_PaperAlg2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CoverageGain_FloatZBuffer)->Unit(benchmark::kMicrosecond);

// Bytes a query reads (table records + gathered map box + scratch), averaged
// over the yaws, and the table's resident size after one sweep of queries.
void report_memory() {
  auto& w = World::get();
  const auto& t = w.tables;
  QueryScratch scratch(t);
  double ig = 0, cg = 0;
  for (const auto& s : w.states) {
    const auto& y = t.yaw(s.yaw);
    const auto& f = *y.frustum;
    std::vector<std::uint8_t> box(y.box_volume());
    w.map.gather({s.position + y.box.min, s.position + y.box.max}, box.data());
    std::size_t occ_entries = 0;
    for (std::size_t v = 0; v < f.voxels.records.size(); ++v)
      if ((box[y.dense_index[v]] & 3) == 2) occ_entries += f.occluded_by(v).size();
    const std::size_t n = f.voxels.records.size();
    std::size_t occupied = 0;
    for (std::size_t v = 0; v < n; ++v) occupied += (box[y.dense_index[v]] & 3) == 2;
    // box (gather) + dense index and occluded marks per voxel + records and O(v) of occupied voxels
    ig += double(box.size() + n * (4 + 1 + 1) + occupied * 2 * sizeof(format::VoxelRecord) + occ_entries * 4);
    std::size_t face_bytes = 0;
    for (std::size_t v = 0; v < f.record->coverage_voxel_count; ++v)
      if ((box[y.dense_index[v]] & 3) == 2) {
        face_bytes += f.faces_of(v).size() * sizeof(format::FaceRecord);
        for (std::uint32_t fi = f.face_begin(v); fi < f.voxels.records[v].face_end; ++fi)
          face_bytes += f.spans_of_face(fi).size() * sizeof(format::SpanRecord);
      }
    std::size_t occ_cov = 0;
    for (std::size_t v = 0; v < f.record->coverage_voxel_count; ++v) occ_cov += (box[y.dense_index[v]] & 3) == 2;
    cg += double(box.size() + f.record->coverage_voxel_count * (4 + 1) + occ_cov * 2 * sizeof(format::VoxelRecord) + face_bytes +
                 (t.metadata().image_width + 63) / 64 * 8 * t.metadata().image_height);
  }
  const std::size_t size = t.view().header().file_size;
  auto* base = const_cast<std::byte*>(reinterpret_cast<const std::byte*>(&t.view().header()));
  const long page = ::sysconf(_SC_PAGESIZE);
  std::vector<unsigned char> vec((size + page - 1) / page);
  std::size_t resident_before = 0, resident_after = 0;
  if (::mincore(base, size, vec.data()) == 0)
    for (auto v : vec) resident_before += v & 1;
  for (const auto& s : w.states) {
    (void)information_gain(w.map, t, s, scratch);
    (void)coverage_gain(w.map, t, s, scratch);
  }
  if (::mincore(base, size, vec.data()) == 0)
    for (auto v : vec) resident_after += v & 1;
  std::size_t box_min = SIZE_MAX, box_max = 0;
  for (const auto& s : w.states) {
    box_min = std::min(box_min, t.yaw(s.yaw).box_volume());
    box_max = std::max(box_max, t.yaw(s.yaw).box_volume());
  }
  std::printf("gathered box per query: %zu to %zu voxels (frustum: %u voxels at most)\n", box_min, box_max,
              t.max_frustum_voxels());
  std::printf("bytes read per query (avg over %zu yaws): information_gain %.0f KiB, coverage_gain %.0f KiB\n", w.states.size(),
              ig / w.states.size() / 1024, cg / w.states.size() / 1024);
  std::printf("table file %.1f MiB; resident after open+verify %.1f MiB, after a sweep of all yaws %.1f MiB; "
              "derived index %.1f MiB; scratch %.1f KiB\n",
              size / 1048576.0, resident_before * page / 1048576.0, resident_after * page / 1048576.0,
              t.derived_bytes() / 1048576.0, scratch.bytes() / 1024.0);
  // The references must agree with the fast path on this map (exactly for
  // the literal versions), or the timings compare different things.
  std::vector<std::uint8_t> a, b;
  std::vector<Label> l;
  std::vector<std::int32_t> buf;
  std::vector<std::uint8_t> hit;
  std::vector<float> depth;
  std::vector<std::int32_t> owner;
  std::vector<std::pair<VoxelKey, int>> faces;
  std::vector<char> good;
  for (const auto& s : w.states) {
    const auto ig_fast = information_gain(w.map, t, s, scratch).value();
    const auto cg_fast = coverage_gain(w.map, t, s, scratch).value();
    std::printf("yaw %2u: I fast %5u paper %5u raymarch %5u | C fast %4u paper %4u zbuffer %4u\n", s.yaw.value(), ig_fast,
                information_gain_paper(w.map, t, s, a, l), information_gain_ray_marching(w.map, t, s, a, b), cg_fast,
                coverage_paper(w.map, t, s, buf, hit), coverage_z_buffer(w.map, t, s, depth, owner, faces, good));
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  report_memory();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
