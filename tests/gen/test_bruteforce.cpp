// Every entry of a tiny table against brute force written here from the
// definitions in ../shared/BRIEF.md, sharing no code with the generator:
// frustum membership by plane tests, occlusion by dense sampling of the
// segment plus a float distance, footprints by point-in-projected-quad,
// good/bad by direct angle and pixel counts, swaths by a float distance
// minimised over the motion.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "excov/format/verify.hpp"
#include "support/float_reference.hpp"
#include "support/tiny_table.hpp"

namespace fmt = excov::format;
using Key = std::array<int, 3>;
using excov::test::Cam;
using excov::test::holds_camera;
using excov::test::dot;
using excov::test::sub;
using excov::test::V3;

namespace {

// Tiny config, worked by hand: voxel 0.1 m, so in voxel units the camera sits
// 1.0 ahead of the MAV voxel centre, near 1.5, far 10, coverage 8, f = 40 px.
constexpr double kNear = 1.5, kFar = 10, kCoverage = 8, kF = 40, kCx = 31.5, kCy = 23.5;
constexpr int kW = 64, kH = 48;

Cam camera_for(const fmt::YawRecord& y) { return excov::test::tiny_camera(0, 0, 0, y.heading_x, y.heading_y); }

V3 centre(const Key& k) { return {k[0] + 0.5, k[1] + 0.5, k[2] + 0.5}; }

bool in_frustum(const Cam& cam, const V3& p) {
  const V3 r = sub(p, cam.c);
  const double X = dot(r, cam.x), Y = dot(r, cam.y), Z = dot(r, cam.z);
  if (!(Z > kNear && Z < kFar)) return false;
  const double u = kF * X / Z + kCx, v = kF * Y / Z + kCy;
  return u > -0.5 && u < kW - 0.5 && v > -0.5 && v < kH - 0.5;
}

// Distance from point p to the closed unit cube of voxel k.
double dist_point_cube(const V3& p, const Key& k) {
  double s = 0;
  for (int a = 0; a < 3; ++a) {
    const double d = std::max({k[a] - p[a], 0.0, p[a] - (k[a] + 1)});
    s += d * d;
  }
  return std::sqrt(s);
}

// min over t in [t0, t1] of a convex f(t), by golden-section search.
template <class F>
double convex_min(F f, double t0, double t1) {
  const double g = (std::sqrt(5.0) - 1) / 2;
  double a = t0, b = t1;
  for (int i = 0; i < 200 && b - a > 1e-15; ++i) {
    const double m1 = b - g * (b - a), m2 = a + g * (b - a);
    if (f(m1) < f(m2)) b = m2;
    else a = m1;
  }
  return std::min({f(a), f(b), f(t0), f(t1)});
}

struct Table {
  excov::test::BuiltTable t = excov::test::build(excov::test::tiny_config());
};
const Table& table() {
  static const Table t;
  return t;
}

Key rotated(const fmt::VoxelRecord& r, unsigned q) {
  int dx = r.dx, dy = r.dy;
  fmt::rotate_quarter(dx, dy, q);
  return {dx, dy, r.dz};
}


}  // namespace

