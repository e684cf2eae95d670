// What the planner optimises against what the metric measures. With the map
// equal to the truth, the runtime's C(s) (tables, Alg. 2, integer) and the
// simulator's metric (its own float renderer, exact pose) are two
// independent implementations of one face rule (docs/runtime.md, "What
// C(s) counts"): a face counts when it is good (angle, >= p pixels in the
// image), its voxel's centre is beyond the near plane and within the
// coverage range, and at least one of its pixels is not hidden by nearer
// geometry, every occupied voxel whose cube meets the view volume included.
// They may differ only where the two renderers decide a pixel differently;
// this test measures how often, and checks the one accepted cause (an exact
// tie on a shared face edge) for every face counted by one side alone.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <set>

#include "config.hpp"
#include "coverage_metric.hpp"
#include "depth_camera.hpp"
#include "excov/runtime/queries.hpp"
#include "excov/runtime/tables.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "office_world.hpp"
#include "support/built_tables.hpp"
#include "support/reference_config.hpp"
#include "truth_lattice.hpp"
#include "world_loader.hpp"

using excov::VoxelKey;
using excov::YawBin;
using excov::sim::CoverageMetric;
using excov::sim::WorldGrid;

namespace {

const std::string kData = std::string(EXCOV_SOURCE_DIR) + "/../shared/data/environments/";

const excov::test::BuiltTables& fx() {
  static const excov::test::BuiltTables& f = excov::test::reference_tables();
  return f;
}

struct Tally {
  std::size_t states = 0, both = 0, only_runtime = 0, only_metric = 0;
  std::size_t unexplained_runtime = 0, unexplained_metric = 0;
};

// The per-pixel view of one state, recomputed here to name the cause of a
// disagreement: which face owns each pixel in the runtime's Alg. 2 (table
// footprints, drawn in centre-distance order), each face's footprint with
// the pixels on its projected edge marked, and float depths along a pixel's
// ray. The runtime gives a pixel exactly on the edge shared by two faces to
// both closed faces, and the nearer-centred one wins it; the metric's depth
// test gives it to whichever float depth is smaller, and on the shared edge
// the depths tie. That tie is the one cause the test accepts.
class Diagnosis {
 public:
  Diagnosis(const WorldGrid& w, const excov::gen::Config& c, const excov::Tables& t, excov::LatticeState s)
      : w_(w), c_(c), t_(t), s_(s) {}

  // The runtime's owner of each pixel: table voxel index << 3 | stored dir, or -1.
  std::vector<std::int64_t> runtime_owners() const {
    const auto& y = t_.yaw(s_.yaw);
    const auto& f = *y.frustum;
    const int W = c_.camera.width;
    std::vector<std::int64_t> own(static_cast<std::size_t>(W) * c_.camera.height, -1);
    for (std::uint32_t v = 0; v < f.record->coverage_voxel_count; ++v) {
      const VoxelKey k = s_.position + excov::rotated_offset(f.voxels.records[v], y.quarter_turns);
      if (!w_.occupied(k)) continue;
      for (std::uint32_t fi = f.face_begin(v); fi < f.voxels.records[v].face_end; ++fi) {
        const int wd = static_cast<int>(excov::format::rotate_quarter(excov::format::FaceDir(f.faces.records[fi].dir), y.quarter_turns));
        if (w_.occupied(neighbour(k, wd))) continue;
        for (const auto& sp : f.spans_of_face(fi))
          for (int x = sp.x_begin; x < sp.x_end; ++x) {
            auto& o = own[static_cast<std::size_t>(sp.row) * W + x];
            if (o < 0) o = CoverageMetric::key({k, wd});
          }
      }
    }
    return own;
  }

  // Float depth along pixel `px`'s ray to the plane of face `key`.
  double depth_at(std::uint64_t key, std::size_t px) const {
    const auto pose = excov::sim::lattice_camera_pose(c_, s_.position, s_.yaw.value());
    const Eigen::Vector3d C = excov::sim::camera_centre_voxels(pose, w_.voxel_size());
    const double u = static_cast<double>(px % c_.camera.width), v = static_cast<double>(px / c_.camera.width);
    const Eigen::Vector3d d = pose.R_wc * Eigen::Vector3d((u - c_.camera.cx) / c_.camera.fx, (v - c_.camera.cy) / c_.camera.fy, 1);
    const auto [k, wd] = CoverageMetric::face_of(key);
    const int a = wd / 2, kk[3] = {k.x, k.y, k.z};
    return (kk[a] + (wd % 2) - C[a]) / d[a];
  }

