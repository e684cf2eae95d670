// The observable-faces upper bound: which lattice states are reachable, and
// which exposed faces some reachable state can count. Checked against a
// naive fixed point and against geometry worked out by hand; a run may never
// observe a face outside it; its file survives a round trip and rejects damage.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include <unistd.h>

#include "config.hpp"
#include "support/built_tables.hpp"
#include "support/reference_config.hpp"
#include "coverage_metric.hpp"
#include "depth_camera.hpp"
#include "observable_bound.hpp"
#include "pilot_run.hpp"
#include "truth_lattice.hpp"

using excov::LatticeState;
using excov::VoxelKey;
using excov::YawBin;
using excov::sim::CoverageMetric;
using excov::sim::Face;
using excov::sim::TruthLattice;
using excov::sim::WorldGrid;
using excov::test::reference_config;

namespace {
// A closed room (0.1 m voxels) x 1..40, y 1..30, z 1..29 under a ceiling
// at z = 30 (its face at 3.0 m), with a slot 0.2 m wide (y 15..16) and
// 1.5 m deep (x 41..55) in its 1.6 m thick east wall: free, so its walls are
// exposed, but too narrow for the 0.3 m body.
WorldGrid room_with_slot() {
  WorldGrid w(100000, {0, 0, 0}, 57, 32, 31);
  w.fill({0, 0, 0}, {56, 31, 0});    // floor
  w.fill({0, 0, 30}, {56, 31, 30});  // ceiling
  w.fill({0, 0, 0}, {0, 31, 30});    // west
  w.fill({0, 0, 0}, {56, 0, 30});    // south
  w.fill({0, 31, 0}, {56, 31, 30});  // north
  w.fill({41, 0, 0}, {56, 31, 30});  // east block
  w.fill({41, 15, 1}, {55, 16, 29}, false);  // the slot
  w.start = {20, 15, 10};
  return w;
}
std::uint64_t key(const LatticeState& s) {
  return (static_cast<std::uint64_t>(s.position.x) << 40) | (static_cast<std::uint64_t>(s.position.y) << 20) |
         (static_cast<std::uint64_t>(s.position.z) << 5) | s.yaw.value();
}
}  // namespace

const excov::Lattice& reference_lattice() {
  static const excov::Lattice l(excov::test::reference_tables().tables);
  return l;
}

TEST(TruthLattice, ReachableStatesAreTheFixedPointOfTheMoves) {
  const auto w = room_with_slot();
  const excov::Lattice& table = reference_lattice();
  const TruthLattice lat(w, table);
  const auto bfs = lat.reachable({w.start, YawBin(0)});
  // Naive: sweep every state on the start's lattice (same parity, same
  // height: the config has no vertical moves) until nothing changes.
  std::set<std::uint64_t> in{key({w.start, YawBin(0)})};
  for (bool changed = true; changed;) {
    changed = false;
    for (int x = w.start.x % 2; x < w.size_x(); x += 2)
      for (int y = w.start.y % 2; y < w.size_y(); y += 2)
        for (int yaw = 0; yaw < static_cast<int>(table.yaw_count()); ++yaw) {
          const LatticeState s{{x, y, w.start.z}, YawBin(static_cast<std::uint16_t>(yaw))};
          if (!in.count(key(s))) continue;
          for (std::uint32_t i = 0; i < table.tables().view().primitives().size(); ++i) {
            const auto& p = table.primitive(excov::PrimitiveId(i));
            bool free = true;  // the swath by hand, from the table
            for (const auto& v : table.swath(excov::PrimitiveId(i))) free = free && !w.occupied(s.position + VoxelKey{v.dx, v.dy, v.dz});
            if (p.start_yaw != yaw || !free) continue;
            const LatticeState t{{x + p.dx, y + p.dy, w.start.z + p.dz}, YawBin(p.end_yaw)};
            if (w.inside(t.position) && in.insert(key(t)).second) changed = true;
          }
        }
  }
  std::set<std::uint64_t> got;
  for (const auto& s : bfs) {
    EXPECT_TRUE(got.insert(key(s)).second) << "state listed twice";
    EXPECT_EQ(s.position.z, w.start.z);
    // The body (0.3 m) never enters the 0.2 m slot, nor comes within 0.3 m of a wall.
    EXPECT_LE(s.position.x, 37);
    EXPECT_GE(s.position.y, 4);
    EXPECT_LE(s.position.y, 27);
  }
  EXPECT_EQ(got, in);
  EXPECT_EQ(bfs.front(), (LatticeState{w.start, YawBin(0)}));
  EXPECT_GT(bfs.size(), 1000u);
}