TEST(BruteForce, FrustumMembershipAndOrderForEveryYaw) {
  const auto& tv = table().t.view;
  ASSERT_EQ(tv.yaws().size(), 16u);
  for (std::size_t k = 0; k < tv.yaws().size(); ++k) {
    const auto& y = tv.yaws()[k];
    const Cam cam = camera_for(y);
    std::set<Key> expect;
    for (int z = -12; z <= 12; ++z)
      for (int j = -14; j <= 14; ++j)
        for (int i = -14; i <= 14; ++i)
          if (in_frustum(cam, centre({i, j, z}))) expect.insert({i, j, z});
    const auto& f = tv.frustums()[y.frustum];
    std::set<Key> got, all;
    double last = -1;
    for (std::size_t v = 0; v < f.voxels.records.size(); ++v) {
      const auto& r = f.voxels.records[v];
      const Key key = rotated(r, y.quarter_turns);
      all.insert(key);
      EXPECT_FALSE(holds_camera(cam, key)) << "yaw " << k;
      // Occluders: outside V_psi, and each one matters (it hides a voxel or
      // shows a pixel; whether every voxel that matters is here is checked
      // by the occlusion and footprint tests below).
      if (f.is_occluder(v)) {
        EXPECT_FALSE(in_frustum(cam, centre(key))) << "yaw " << k;
        EXPECT_TRUE(!f.occluded_by(v).empty() || !f.faces_of(v).empty()) << "yaw " << k << " occluder " << v << " matters for nothing";
      } else {
        got.insert(key);
      }
      const double d = std::sqrt(dot(sub(centre(key), cam.c), sub(centre(key), cam.c)));
      // Stored distances are the true ones (rounded to um) and sorted.
      EXPECT_NEAR(r.distance_um, d * 1e5, 1.0) << "yaw " << k;
      EXPECT_GE(d, last - 1e-9) << "yaw " << k << ": voxels not in distance order";
      last = d;
    }
    EXPECT_EQ(all.size(), f.voxels.records.size()) << "duplicate offsets";
    EXPECT_EQ(got, expect) << "yaw " << k;
    EXPECT_EQ(got.size(), f.counted_voxel_count());
    EXPECT_GT(expect.size(), 300u);  // the test is not vacuous
    EXPECT_GT(f.record->occluder_count, 100u);
  }
}

TEST(BruteForce, OcclusionListsMatchSampledSegments) {
  const auto& tv = table().t.view;
  for (unsigned k = 0; k < 16; k += 3) {  // every stored frustum, most quarter turns
    const auto& y = tv.yaws()[k];
    const Cam cam = camera_for(y);
    const auto& f = tv.frustums()[y.frustum];
    const std::size_t n = f.voxels.records.size();
    std::vector<Key> keys(n);
    std::map<Key, std::uint32_t> index;
    for (std::uint32_t i = 0; i < n; ++i) index[keys[i] = rotated(f.voxels.records[i], y.quarter_turns)] = i;
    std::set<std::pair<std::uint32_t, std::uint32_t>> table_pairs;  // (v, u): v hides u
    for (std::uint32_t v = 0; v < n; ++v)
      for (std::uint32_t u : f.occluded_by(v)) table_pairs.insert({v, u});
    std::size_t touches = 0, pairs = 0;
    for (std::uint32_t u = 0; u < n; ++u) {
      if (f.is_occluder(u)) continue;  // only V_psi voxels are ever hidden (the verifier checks it)
      const V3 e = centre(keys[u]);
      // Dense sampling: every voxel containing a sample point is hit, and
      // must be in the table (in V_psi or an occluder) unless it holds the camera.
      std::set<std::uint32_t> sampled;
      const int samples = 4000;
      for (int s = 0; s <= samples; ++s) {
        const double t = static_cast<double>(s) / samples;
        const V3 p{cam.c[0] + t * (e[0] - cam.c[0]), cam.c[1] + t * (e[1] - cam.c[1]), cam.c[2] + t * (e[2] - cam.c[2])};
        const Key cell{static_cast<int>(std::floor(p[0])), static_cast<int>(std::floor(p[1])), static_cast<int>(std::floor(p[2]))};
        const auto it = index.find(cell);
        if (it != index.end() && it->second != u) sampled.insert(it->second);
        if (it == index.end() && !holds_camera(cam, cell))
          ADD_FAILURE() << "yaw " << k << ": voxel (" << cell[0] << "," << cell[1] << "," << cell[2] << ") on the segment to " << u
                        << " is neither in V_psi nor an occluder";
      }
      for (std::uint32_t v : sampled) EXPECT_TRUE(table_pairs.count({v, u})) << "yaw " << k << ": sampled hit " << v << " -> " << u << " missing";
      // Every other voxel: in the table exactly when the segment touches its cube.
      for (std::uint32_t v = 0; v < n; ++v) {
        if (v == u) continue;
        const double d = convex_min([&](double t) {
          const V3 p{cam.c[0] + t * (e[0] - cam.c[0]), cam.c[1] + t * (e[1] - cam.c[1]), cam.c[2] + t * (e[2] - cam.c[2])};
          return dist_point_cube(p, keys[v]);
        }, 0.0, 1.0);
        const bool in_table = table_pairs.count({v, u}) != 0;
        pairs += in_table;
        if (in_table && !sampled.count(v)) {
          // A corner/edge touch the samples missed: the float distance must be ~0.
          ++touches;
          EXPECT_LT(d, 1e-9) << "yaw " << k << ": table says " << v << " hides " << u << " but distance " << d;
        }
        if (!in_table) {
          EXPECT_GT(d, 1e-12) << "yaw " << k << ": " << v << " touches segment to " << u << " but not in O(v)";
        }
      }
    }
    EXPECT_EQ(pairs, table_pairs.size());
    EXPECT_GT(pairs, 2 * n);  // not vacuous
    // Sampling resolution is the limit only for exact touches (edges, corners).
    RecordProperty("touches_yaw_" + std::to_string(k), static_cast<int>(touches));
  }
}