  static VoxelKey neighbour(VoxelKey k, int d) {
    const int st[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
    return {k.x + st[d][0], k.y + st[d][1], k.z + st[d][2]};
  }

  // Pixels of face `key` in the table's footprint, and whether each lies
  // within `tol` pixels of the face's projected edge (float projection).
  std::vector<std::pair<std::size_t, bool>> pixels_of(std::uint64_t key, double tol) const {
    const auto& y = t_.yaw(s_.yaw);
    const auto& f = *y.frustum;
    const auto [k, wd] = CoverageMetric::face_of(key);
    std::vector<std::pair<std::size_t, bool>> out;
    const auto pose = excov::sim::lattice_camera_pose(c_, s_.position, s_.yaw.value());
    const Eigen::Vector3d C = excov::sim::camera_centre_voxels(pose, w_.voxel_size());
    const Eigen::Matrix3d Rcw = pose.R_wc.transpose();
    // Projected corners of the face.
    const int a = wd / 2, b = (a + 1) % 3, cc = (a + 2) % 3, bs[4] = {0, 1, 1, 0}, cs[4] = {0, 0, 1, 1};
    const int kk[3] = {k.x, k.y, k.z};
    std::array<Eigen::Vector2d, 4> q;
    for (int i = 0; i < 4; ++i) {
      Eigen::Vector3d p;
      p[a] = kk[a] + (wd % 2);
      p[b] = kk[b] + bs[i];
      p[cc] = kk[cc] + cs[i];
      const Eigen::Vector3d pc = Rcw * (p - C);
      q[i] = {c_.camera.fx * pc.x() / pc.z() + c_.camera.cx, c_.camera.fy * pc.y() / pc.z() + c_.camera.cy};
    }
    auto near_edge = [&](double px, double py) {
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector2d d = q[(i + 1) % 4] - q[i], r = Eigen::Vector2d(px, py) - q[i];
        const double len = d.norm(), t = std::clamp(r.dot(d) / (len * len), 0.0, 1.0);
        if ((r - t * d).norm() <= tol) return true;
      }
      return false;
    };
    for (std::uint32_t v = 0; v < f.record->coverage_voxel_count; ++v) {
      if (s_.position + excov::rotated_offset(f.voxels.records[v], y.quarter_turns) != k) continue;
      for (std::uint32_t fi = f.face_begin(v); fi < f.voxels.records[v].face_end; ++fi) {
        if (static_cast<int>(excov::format::rotate_quarter(excov::format::FaceDir(f.faces.records[fi].dir), y.quarter_turns)) != wd) continue;
        for (const auto& sp : f.spans_of_face(fi))
          for (int x = sp.x_begin; x < sp.x_end; ++x)
            out.push_back({static_cast<std::size_t>(sp.row) * c_.camera.width + x, near_edge(x, sp.row)});
      }
    }
    return out;
  }