TEST(TruthLattice, NearestStartIsTheClosestPlaceTheBodyCanUse) {
  const auto w = room_with_slot();
  const TruthLattice lat(w, reference_lattice());
  EXPECT_TRUE(lat.can_start_at(w.start));
  EXPECT_FALSE(lat.can_start_at({1, 15, 10}));   // 0.15 m from the west wall: the 0.3 m body does not fit
  EXPECT_FALSE(lat.can_start_at({48, 15, 10}));  // in the slot
  EXPECT_FALSE(lat.can_start_at({0, 15, 10}));   // in the wall
  const auto k = lat.nearest_start({1, 15, 10});
  ASSERT_TRUE(k.has_value());
  EXPECT_EQ(k->z, 10);
  EXPECT_TRUE(lat.can_start_at(*k));
  // Brute force: nothing strictly nearer will do.
  const long d = long(k->x - 1) * (k->x - 1) + long(k->y - 15) * (k->y - 15);
  for (int y = 0; y < w.size_y(); ++y)
    for (int x = 0; x < w.size_x(); ++x)
      if (long(x - 1) * (x - 1) + long(y - 15) * (y - 15) < d) {
        EXPECT_FALSE(lat.can_start_at({x, y, 10})) << x << "," << y;
      }
  // A world where the body fits nowhere at that height.
  WorldGrid tight(100000, {0, 0, 0}, 6, 6, 6);
  tight.fill({0, 0, 0}, {5, 5, 5});
  tight.fill({1, 1, 1}, {4, 4, 4}, false);
  EXPECT_FALSE(TruthLattice(tight, reference_lattice()).nearest_start({2, 2, 2}).has_value());
}

class ObservableBoundTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    config_ = new excov::gen::Config(reference_config());
    world_ = new WorldGrid(room_with_slot());
    metric_ = new CoverageMetric(*world_, *config_);
    const TruthLattice lat(*world_, reference_lattice());
    states_ = new std::vector<LatticeState>(lat.reachable({world_->start, YawBin(0)}));
    bound_ = new excov::sim::ObservableBound(excov::sim::compute_observable_bound(*world_, *config_, *metric_, *states_, 2));
    bound_->volume_key = excov::sim::ObservableBound::volume_key_of(lat.volume());
  }
  static void TearDownTestSuite() {
    delete bound_;
    delete states_;
    delete metric_;
    delete world_;
    delete config_;
  }
  static excov::gen::Config* config_;
  static WorldGrid* world_;
  static CoverageMetric* metric_;
  static std::vector<LatticeState>* states_;
  static excov::sim::ObservableBound* bound_;
};
excov::gen::Config* ObservableBoundTest::config_;
WorldGrid* ObservableBoundTest::world_;
CoverageMetric* ObservableBoundTest::metric_;
std::vector<LatticeState>* ObservableBoundTest::states_;
excov::sim::ObservableBound* ObservableBoundTest::bound_;

TEST_F(ObservableBoundTest, IsTheUnionOfWhatReachableStatesSee) {
  const auto& b = *bound_;
  EXPECT_EQ(b.states, states_->size());
  EXPECT_EQ(b.exposed_faces, metric_->exposed_count());
  EXPECT_EQ(b.world_fingerprint, world_->fingerprint());
  // Recomputed one state at a time on one thread: the same set.
  std::set<std::uint64_t> u;
  for (const auto& s : *states_)
    for (const Face& f : metric_->faces_seen(excov::sim::lattice_camera_pose(*config_, s.position, s.yaw.value())))
      if (metric_->exposed(f)) u.insert(CoverageMetric::key(f));
  EXPECT_EQ(u, std::set<std::uint64_t>(b.faces.begin(), b.faces.end()));
  EXPECT_GT(b.percent(), 20.0);
  EXPECT_LT(b.percent(), 100.0);
}