TEST(BruteForce, FaceFootprintsAndFlags) {
  // Every voxel of a box around the frustum, listed in the table or not:
  // the table must hold exactly the candidate faces with pixels of the
  // voxels within the coverage range (V_psi and occluders alike).
  const auto& tv = table().t.view;
  const double cos70 = std::cos(70.0 * M_PI / 180.0);
  for (unsigned k = 0; k < 16; k += 5) {
    const auto& y = tv.yaws()[k];
    const Cam cam = camera_for(y);
    const auto& f = tv.frustums()[y.frustum];
    std::map<Key, std::uint32_t> index;
    for (std::uint32_t vi = 0; vi < f.voxels.records.size(); ++vi) index[rotated(f.voxels.records[vi], y.quarter_turns)] = vi;
    std::size_t faces_checked = 0, edge_pixels = 0, good = 0, occluder_faces = 0, near_faces = 0;
    for (int z = -10; z <= 10; ++z)
      for (int j = -10; j <= 10; ++j)
        for (int i = -10; i <= 10; ++i) {
          const Key key{i, j, z};
          const V3 c = centre(key);
          const bool in_cov = std::sqrt(dot(sub(c, cam.c), sub(c, cam.c))) < kCoverage;
          const auto it = index.find(key);
          if (it != index.end()) {
            EXPECT_EQ(in_cov, it->second < f.record->coverage_voxel_count) << "yaw " << k << " voxel " << it->second;
          }
          if (!in_cov || holds_camera(cam, key)) continue;
          // Table faces of this voxel, by world direction.
          std::map<int, std::uint32_t> tface;
          if (it != index.end())
            for (std::uint32_t fi = f.face_begin(it->second); fi < f.voxels.records[it->second].face_end; ++fi)
              tface[static_cast<int>(fmt::rotate_quarter(static_cast<fmt::FaceDir>(f.faces.records[fi].dir), y.quarter_turns))] = fi;
          for (int dir = 0; dir < 6; ++dir) {
            const int a = dir / 2;
            const bool pos = dir % 2;
            const double plane = pos ? key[a] + 1 : key[a];
            std::set<std::pair<int, int>> expect, on_edge;
            if (pos ? cam.c[a] > plane : cam.c[a] < plane) {
              // Every pixel centre's ray against the face: by projection when
              // the face is in front of the camera, else by a 3D hit.
              const bool front = excov::test::face_in_front(cam, key, dir);
              const auto q = front ? excov::test::project_face(cam, key, dir, kF, kCx, kCy) : excov::test::Quad{};
              for (int py = 0; py < kH; ++py)
                for (int px = 0; px < kW; ++px) {
                  bool edge = false;
                  double t = 0;
                  const bool in = front ? excov::test::in_quad(q, px, py, &edge)
                                        : excov::test::ray_hits_face(cam, key, dir, px, py, kF, kCx, kCy, t, &edge);
                  if (in) expect.insert({py, px});
                  if (edge) on_edge.insert({py, px});
                }
            }
            std::set<std::pair<int, int>> got;
            if (tface.count(dir)) {
              for (const auto& s : f.spans_of_face(tface[dir]))
                for (int x = s.x_begin; x < s.x_end; ++x) got.insert({s.row, x});
              EXPECT_EQ(f.faces.records[tface[dir]].pixel_count, got.size());
            }
            // Pixels exactly on a projected edge are decided by the exact 3D
            // predicate; the float test may say either. All others must agree.
            std::set<std::pair<int, int>> diff;
            std::set_symmetric_difference(expect.begin(), expect.end(), got.begin(), got.end(), std::inserter(diff, diff.end()));
            for (const auto& p : diff)
              EXPECT_TRUE(on_edge.count(p)) << "yaw " << k << " voxel (" << i << "," << j << "," << z << ") dir " << dir << " pixel ("
                                            << p.second << "," << p.first << ")" << (it == index.end() ? " (voxel not in the table)" : "");
            edge_pixels += diff.size();
            if (got.empty()) {
              EXPECT_FALSE(tface.count(dir)) << "face with no pixels stored";
              continue;
            }
            ++faces_checked;
            const bool occluder = f.is_occluder(it->second);
            occluder_faces += occluder;
            // good: angle to the ray from the voxel centre < 70 deg, >= 4
            // pixels, and the voxel's centre beyond the near plane.
            V3 nrm{0, 0, 0};
            nrm[a] = pos ? 1 : -1;
            const V3 to_cam = sub(cam.c, c);
            const bool angle_ok = std::acos(dot(nrm, to_cam) / std::sqrt(dot(to_cam, to_cam))) < 70.0 * M_PI / 180.0;
            ASSERT_NE(std::fabs(dot(nrm, to_cam) / std::sqrt(dot(to_cam, to_cam)) - cos70), 0.0);
            const double depth = dot(sub(c, cam.c), cam.z);
            ASSERT_NE(depth, kNear) << "a centre exactly on the near plane: decide it by hand";
            near_faces += depth < kNear;
            const bool want_good = angle_ok && got.size() >= 4 && depth > kNear;
            EXPECT_EQ((f.faces.records[tface[dir]].flags & fmt::kFaceGood) != 0, want_good)
                << "yaw " << k << " voxel (" << i << "," << j << "," << z << ") dir " << dir;
            good += want_good;
          }
        }
    EXPECT_GT(faces_checked, 400u);
    EXPECT_GT(good, 100u);
    EXPECT_GT(occluder_faces, 50u);  // shell and near-plane voxels show faces too
    EXPECT_GT(near_faces, 3u);
    RecordProperty("edge_pixels_yaw_" + std::to_string(k), static_cast<int>(edge_pixels));
  }
}