 private:
  const WorldGrid& w_;
  const excov::gen::Config& c_;
  const excov::Tables& t_;
  excov::LatticeState s_;
};

// A pixel "on the edge" of a face: its centre within this many pixels of
// the face's projected border (the float projection is good to ~1e-12 px).
constexpr double kEdge = 1e-6;

Tally compare(const WorldGrid& w, std::size_t count, std::uint32_t seed, const char* name) {
  const auto& c = fx().config;
  const auto& tables = fx().tables;
  const CoverageMetric metric(w, c);
  const excov::Lattice lattice(tables);
  const excov::sim::TruthLattice lat(w, lattice);
  auto states = lat.reachable({w.start, YawBin(0)});
  std::mt19937 rng(seed);
  std::shuffle(states.begin(), states.end(), rng);
  states.resize(std::min(states.size(), count));
  excov::QueryScratch scratch(tables);
  Tally t;
  for (const auto& s : states) {
    ++t.states;
    excov::VoxelMap map(w.voxel_size_um());
    const auto& box = tables.yaw(s.yaw).box;
    for (int z = box.min.z; z <= box.max.z; ++z)
      for (int y = box.min.y; y <= box.max.y; ++y)
        for (int x = box.min.x; x <= box.max.x; ++x) {
          const VoxelKey k = s.position + VoxelKey{x, y, z};
          map.set_label(k, w.occupied(k) ? excov::Label::kOccupied : excov::Label::kFree);
        }
    EXPECT_TRUE(excov::mark_observed(map, tables, s, scratch));
    std::set<std::uint64_t> rt, mt;
    for (int z = box.min.z; z <= box.max.z; ++z)
      for (int y = box.min.y; y <= box.max.y; ++y)
        for (int x = box.min.x; x <= box.max.x; ++x) {
          const VoxelKey k = s.position + VoxelKey{x, y, z};
          if (const auto bits = map.observed_faces(k))
            for (int d = 0; d < 6; ++d)
              if (bits & (1u << d)) rt.insert(CoverageMetric::key({k, d}));
        }
    const auto pose = excov::sim::lattice_camera_pose(c, s.position, s.yaw.value());
    for (const auto& f : metric.faces_seen(pose)) mt.insert(CoverageMetric::key(f));
    std::vector<std::uint64_t> ro, mo;
    for (auto k : rt) {
      if (mt.count(k)) ++t.both;
      else ro.push_back(k);
    }
    for (auto k : mt)
      if (!rt.count(k)) mo.push_back(k);
    t.only_runtime += ro.size();
    t.only_metric += mo.size();
    if (ro.empty() && mo.empty()) continue;
    // The runtime alone: every pixel the face owns in the runtime's drawing
    // lies exactly on the face's projected edge, shared with a face the
    // metric's depth test prefers there (the depths tie on the edge).
    const Diagnosis dg(w, c, tables, s);
    const auto own = dg.runtime_owners();
    for (auto k : ro) {
      bool edge_only = true;
      std::size_t owned = 0;
      for (const auto& [px, near] : dg.pixels_of(k, kEdge))
        if (own[px] == static_cast<std::int64_t>(k)) {
          ++owned;
          edge_only = edge_only && near;
        }
      if (!(owned > 0 && edge_only)) {
        ++t.unexplained_runtime;
        const auto f = CoverageMetric::face_of(k);
        ADD_FAILURE() << name << ": runtime alone counts face (" << f.voxel.x << "," << f.voxel.y << "," << f.voxel.z << ") dir "
                      << f.dir << " from state (" << s.position.x << "," << s.position.y << "," << s.position.z << ") yaw "
                      << s.yaw.value() << ": it owns " << owned << " pixels, not all on its edge";
      }
    }
    for (auto k : mo) {
      // The metric alone: every pixel of the face's footprint off its edge
      // is won in the runtime by a face strictly nearer along that pixel's
      // ray, so the metric's depth test gives those pixels away too; the
      // face can only be visible to the metric through a pixel exactly on
      // its edge, where the two faces' depths tie.
      const auto px = dg.pixels_of(k, kEdge);
      bool interior_hidden = !px.empty();
      for (const auto& [p, near] : px)
        if (!near) interior_hidden = interior_hidden && own[p] >= 0 && own[p] != static_cast<std::int64_t>(k) &&
                                     dg.depth_at(static_cast<std::uint64_t>(own[p]), p) < dg.depth_at(k, p) - 1e-9;
      if (!interior_hidden) {
        ++t.unexplained_metric;
        const auto f = CoverageMetric::face_of(k);
        ADD_FAILURE() << name << ": metric alone counts face (" << f.voxel.x << "," << f.voxel.y << "," << f.voxel.z << ") dir "
                      << f.dir << " from state (" << s.position.x << "," << s.position.y << "," << s.position.z << ") yaw "
                      << s.yaw.value() << " (" << px.size() << " table pixels), not by an edge tie";
      }
    }
  }
  std::printf("%s: %zu states; faces both %zu, runtime only %zu, metric only %zu; not explained by an edge tie: %zu and %zu\n",
              name, t.states, t.both, t.only_runtime, t.only_metric, t.unexplained_runtime, t.unexplained_metric);
  return t;
}

}  // namespace

// Measured (docs/runtime.md): over 600 states each, 266,168 faces on the
// office with 1 disagreement, 268,589 on office_surface.pcd with 9, every
// one an edge tie. The bound is 99.99 % each way, and no disagreement of
// another cause.
void expect_agreement(const Tally& t, std::size_t states, std::size_t min_faces) {
  EXPECT_EQ(t.states, states);
  EXPECT_GT(t.both, min_faces);
  const double total_rt = static_cast<double>(t.both + t.only_runtime), total_mt = static_cast<double>(t.both + t.only_metric);
  EXPECT_GE(t.both / total_rt, 0.9999) << t.only_runtime << " faces counted by the runtime alone";
  EXPECT_GE(t.both / total_mt, 0.9999) << t.only_metric << " faces counted by the metric alone";
  EXPECT_EQ(t.unexplained_runtime, 0u);
  EXPECT_EQ(t.unexplained_metric, 0u);
  ::testing::Test::RecordProperty("faces_both", static_cast<int>(t.both));
  ::testing::Test::RecordProperty("faces_runtime_only", static_cast<int>(t.only_runtime));
  ::testing::Test::RecordProperty("faces_metric_only", static_cast<int>(t.only_metric));
}

TEST(Agreement, RuntimeCoverageAndTheMetricSeeTheSameFacesOnTheOffice) {
  const auto w = excov::sim::make_office({});
  expect_agreement(compare(w, 300, 5, "office"), 300, 300u * 300);
}

TEST(Agreement, RuntimeCoverageAndTheMetricSeeTheSameFacesOnARealScan) {
  if (!std::filesystem::exists(kData + "office_surface.pcd")) GTEST_SKIP() << kData << " not found: shared data absent";
  excov::sim::LoadOptions o;
  o.add_floor = true;
  o.add_ceiling = true;
  const auto w = excov::sim::load_world(kData + "office_surface.pcd", o);
  expect_agreement(compare(w, 300, 11, "office_surface.pcd"), 300, 300u * 300);
}