TEST_F(ObservableBoundTest, DeepSlotWallsAreExposedButNeverObservable) {
  // By hand: a face of the slot's south wall (plane y = 1.5 m, normal +y)
  // whose voxel centre lies d >= 1.05 m into the slot (mouth at x = 4.1 m),
  // seen by a camera at depth -D <= -0.2 m (the body cannot enter):
  //  - good angle needs (y_c - 1.45) > tan(20 deg) (d + D), so
  //    y_c - 1.5 > 0.364 (d + D) - 0.05 >= 0.332 + 0.364 D;
  //  - an unhidden pixel needs a face point at depth d' >= d - 0.05 seen
  //    past the mouth's far corner (y = 1.7 m): y_c - 1.5 <= 0.2 (d' + D) / d'
  //    <= 0.2 + 0.2 D.
  // Both cannot hold. The north wall is the mirror image.
  std::size_t exposed = 0;
  for (int x = 51; x <= 55; ++x)
    for (int z = 1; z <= 29; ++z)
      for (const Face f : {Face{{x, 14, z}, 3}, Face{{x, 17, z}, 2}}) {
        EXPECT_TRUE(metric_->exposed(f));
        exposed += metric_->exposed(f);
        EXPECT_FALSE(bound_->observable(f)) << "slot wall face x=" << x << " z=" << z;
      }
  EXPECT_EQ(exposed, 2u * 5 * 29);
  // The slot's back wall, straight ahead of states on y = 15 facing +x, is.
  EXPECT_TRUE(bound_->observable({{56, 15, 10}, 0}));
}

TEST_F(ObservableBoundTest, CeilingIsOutOfReachOfALevelCameraAtOneMetre) {
  // By hand: the camera is level at z = 1.05 m (no vertical moves); the
  // ceiling face is 1.95 m above it and the top pixel row looks up
  // atan(239.5 / 525) = 24.5 deg, so a pixel meets the ceiling no nearer than
  // 1.95 / tan(24.5 deg) = 4.28 m horizontally: beyond the 4 m coverage range.
  std::size_t exposed = 0;
  for (int x = 1; x <= 40; ++x)
    for (int y = 1; y <= 30; ++y) {
      const Face f{{x, y, 30}, 4};
      exposed += metric_->exposed(f);
      EXPECT_FALSE(bound_->observable(f));
    }
  EXPECT_EQ(exposed, 40u * 30);
  // The walls at camera height are observable somewhere.
  EXPECT_TRUE(bound_->observable({{0, 15, 10}, 1}));
  EXPECT_TRUE(bound_->observable({{20, 31, 10}, 2}));
}

TEST_F(ObservableBoundTest, ARunNeverObservesAFaceOutsideIt) {
  excov::sim::RunOptions o;
  o.steps = 60;
  o.seed = 7;
  const std::string cache = (std::filesystem::temp_directory_path() / ("excov-test-run-" + std::to_string(::getpid()) + ".bound")).string();
  std::filesystem::remove(cache);
  save_bound(*bound_, cache);  // reused by the run: same world and config
  o.bound_cache = cache;
  const auto rep = excov::sim::run_random_walk(TruthLattice(*world_, reference_lattice()), *config_, o);
  EXPECT_GT(rep.observed_faces, 0u);
  EXPECT_EQ(rep.observed_outside_bound, 0u);
  EXPECT_EQ(rep.observable_faces, bound_->faces.size());
  EXPECT_EQ(rep.reachable_states, states_->size());
  EXPECT_LE(rep.observed_percent, rep.observable_percent);
  std::filesystem::remove(cache);
}