TEST(BruteForce, FootprintsOfTheFirstLayerTileTheImage) {
  // Faces sharing an edge must not leave cracks. A pixel ray enters every
  // voxel it crosses through a face on the camera side, so the footprints of
  // all frustum voxels cover every pixel whose ray crosses frustum voxels:
  // all pixels at least 8 px (0.2 rad, a whole voxel at 5 voxels depth)
  // inside the border.
  const auto& tv = table().t.view;
  const auto& f = tv.frustums()[0];
  std::vector<char> covered(kW * kH, 0);
  for (const auto& s : f.spans.records)
    for (int x = s.x_begin; x < s.x_end; ++x) covered[s.row * kW + x] = 1;
  int holes = 0;
  for (int y = 8; y < kH - 8; ++y)
    for (int x = 8; x < kW - 8; ++x) holes += !covered[y * kW + x];
  EXPECT_EQ(holes, 0);
}

TEST(BruteForce, SwathsMatchTheSweptCylinder) {
  const auto& tv = table().t.view;
  const double r = 1.5, hh = 0.5;  // 0.15 m radius, 0.1 m height, in voxels
  std::size_t ambiguous = 0;
  ASSERT_GT(tv.primitives().size(), 16u * 3);
  for (std::size_t p = 0; p < tv.primitives().size(); ++p) {
    const auto& pr = tv.primitives()[p];
    std::set<Key> got;
    for (const auto& v : tv.swath_of(p)) got.insert({v.dx, v.dy, v.dz});
    const V3 D{double(pr.dx), double(pr.dy), double(pr.dz)};
    for (int k = -4; k <= 4; ++k)
      for (int j = -6; j <= 6; ++j)
        for (int i = -6; i <= 6; ++i) {
          // t-range where the body's z extent [zc - hh, zc + hh] meets [k, k+1].
          double t0, t1;
          if (!excov::test::z_overlap(k, hh, D[2], t0, t1)) {
            EXPECT_FALSE(got.count({i, j, k}));
            continue;
          }
          const double d = convex_min([&](double t) {
            const double x = 0.5 + t * D[0], y = 0.5 + t * D[1];
            const double dx = std::max({i - x, 0.0, x - (i + 1)}), dy = std::max({j - y, 0.0, y - (j + 1)});
            return std::sqrt(dx * dx + dy * dy);
          }, t0, t1);
          const bool in = got.count({i, j, k}) != 0;
          if (std::fabs(d - r) < 1e-9) { ++ambiguous; continue; }  // tangent: exact rationals decide
          EXPECT_EQ(in, d < r) << "primitive " << p << " voxel (" << i << "," << j << "," << k << ") distance " << d;
        }
    // Turns: a cylinder turning on the spot sweeps only itself.
    if (pr.kind == 0) {
      EXPECT_EQ(got.size(), tv.swath_of(0).size());
    }
  }
  RecordProperty("tangent_cases", static_cast<int>(ambiguous));
}

TEST(BruteForce, TangentSwathVoxelsAreIncluded) {
  // Worked by hand: the MAV centre is at x = 0.5 voxel, radius 1.5 voxels, so
  // the disk reaches x = 2.0 exactly: voxel i = 2 ([2,3]) touches it and is in
  // the swath of a turn; voxel i = 3 is not. Same on every side.
  const auto& tv = table().t.view;
  std::set<Key> turn;
  for (const auto& v : tv.swath_of(0)) turn.insert({v.dx, v.dy, v.dz});
  ASSERT_EQ(tv.primitives()[0].kind, 0);
  EXPECT_TRUE(turn.count({2, 0, 0}));
  EXPECT_TRUE(turn.count({-2, 0, 0}));
  EXPECT_TRUE(turn.count({0, 2, 0}));
  EXPECT_FALSE(turn.count({3, 0, 0}));
  EXPECT_FALSE(turn.count({2, 2, 0}));  // corner (2,2) is 1.5*sqrt(2) away
  EXPECT_TRUE(turn.count({1, 1, 0}));   // corner (1,1) is 0.5*sqrt(2) away
  // z: centre 0.5, half height 0.5 -> [0, 1]: touches voxels k = -1 and k = 1.
  EXPECT_TRUE(turn.count({0, 0, 1}));
  EXPECT_TRUE(turn.count({0, 0, -1}));
  EXPECT_FALSE(turn.count({0, 0, 2}));
  // Voxels of a turn: k in {-1,0,1} x disk squares. Disk (closed, r = 1.5,
  // centre (0.5,0.5)): the 3x3 block [-1,1]^2 (distance <= 0.5 sqrt 2) plus
  // the four tangent squares (+-2,0), (0,+-2); (2,1) is sqrt(1.5^2+0.5^2)
  // = 1.58 away -> 13 squares.
  EXPECT_FALSE(turn.count({2, 1, 0}));
  EXPECT_EQ(turn.size(), 3u * 13u);
}

TEST(BruteForce, PrimitivesForHeadingZero) {
  // Worked by hand for yaw 0 (heading (1,0)), hfov = 2 atan(32/40) = 77.3 deg,
  // vfov = 2 atan(24/40) = 61.9 deg, max_step 2, vertical moves on:
  // lattice directions with gcd 1 within +-38.66 deg horizontally and
  // +-30.96 deg vertically: (1,0,0), (2,1,0), (2,-1,0), (2,0,1), (2,0,-1)
  // [elevation 26.6 deg], (2,1,1)? elevation atan(1/sqrt5) = 24.1 deg: in,
  // but its camera-frame direction must be inside both image axes at once:
  // X/Z = 0.5, Y/Z = 0.5 -> u = 51.5, v = 3.5: inside. So 4 diagonal-up/down
  // combinations (2,+-1,+-1) too. Plus two turns.
  const auto& tv = table().t.view;
  std::set<Key> straight;
  int turns = 0;
  for (const auto& p : tv.primitives_of_yaw(0)) {
    if (p.kind == 0) ++turns;
    else straight.insert({p.dx, p.dy, p.dz});
  }
  EXPECT_EQ(turns, 2);
  const std::set<Key> want{{1, 0, 0}, {2, 1, 0}, {2, -1, 0}, {2, 0, 1}, {2, 0, -1},
                           {2, 1, 1}, {2, 1, -1}, {2, -1, 1}, {2, -1, -1}};
  EXPECT_EQ(straight, want);
  for (const auto& p : tv.primitives_of_yaw(0)) {
    if (p.kind == 0) {
      EXPECT_EQ(p.cost_ms, 296u);  // atan(1/2) = 26.565 deg at 90 deg/s = 295.2 ms, rounded up
    } else {
      const double len = std::sqrt(double(p.dx * p.dx + p.dy * p.dy + p.dz * p.dz)) * 0.1;
      EXPECT_EQ(p.cost_ms, static_cast<std::uint32_t>(std::ceil(len * 1000 - 1e-9)));
      EXPECT_EQ(p.length_um, static_cast<std::uint32_t>(std::llround(len * 1e6)));
    }
  }
}