TEST_F(ObservableBoundTest, FileRoundTripAndDamage) {
  const auto dir = std::filesystem::temp_directory_path() / ("excov-test-bound-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "a.bound").string();
  save_bound(*bound_, path);
  const auto back = excov::sim::load_bound(path);
  EXPECT_EQ(back.faces, bound_->faces);
  EXPECT_EQ(back.states, bound_->states);
  EXPECT_EQ(back.exposed_faces, bound_->exposed_faces);
  EXPECT_EQ(back.world_fingerprint, bound_->world_fingerprint);
  EXPECT_EQ(back.config_signature, bound_->config_signature);
  EXPECT_EQ(back.start_key, bound_->start_key);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto expect_rejected = [&](std::string b, const std::string& why) {
    const std::string p = (dir / "bad.bound").string();
    std::ofstream(p, std::ios::binary) << b;
    try {
      (void)excov::sim::load_bound(p);
      ADD_FAILURE() << "accepted: " << why;
    } catch (const excov::sim::BoundFileError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.bound"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  for (std::size_t i : {std::size_t{20}, bytes.size() / 2, bytes.size() - 1}) {
    std::string b = bytes;
    b[i] = static_cast<char>(b[i] ^ 0x10);
    expect_rejected(b, "checksum");
  }
  expect_rejected(bytes.substr(0, bytes.size() - 8), "does not match its face count");
  expect_rejected(bytes.substr(0, 30), "minimum");
  std::string m = bytes;
  m[1] = 'X';
  expect_rejected(m, "bad magic");
  // A cache of another world is not reused: it is recomputed and replaced.
  // (A small closed box, so that this stays quick under the sanitizers.)
  WorldGrid other(100000, {0, 0, 0}, 16, 16, 31);
  other.fill({0, 0, 0}, {15, 15, 30});
  other.fill({1, 1, 1}, {14, 14, 29}, false);
  other.start = {8, 8, 10};
  const CoverageMetric om(other, *config_);
  const TruthLattice lat(other, reference_lattice());
  bool reused = true;
  const auto ob = excov::sim::observable_bound(lat, *config_, om, 2, path, {}, &reused);
  EXPECT_FALSE(reused);
  EXPECT_EQ(excov::sim::load_bound(path).world_fingerprint, other.fingerprint());
  (void)excov::sim::observable_bound(lat, *config_, om, 2, path, {}, &reused);
  EXPECT_TRUE(reused);
  EXPECT_NE(ob.world_fingerprint, bound_->world_fingerprint);
  // Nor one of another start in the same world: the start decides what is reachable.
  other.start = {8, 9, 10};
  const CoverageMetric om2(other, *config_);
  (void)excov::sim::observable_bound(lat, *config_, om2, 2, path, {}, &reused);
  EXPECT_FALSE(reused);
  EXPECT_EQ(excov::sim::load_bound(path).start_key, excov::sim::ObservableBound::start_key_of({8, 9, 10}));
  // Nor one of another flight volume: it decides what is reachable too.
  const excov::KeyBox lower{{0, 0, 0}, {15, 15, 20}};
  const TruthLattice low(other, reference_lattice(), lower);
  (void)excov::sim::observable_bound(low, *config_, om2, 2, path, {}, &reused);
  EXPECT_FALSE(reused);
  EXPECT_EQ(excov::sim::load_bound(path).volume_key, excov::sim::ObservableBound::volume_key_of(lower));
  (void)excov::sim::observable_bound(low, *config_, om2, 2, path, {}, &reused);
  EXPECT_TRUE(reused);
  // The sensor model is not part of the key (the bound does not map), the
  // coverage rules are.
  {
    excov::gen::Config mapped = *config_;
    mapped.sensor.sigma = 0.05;
    mapped.sensor.p_occupied = 0.9;
    EXPECT_NE(excov::gen::config_signature(mapped), excov::gen::config_signature(*config_));
    EXPECT_EQ(excov::sim::bound_signature(mapped), excov::sim::bound_signature(*config_));
    (void)excov::sim::observable_bound(low, mapped, om2, 2, path, {}, &reused);
    EXPECT_TRUE(reused);
    excov::gen::Config stricter = *config_;
    stricter.theta_max_deg = 60;
    const CoverageMetric om3(other, stricter);
    (void)excov::sim::observable_bound(low, stricter, om3, 2, path, {}, &reused);
    EXPECT_FALSE(reused);
    EXPECT_EQ(excov::sim::load_bound(path).config_signature, excov::sim::bound_signature(stricter));
  }
  // Nor one written by an older excov-sim (version 2: its metric counted
  // faces behind walls nearer than the near plane): a cache miss, not an error.
  {
    std::ifstream cur(path, std::ios::binary);
    std::string b((std::istreambuf_iterator<char>(cur)), std::istreambuf_iterator<char>());
    cur.close();
    b[8] = 2;
    std::ofstream(path, std::ios::binary | std::ios::trunc) << b;
    EXPECT_THROW((void)excov::sim::load_bound(path), excov::sim::StaleBoundFile);
    (void)excov::sim::observable_bound(lat, *config_, om2, 2, path, {}, &reused);
    EXPECT_FALSE(reused);
    EXPECT_NO_THROW((void)excov::sim::load_bound(path));  // replaced by the current version
  }
  std::filesystem::remove_all(dir);
}