TEST(BruteForce, BoxSwathsMatchTheSweptBox) {
  // A 0.25 x 0.15 x 0.1 m box (2.5 x 1.5 x 1 voxels): straight moves keep
  // the yaw, so the swept shape is the box translated; a voxel is in the
  // swath when the rotated rectangle meets its square for some t. The
  // separating-axis gap (max over the 4 axes) is convex in t for a
  // translation, so golden-section search finds its minimum.
  auto c = excov::test::tiny_config();
  c.body.shape = excov::gen::BodyShape::kBox;
  c.body.box_size = {0.25, 0.15, 0.1};
  c.body.height = 0.1;
  const auto t = excov::test::build(c);
  const auto& tv = t.view;
  const double hx = 1.25, hy = 0.75, hh = 0.5;
  std::size_t checked = 0, tangent = 0;
  for (std::size_t p = 0; p < tv.primitives().size(); ++p) {
    const auto& pr = tv.primitives()[p];
    std::set<Key> got;
    for (const auto& v : tv.swath_of(p)) got.insert({v.dx, v.dy, v.dz});
    const auto& y = tv.yaws()[pr.start_yaw];
    const double n = std::hypot(y.heading_x, y.heading_y);
    const double cs = y.heading_x / n, sn = y.heading_y / n;
    if (pr.kind == 0) {
      // Turn: the circumscribed cylinder, radius = half diagonal.
      const double r = std::hypot(hx, hy);
      for (const auto& k : got) {
        const double dx = std::max({k[0] - 0.5, 0.0, 0.5 - (k[0] + 1)}), dy = std::max({k[1] - 0.5, 0.0, 0.5 - (k[1] + 1)});
        EXPECT_LE(std::hypot(dx, dy), r + 1e-12);
      }
      continue;
    }
    const double D[3] = {double(pr.dx), double(pr.dy), double(pr.dz)};
    for (int k = -4; k <= 4; ++k)
      for (int j = -6; j <= 6; ++j)
        for (int i = -6; i <= 6; ++i) {
          double t0, t1;
          if (!excov::test::z_overlap(k, hh, D[2], t0, t1)) continue;
          auto gap = [&](double tt) {
            const double x = 0.5 + tt * D[0], yy = 0.5 + tt * D[1];
            const double ax[4][2] = {{1, 0}, {0, 1}, {cs, sn}, {-sn, cs}};
            double g = -1e300;
            for (const auto& a : ax) {
              // Projections of the square and of the rectangle on axis a.
              double sq_lo = 1e300, sq_hi = -1e300;
              for (int cc = 0; cc < 4; ++cc) {
                const double pr2 = (i + (cc & 1)) * a[0] + (j + (cc >> 1)) * a[1];
                sq_lo = std::min(sq_lo, pr2);
                sq_hi = std::max(sq_hi, pr2);
              }
              const double centre = x * a[0] + yy * a[1];
              const double ext = hx * std::fabs(cs * a[0] + sn * a[1]) + hy * std::fabs(-sn * a[0] + cs * a[1]);
              g = std::max({g, sq_lo - (centre + ext), (centre - ext) - sq_hi});
            }
            return g;
          };
          const double g = convex_min(gap, t0, t1);
          if (std::fabs(g) < 1e-9) { ++tangent; continue; }
          EXPECT_EQ(got.count({i, j, k}) != 0, g < 0) << "primitive " << p << " voxel (" << i << "," << j << "," << k << ") gap " << g;
          ++checked;
        }
  }
  EXPECT_GT(checked, 10000u);
  RecordProperty("tangent_cases", static_cast<int>(tangent));
}
