// The runtime queries against independent references written from the
// definitions (../shared/BRIEF.md), on random maps and hand-built scenes:
//  - I(s): floating-point ray marching from the camera centre through the map;
//  - C(s|S): a floating-point z-buffer projecting every face of every occupied
//    voxel with the pinhole model, and a literal per-pixel Alg. 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "excov/runtime/detail/query_core.hpp"
#include "excov/runtime/queries.hpp"
#include "excov/runtime/tables.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "support/float_reference.hpp"
#include "support/tiny_table.hpp"

namespace fmt = excov::format;
using excov::Label;
using excov::LatticeState;
using excov::VoxelKey;
using excov::VoxelMap;
using excov::YawBin;
using excov::test::Cam;
using excov::test::dot;
using excov::test::sub;
using excov::test::V3;

namespace {

// Tiny config, by hand (voxel units): camera 1 voxel ahead of the MAV voxel
// centre, f = 40 px, cx = 31.5, cy = 23.5, 64x48, coverage 8, theta 70, p 4.
constexpr double kF = 40, kCx = 31.5, kCy = 23.5, kCoverage = 8, kNear = 1.5;
constexpr int kW = 64, kH = 48, kP = 4;

struct Fixture {
  excov::test::BuiltTable built = excov::test::build(excov::test::tiny_config());
  excov::Tables tables = std::move(excov::Tables::from_memory(built.bytes(), "tiny").value());
  // The same file with 32-bit hider lists (what a frustum of more than
  // 65,536 voxels gets).
  excov::Tables wide = std::move(excov::Tables::from_memory(built.bytes(), "tiny", {.narrow_hiders = false}).value());
};
Fixture& fx() {
  static Fixture f;
  return f;
}

Cam camera_at(const excov::Tables& t, LatticeState s) {
  const auto& y = t.view().yaws()[s.yaw.value()];
  return excov::test::tiny_camera(s.position.x, s.position.y, s.position.z, y.heading_x, y.heading_y);
}
V3 centre(const VoxelKey& k) { return {k.x + 0.5, k.y + 0.5, k.z + 0.5}; }

// V_psi in world keys (from the table: membership is tested against brute
// force in test_bruteforce): the voxels I(s) may count.
std::vector<VoxelKey> frustum_keys(const excov::Tables& t, LatticeState s) {
  const auto& y = t.yaw(s.yaw);
  std::vector<VoxelKey> out;
  for (std::size_t v = 0; v < y.frustum->voxels.records.size(); ++v)
    if (!y.frustum->is_occluder(v)) out.push_back(s.position + excov::rotated_offset(y.frustum->voxels.records[v], y.quarter_turns));
  return out;
}

// Every occupied voxel of the map in the state's gathered box (which holds
// every cube that meets the view volume), whether the table lists it or not.
std::vector<VoxelKey> occupied_in_box(const VoxelMap& map, const excov::Tables& t, LatticeState s) {
  const auto& box = t.yaw(s.yaw).box;
  std::vector<VoxelKey> out;
  for (int z = box.min.z; z <= box.max.z; ++z)
    for (int y = box.min.y; y <= box.max.y; ++y)
      for (int x = box.min.x; x <= box.max.x; ++x)
        if (const VoxelKey k = s.position + VoxelKey{x, y, z}; map.label(k) == Label::kOccupied) out.push_back(k);
  return out;
}

bool holds_camera(const Cam& cam, const VoxelKey& k) { return excov::test::holds_camera(cam, {k.x, k.y, k.z}); }

double dist_point_cube(const V3& p, const VoxelKey& k) {
  const double kk[3] = {double(k.x), double(k.y), double(k.z)};
  double s = 0;
  for (int a = 0; a < 3; ++a) {
    const double d = std::max({kk[a] - p[a], 0.0, p[a] - (kk[a] + 1)});
    s += d * d;
  }
  return std::sqrt(s);
}

// --- I(s) by ray marching ---------------------------------------------------
// A ray from the camera centre to every unknown V_psi centre, stopped by the
// first occupied voxel whose closed cube it meets, whether that voxel is in
// V_psi, one of the table's occluders, or neither.
struct GainRef {
  std::uint32_t gain = 0;
  std::uint32_t touch_only = 0;  // unknown voxels hidden only by an edge/corner touch
};
GainRef information_gain_by_ray_marching(const VoxelMap& map, const excov::Tables& t, LatticeState s) {
  const Cam cam = camera_at(t, s);
  const auto keys = frustum_keys(t, s);
  std::vector<VoxelKey> occupied;
  for (const auto& k : occupied_in_box(map, t, s))
    if (!holds_camera(cam, k)) occupied.push_back(k);
  GainRef r;
  for (const auto& u : keys) {
    if (map.label(u) != Label::kUnknown) continue;
    const V3 e = centre(u);
    const V3 d = sub(e, cam.c);
    const double len = std::sqrt(dot(d, d));
    const int steps = static_cast<int>(len / 0.004) + 1;
    bool hit = false;
    for (int i = 0; i <= steps && !hit; ++i) {
      const double f = static_cast<double>(i) / steps;
      const VoxelKey k{static_cast<int>(std::floor(cam.c[0] + f * d[0])), static_cast<int>(std::floor(cam.c[1] + f * d[1])),
                       static_cast<int>(std::floor(cam.c[2] + f * d[2]))};
      hit = k != u && !holds_camera(cam, k) && map.label(k) == Label::kOccupied;
    }
    if (hit) continue;
    // Marching misses segments that only graze a cube's edge or corner; the
    // definition (closed cubes) counts those as hidden. Find them exactly
    // enough with a float distance: < 1e-9 voxel is a touch.
    bool touch = false;
    for (const auto& v : occupied) {
      if (v == u) continue;
      // Cubes whose centre is farther than sqrt(3)/2 from the segment cannot touch it.
      const V3 vc = centre(v), w = sub(vc, cam.c);
      const double tc = std::clamp(dot(w, d) / dot(d, d), 0.0, 1.0);
      if (excov::test::norm(sub(w, {tc * d[0], tc * d[1], tc * d[2]})) > 0.8661) continue;
      double a = 0, b = 1;
      auto g = [&](double tt) { return dist_point_cube({cam.c[0] + tt * d[0], cam.c[1] + tt * d[1], cam.c[2] + tt * d[2]}, v); };
      for (int it = 0; it < 200; ++it) {
        const double m1 = a + (b - a) * 0.382, m2 = a + (b - a) * 0.618;
        if (g(m1) < g(m2)) b = m2; else a = m1;
      }
      if (std::min({g(a), g(0), g(1)}) < 1e-9) { touch = true; break; }
    }
    if (touch) ++r.touch_only;
    else ++r.gain;
  }
  return r;
}

// --- C(s|S) by a float z-buffer -----------------------------------------------
struct FaceId {
  VoxelKey voxel;
  int dir;
  auto operator<=>(const FaceId&) const = default;
};
// Every face of every occupied voxel of the map within the coverage range
// is drawn (those nearer than the near plane too: they hide); a face counts
// when it is good, its voxel's centre is beyond the near plane, and it owns
// a pixel.
std::uint32_t coverage_by_z_buffer(const VoxelMap& map, const excov::Tables& t, LatticeState s, std::set<FaceId>* counted = nullptr) {
  const Cam cam = camera_at(t, s);
  std::vector<double> depth(kW * kH, 1e300);
  std::vector<int> owner(kW * kH, -1);
  std::vector<FaceId> faces;
  std::vector<int> pixels;  // full (unoccluded) footprint size
  std::vector<bool> good;
  for (const auto& k : occupied_in_box(map, t, s)) {
    const V3 c = centre(k);
    if (std::sqrt(dot(sub(c, cam.c), sub(c, cam.c))) >= kCoverage || holds_camera(cam, k)) continue;
    const bool beyond_near = dot(sub(c, cam.c), cam.z) > kNear;
    for (int dir = 0; dir < 6; ++dir) {
      const int a = dir / 2;
      const bool pos = dir % 2;
      const int kk[3] = {k.x, k.y, k.z};
      const double plane = pos ? kk[a] + 1 : kk[a];
      if (!(pos ? cam.c[a] > plane : cam.c[a] < plane)) continue;
      VoxelKey nb = k;
      (a == 0 ? nb.x : a == 1 ? nb.y : nb.z) += pos ? 1 : -1;
      if (map.label(nb) == Label::kOccupied) continue;  // interior face
      // A face reaching behind the camera plane (next to the camera on a
      // diagonal yaw) cannot be projected: hit-test every pixel ray in 3D.
      const bool in_front = excov::test::face_in_front(cam, {k.x, k.y, k.z}, dir);
      const auto q = in_front ? excov::test::project_face(cam, {k.x, k.y, k.z}, dir, kF, kCx, kCy) : excov::test::Quad{};
      const int id = static_cast<int>(faces.size());
      int count = 0;
      for (int py = 0; py < kH; ++py)
        for (int px = 0; px < kW; ++px) {
          double t3 = 0;
          if (in_front ? !excov::test::in_quad(q, px, py)
                       : !excov::test::ray_hits_face(cam, {k.x, k.y, k.z}, dir, px, py, kF, kCx, kCy, t3))
            continue;
          ++count;
          // Depth along the pixel ray to the face plane.
          const double x = (px - kCx) / kF, y = (py - kCy) / kF;
          const V3 dw{x * cam.x[0] + y * cam.y[0] + cam.z[0], x * cam.x[1] + y * cam.y[1] + cam.z[1],
                      x * cam.x[2] + y * cam.y[2] + cam.z[2]};
          const double tt = (plane - cam.c[a]) / dw[a];
          if (tt < depth[py * kW + px] - 1e-12) {
            depth[py * kW + px] = tt;
            owner[py * kW + px] = id;
          }
        }
      faces.push_back({k, dir});
      pixels.push_back(count);
      V3 n{0, 0, 0};
      n[a] = pos ? 1 : -1;
      const V3 to_cam = sub(cam.c, c);
      good.push_back(beyond_near && std::acos(dot(n, to_cam) / std::sqrt(dot(to_cam, to_cam))) < 70.0 * M_PI / 180.0 && count >= kP);
    }
  }
  std::set<int> visible(owner.begin(), owner.end());
  std::uint32_t n = 0;
  for (int id : visible) {
    if (id < 0 || !good[id]) continue;
    const auto& f = faces[id];
    if (map.observed_faces(f.voxel) & (1u << f.dir)) continue;
    ++n;
    if (counted) counted->insert(f);
  }
  return n;
}

// Literal Alg. 2 (per-pixel buffer of face ids, same table and rules as the
// fast path, no spans-as-bits): must agree exactly.
std::uint32_t coverage_literal(const VoxelMap& map, const excov::Tables& t, LatticeState s) {
  const auto& y = t.yaw(s.yaw);
  const auto& f = *y.frustum;
  std::vector<std::int64_t> buf(kW * kH, -1);
  std::vector<std::pair<std::uint32_t, int>> ids;  // face index -> (voxel, world dir)
  for (std::uint32_t v = 0; v < f.record->coverage_voxel_count; ++v) {
    const VoxelKey k = s.position + excov::rotated_offset(f.voxels.records[v], y.quarter_turns);
    if (map.label(k) != Label::kOccupied) continue;
    for (std::uint32_t fi = f.face_begin(v); fi < f.voxels.records[v].face_end; ++fi) {
      const int wd = static_cast<int>(fmt::rotate_quarter(fmt::FaceDir(f.faces.records[fi].dir), y.quarter_turns));
      VoxelKey nb = k;
      (wd / 2 == 0 ? nb.x : wd / 2 == 1 ? nb.y : nb.z) += wd % 2 ? 1 : -1;
      if (map.label(nb) == Label::kOccupied) continue;
      for (const auto& sp : f.spans_of_face(fi))
        for (int x = sp.x_begin; x < sp.x_end; ++x)
          if (buf[sp.row * kW + x] < 0) buf[sp.row * kW + x] = fi;
    }
  }
  std::set<std::int64_t> vis(buf.begin(), buf.end());
  std::uint32_t n = 0;
  for (std::uint32_t v = 0; v < f.record->coverage_voxel_count; ++v) {
    const VoxelKey k = s.position + excov::rotated_offset(f.voxels.records[v], y.quarter_turns);
    for (std::uint32_t fi = f.face_begin(v); fi < f.voxels.records[v].face_end; ++fi) {
      if (!vis.count(fi) || !(f.faces.records[fi].flags & fmt::kFaceGood)) continue;
      const int wd = static_cast<int>(fmt::rotate_quarter(fmt::FaceDir(f.faces.records[fi].dir), y.quarter_turns));
      if (!(map.observed_faces(k) & (1u << wd))) ++n;
    }
  }
  return n;
}

VoxelMap random_map(std::uint32_t seed, LatticeState s, double p_occupied, double p_unknown, double p_observed) {
  VoxelMap m(fx().tables.voxel_size_um());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const auto& box = fx().tables.yaw(s.yaw).box;
  for (int z = box.min.z; z <= box.max.z; ++z)
    for (int y = box.min.y; y <= box.max.y; ++y)
      for (int x = box.min.x; x <= box.max.x; ++x) {
        const VoxelKey k = s.position + VoxelKey{x, y, z};
        const double r = u(rng);
        if (r < p_occupied) {
          m.set_label(k, Label::kOccupied);
          if (u(rng) < p_observed) m.mark_faces_observed(k, static_cast<std::uint8_t>(rng() & 0x3F));
        } else if (r < p_occupied + p_unknown) {
          // leave unknown
        } else {
          m.set_label(k, Label::kFree);
        }
      }
  return m;
}

}  // namespace

TEST(Queries, OpenReportsErrorsWithoutThrowing) {
  auto missing = excov::Tables::open("/nonexistent/x.excov");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, excov::ErrorCode::kIo);
  EXPECT_NE(missing.error().message.find("/nonexistent/x.excov"), std::string::npos);
  auto img = fx().built.image;
  reinterpret_cast<std::byte*>(img.data())[200] ^= std::byte{1};
  auto bad = excov::Tables::from_memory({reinterpret_cast<const std::byte*>(img.data()), img.size() * 8}, "bad.excov");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, excov::ErrorCode::kInvalidTable);
  EXPECT_NE(bad.error().message.find("bad.excov: invalid table file: section"), std::string::npos) << bad.error().message;
  // Structure-only verification accepts a flipped payload bit the CRC would catch.
  auto img2 = fx().built.image;
  const auto& sec = fx().tables.view().sections().back();
  reinterpret_cast<std::byte*>(img2.data())[sec.offset + sec.size / 2] ^= std::byte{0x40};
  auto fast = excov::Tables::from_memory({reinterpret_cast<const std::byte*>(img2.data()), img2.size() * 8}, "x", {false});
  auto full = excov::Tables::from_memory({reinterpret_cast<const std::byte*>(img2.data()), img2.size() * 8}, "x", {true});
  EXPECT_FALSE(full);
  (void)fast;  // may or may not pass structure checks, but must not crash
}

TEST(Queries, BadArguments) {
  const auto& t = fx().tables;
  excov::QueryScratch scratch(t);
  VoxelMap map(t.voxel_size_um());
  auto r = excov::information_gain(map, t, {{0, 0, 0}, YawBin(16)}, scratch);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, excov::ErrorCode::kBadArgument);
  EXPECT_NE(r.error().message.find("yaw bin 16 out of range [0, 16)"), std::string::npos) << r.error().message;
  r = excov::coverage_gain(map, t, {{excov::kKeyLimit - 3, 0, 0}, YawBin(0)}, scratch);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("leaves the map's key range"), std::string::npos) << r.error().message;
  VoxelMap other(200000);
  r = excov::information_gain(other, t, {{0, 0, 0}, YawBin(0)}, scratch);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, excov::ErrorCode::kMismatch);
  EXPECT_NE(r.error().message.find("100000 um voxels, the map has 200000 um"), std::string::npos) << r.error().message;
}

TEST(Queries, EmptyMapSeesEverythingUnknownAndNoFaces) {
  const auto& t = fx().tables;
  excov::QueryScratch scratch(t);
  VoxelMap map(t.voxel_size_um());
  for (std::uint16_t y = 0; y < 16; ++y) {
    const LatticeState s{{5, -3, 2}, YawBin(y)};
    EXPECT_EQ(excov::information_gain(map, t, s, scratch).value(), t.yaw(s.yaw).frustum->counted_voxel_count());
    EXPECT_EQ(excov::coverage_gain(map, t, s, scratch).value(), 0u);
  }
}

TEST(Queries, InformationGainMatchesRayMarchingOnRandomMaps) {
  const auto& t = fx().tables;
  excov::QueryScratch scratch(t);
  std::uint32_t seed = 1, touches = 0, total = 0;
  for (double occ : {0.01, 0.05, 0.15})
    for (double unk : {0.2, 0.6, 0.95})
      for (std::uint16_t yaw : {0, 1, 2, 3, 6, 13}) {
        const LatticeState s{{static_cast<int>(seed % 7) - 3, -static_cast<int>(seed % 5), 1}, YawBin(yaw)};
        const VoxelMap map = random_map(seed++, s, occ, unk, 0.0);
        const auto ref = information_gain_by_ray_marching(map, t, s);
        const auto fast = excov::information_gain(map, t, s, scratch).value();
        // Exact: the fast path counts exactly the voxels the ray marcher sees
        // unoccluded; touch-only cases are hidden by definition (closed cubes).
        EXPECT_EQ(fast, ref.gain) << "occ " << occ << " unknown " << unk << " yaw " << yaw << " (touch-only: " << ref.touch_only << ")";
        touches += ref.touch_only;
        total += fast;
      }
  EXPECT_GT(total, 1000u);
  RecordProperty("touch_only_cases", static_cast<int>(touches));
}

// The floored walk (goal selection's): above the floor the exact I(s), at or
// below it an upper bound on I(s) that is itself at most the floor.
TEST(Queries, InformationGainAboveAFloorIsExactAboveItAndABoundBelow) {
  const auto& t = fx().tables;
  excov::QueryScratch scratch(t);
  std::uint32_t seed = 100, exact = 0, bounded = 0, strict = 0;
  for (double occ : {0.0, 0.01, 0.05, 0.15})
    for (double unk : {0.2, 0.6, 0.95})
      for (std::uint16_t yaw : {0, 1, 2, 5, 11}) {
        const LatticeState s{{static_cast<int>(seed % 7) - 3, -static_cast<int>(seed % 5), 1}, YawBin(yaw)};
        const VoxelMap map = random_map(seed++, s, occ, unk, 0.0);
        const std::uint32_t gain = excov::information_gain(map, t, s, scratch).value();
        for (std::uint32_t floor : {0u, 1u, gain / 2, gain == 0 ? 0u : gain - 1, gain, gain + 1, 3 * gain + 7, 1u << 30}) {
          const std::uint32_t r = excov::information_gain_above(map, t, s, floor, scratch).value();
          if (r > floor) {
            EXPECT_EQ(r, gain) << "floor " << floor << ", occ " << occ << " unknown " << unk << " yaw " << yaw;
            ++exact;
          } else {
            EXPECT_GE(r, gain) << "floor " << floor << ", occ " << occ << " unknown " << unk << " yaw " << yaw;
            ++bounded;
            strict += r > gain;  // the walk stopped early
          }
          if (floor < gain) {
            EXPECT_EQ(r, gain) << "a floor below I(s) changes nothing";
          }
        }
      }
  std::printf("%u exact answers, %u bounds, %u of them above I(s) (the walk stopped early)\n", exact, bounded, strict);
  EXPECT_GT(strict, 0u) << "some walk stops before its last occupied voxel";
}

// H(u), derived at open, is O(v) reversed: the same (v, u) pairs, each
// list ascending; 16-bit where the frustum allows, else 32-bit.
TEST(Queries, HiderListsAreTheOcclusionListsReversed) {
  for (const excov::Tables* table : {&fx().tables, &fx().wide}) {
    const auto& t = *table;
    for (std::uint16_t yaw = 0; yaw < t.yaw_count(); ++yaw) {
      const auto& y = t.yaw(YawBin(yaw));
      EXPECT_EQ(y.hiders16.empty(), table == &fx().wide);
      const auto& f = *y.frustum;
      const auto n = static_cast<std::uint32_t>(f.voxels.records.size());
      std::set<std::pair<std::uint32_t, std::uint32_t>> forward, backward;  // (v, u): v hides u
      for (std::uint32_t v = 0; v < n; ++v)
        for (const auto u : f.occluded_by(v)) forward.insert({v, u});
      ASSERT_EQ(y.hiders_end.size(), n);
      for (std::uint32_t u = 0; u < n; ++u)
        for (std::uint32_t k = y.hiders_begin(u); k < y.hiders_end[u]; ++k) {
          if (k > y.hiders_begin(u)) {
            EXPECT_LT(y.hider(k - 1), y.hider(k)) << "H(" << u << ") ascending";
          }
          backward.insert({y.hider(k), u});
        }
      EXPECT_EQ(y.hider_count(), f.occlusion.records.size());
      EXPECT_EQ(forward, backward) << "yaw " << yaw;
      EXPECT_GT(forward.size(), 100u);
    }
  }
}

// The two ways of applying occlusion (the paper's forward marking, and each
// unknown voxel asking its hiders) give the ray marcher's I(s), with a
// floor the same contract, on maps from nearly all unknown to nearly all
// known (where goal selection's kCheaper goes backward); the 16-bit and the
// 32-bit hider lists give the same answers, bounds included.
TEST(Queries, ForwardAndBackwardOcclusionPassesBothGiveI) {
  using excov::detail::OcclusionPass;
  const auto& t = fx().tables;
  excov::QueryScratch scratch(t);
  std::size_t wide_checked = 0;
  std::vector<std::uint8_t> state(t.max_voxel_records());
  std::uint32_t seed = 500, nonzero = 0;
  for (double occ : {0.02, 0.15, 0.4})
    for (double unk : {0.03, 0.3, 0.9})
      for (std::uint16_t yaw : {0, 3, 7, 12}) {
        const LatticeState s{{static_cast<int>(seed % 7) - 3, -static_cast<int>(seed % 5), 1}, YawBin(yaw)};
        const VoxelMap map = random_map(seed++, s, occ, unk, 0.0);
        const std::uint32_t ref = information_gain_by_ray_marching(map, t, s).gain;
        const std::uint8_t* cells = excov::gather_frustum(map, t, s, scratch).value();
        nonzero += ref > 0;
        for (const auto pass : {OcclusionPass::kForward, OcclusionPass::kBackward, OcclusionPass::kCheaper}) {
          const auto name = pass == OcclusionPass::kForward ? "forward" : pass == OcclusionPass::kBackward ? "backward" : "cheaper";
          EXPECT_EQ(excov::detail::information_gain_core(t.yaw(s.yaw), cells, state.data(), 0, pass), ref)
              << name << ", occ " << occ << " unknown " << unk << " yaw " << yaw;
          for (std::uint32_t floor : {1u, ref / 2, ref == 0 ? 0u : ref - 1, ref, ref + 3}) {
            const std::uint32_t r = excov::detail::information_gain_core(t.yaw(s.yaw), cells, state.data(), floor, pass);
            EXPECT_EQ(excov::detail::information_gain_core(fx().wide.yaw(s.yaw), cells, state.data(), floor, pass), r)
                << name << " floor " << floor << ", 32-bit hiders";
            ++wide_checked;
            if (r > floor) {
              EXPECT_EQ(r, ref) << name << " floor " << floor;
            } else {
              EXPECT_GE(r, ref) << name << " floor " << floor;
            }
            if (floor < ref) {
              EXPECT_EQ(r, ref) << name << " floor " << floor << " below I(s)";
            }
          }
        }
      }
  EXPECT_GT(nonzero, 20u);
  EXPECT_EQ(wide_checked, 3u * 3 * 4 * 3 * 5);
}

TEST(Queries, CoverageMatchesLiteralAlg2ExactlyAndZBufferClosely) {
  const auto& t = fx().tables;
  excov::QueryScratch scratch(t);
  std::uint32_t seed = 100;
  long fast_sum = 0, ref_sum = 0, abs_diff = 0;
  for (double occ : {0.03, 0.1, 0.3})
    for (double obs : {0.0, 0.5})
      for (std::uint16_t yaw : {0, 1, 2, 3, 5, 10}) {
        const LatticeState s{{static_cast<int>(seed % 5), 2, -static_cast<int>(seed % 3)}, YawBin(yaw)};
        const VoxelMap map = random_map(seed++, s, occ, 0.3, obs);
        const auto fast = excov::coverage_gain(map, t, s, scratch).value();
        EXPECT_EQ(fast, coverage_literal(map, t, s)) << "occ " << occ << " yaw " << yaw;
        const auto ref = coverage_by_z_buffer(map, t, s);
        fast_sum += fast;
        ref_sum += ref;
        abs_diff += std::labs(static_cast<long>(fast) - static_cast<long>(ref));
        // Alg. 2 orders by voxel-centre distance instead of per-pixel depth and
        // samples pixels on shared edges for both faces: a few faces per view
        // can differ from a true z-buffer.
        EXPECT_LE(std::labs(static_cast<long>(fast) - static_cast<long>(ref)), 3 + static_cast<long>(ref) / 10)
            << "occ " << occ << " yaw " << yaw << " fast " << fast << " z-buffer " << ref;
      }
  EXPECT_GT(ref_sum, 500);
  RecordProperty("coverage_fast_sum", static_cast<int>(fast_sum));
  RecordProperty("coverage_zbuffer_sum", static_cast<int>(ref_sum));
  RecordProperty("coverage_abs_diff", static_cast<int>(abs_diff));
}

// ---- Hand-built scenes (yaw 0: camera at (1.5, 0.5, 0.5) looking along +x) ----

namespace {
void wall(VoxelMap& m, int x, int y0, int y1, int z0, int z1) {
  for (int z = z0; z <= z1; ++z)
    for (int y = y0; y <= y1; ++y) m.set_label({x, y, z}, Label::kOccupied);
}
void fill_free(VoxelMap& m, int x1) {
  for (int z = -8; z <= 8; ++z)
    for (int y = -10; y <= 10; ++y)
      for (int x = 0; x <= x1; ++x) m.set_label({x, y, z}, Label::kFree);
}
}  // namespace

TEST(QueriesScenes, OneWall) {
  const auto& t = fx().tables;
  excov::QueryScratch scratch(t);
  VoxelMap m(t.voxel_size_um());
  wall(m, 6, -10, 10, -8, 8);  // wall 4.5 voxels ahead of the camera, wider than the view
  const LatticeState s{{0, 0, 0}, YawBin(0)};
  std::set<FaceId> ref_faces;
  const auto ref = coverage_by_z_buffer(m, t, s, &ref_faces);
  EXPECT_EQ(excov::coverage_gain(m, t, s, scratch).value(), ref);
  // By hand: only -x faces of the wall are candidates (the camera sees the
  // wall's front); the wall fills the image, and the faces at the image
  // border are the small ones. Every -x face with >= 4 pixels and angle < 70
  // is counted: all counted faces are -x faces of x = 6.
  for (const auto& f : ref_faces) {
    EXPECT_EQ(f.voxel.x, 6);
    EXPECT_EQ(f.dir, 0);
  }
  EXPECT_GT(ref, 20u);
  // Behind the wall everything is hidden, along the frustum's edges too:
  // a ray there crosses the wall in an occluder voxel (centre outside V_psi).
  const auto gain = excov::information_gain(m, t, s, scratch).value();
  const auto& y = t.yaw(s.yaw);
  std::uint32_t in_front = 0;
  for (std::size_t v = 0; v < y.frustum->voxels.records.size(); ++v)
    in_front += !y.frustum->is_occluder(v) && y.frustum->voxels.records[v].dx < 6;
  EXPECT_EQ(gain, information_gain_by_ray_marching(m, t, s).gain);
  EXPECT_EQ(gain, in_front);
}

TEST(QueriesScenes, WallBehindAWallAddsNothing) {
  const auto& t = fx().tables;
  excov::QueryScratch scratch(t);
  VoxelMap a(t.voxel_size_um()), b(t.voxel_size_um());
  // A 5x3 wall 4.5 voxels ahead, and the same wall 2 voxels further: in
  // perspective the far one is entirely inside the near one's shadow.
  wall(a, 6, -2, 2, -1, 1);
  wall(b, 6, -2, 2, -1, 1);
  wall(b, 8, -2, 2, -1, 1);
  const LatticeState s{{0, 0, 0}, YawBin(0)};
  EXPECT_EQ(excov::coverage_gain(a, t, s, scratch).value(), excov::coverage_gain(b, t, s, scratch).value());
  EXPECT_EQ(excov::information_gain(a, t, s, scratch).value(), excov::information_gain(b, t, s, scratch).value());
}

TEST(QueriesScenes, VoxelSeenEdgeOnIsNotCounted) {
  // A single voxel straight ahead at the camera's height: its +-y and +-z
  // faces are edge-on (camera in their planes' ... not strictly outside) and
  // never candidates; only its -x face counts.
  const auto& t = fx().tables;
  excov::QueryScratch scratch(t);
  VoxelMap m(t.voxel_size_um());
  fill_free(m, 5);
  m.set_label({4, 0, 0}, Label::kOccupied);  // camera at y = 0.5, z = 0.5: inside the voxel's y and z slabs
  const LatticeState s{{0, 0, 0}, YawBin(0)};
  EXPECT_EQ(excov::coverage_gain(m, t, s, scratch).value(), 1u);
  std::set<FaceId> faces;
  coverage_by_z_buffer(m, t, s, &faces);
  ASSERT_EQ(faces.size(), 1u);
  EXPECT_EQ(faces.begin()->dir, 0);
  // Seen at a grazing angle the side face is bad: a voxel 1 step left at
  // distance 2.5 ahead shows its +y... (-y) face at atan(2.5/ (1 - 0.5))...
  // that face is under 70 degrees only when |dy| is large enough; here the
  // -y face of (4,-1,0) has its normal at 79 degrees to the camera ray.
}

TEST(QueriesScenes, FaceJustUnderPPixelsIsNotCounted) {
  // With p = 30: faces of 27-29 and 30-33 pixels with a good angle (by hand
  // from the geometry): alone in the map, mark_observed must record a face
  // of >= 30 pixels (when it owns a pixel its sibling faces do not) and never
  // one of fewer.
  auto cfg = excov::test::tiny_config();
  cfg.min_face_pixels = 30;
  const auto built = excov::test::build(cfg);
  const auto t = std::move(excov::Tables::from_memory(built.bytes(), "p30").value());
  excov::QueryScratch scratch(t);
  const auto& f = *t.yaw(YawBin(0)).frustum;
  const double cos70 = std::cos(70.0 * M_PI / 180.0);
  int found3 = 0, found4 = 0;
  for (std::uint32_t v = 0; v < f.record->coverage_voxel_count; ++v) {
    const auto& r = f.voxels.records[v];
    for (std::uint32_t fi = f.face_begin(v); fi < r.face_end; ++fi) {
      const auto& face = f.faces.records[fi];
      if (face.pixel_count < 27 || face.pixel_count > 33) continue;
      const V3 c{r.dx + 0.5, r.dy + 0.5, r.dz + 0.5}, cam{1.5, 0.5, 0.5};
      V3 n{0, 0, 0};
      n[face.dir / 2] = face.dir % 2 ? 1 : -1;
      const V3 tc = sub(cam, c);
      if (!(dot(n, tc) > cos70 * std::sqrt(dot(tc, tc)))) continue;
      // Pixels of earlier faces of the same voxel are drawn first.
      std::set<std::pair<int, int>> earlier;
      for (std::uint32_t g = f.face_begin(v); g < fi; ++g)
        for (const auto& sp : f.spans_of_face(g))
          for (int x = sp.x_begin; x < sp.x_end; ++x) earlier.insert({sp.row, x});
      bool owns = false;
      for (const auto& sp : f.spans_of_face(fi))
        for (int x = sp.x_begin; x < sp.x_end; ++x) owns |= !earlier.count({sp.row, x});
      VoxelMap m(t.voxel_size_um());
      m.set_label({r.dx, r.dy, r.dz}, Label::kOccupied);
      ASSERT_TRUE(excov::mark_observed(m, t, {{0, 0, 0}, YawBin(0)}, scratch));
      const bool marked = m.observed_faces({r.dx, r.dy, r.dz}) & (1u << face.dir);
      if (face.pixel_count < 30) {
        EXPECT_FALSE(marked) << face.pixel_count << "-pixel face of voxel " << v;
        ++found3;
      } else {
        EXPECT_EQ(marked, owns) << face.pixel_count << "-pixel face of voxel " << v;
        found4 += owns;
      }
    }
  }
  EXPECT_GE(found3, 1);
  EXPECT_GE(found4, 1);
}

TEST(QueriesScenes, ObservedFaceInFrontOccludesANewOne) {
  const auto& t = fx().tables;
  excov::QueryScratch scratch(t);
  VoxelMap m(t.voxel_size_um());
  fill_free(m, 9);
  m.set_label({4, 0, 0}, Label::kOccupied);  // in front, covers the one behind
  m.set_label({7, 0, 0}, Label::kOccupied);
  const LatticeState s{{0, 0, 0}, YawBin(0)};
  EXPECT_EQ(excov::coverage_gain(m, t, s, scratch).value(), 1u);  // only the front voxel's -x face
  // Observe it; the face behind stays hidden by it: gain 0, not 1.
  EXPECT_EQ(excov::mark_observed(m, t, s, scratch).value(), 1u);
  EXPECT_EQ(m.observed_faces({4, 0, 0}), excov::face_bit(fmt::FaceDir::kNegX));
  EXPECT_EQ(excov::coverage_gain(m, t, s, scratch).value(), 0u);
  EXPECT_EQ(coverage_by_z_buffer(m, t, s), 0u);
  // Remove the front voxel: now the one behind is new.
  m.set_label({4, 0, 0}, Label::kFree);
  EXPECT_EQ(excov::coverage_gain(m, t, s, scratch).value(), 1u);
}

TEST(QueriesScenes, MarkObservedIsSubmodularBookkeeping) {
  // C(s|S) after marking s is 0 for s itself, and never increases for any
  // other state (diminishing returns).
  const auto& t = fx().tables;
  excov::QueryScratch scratch(t);
  const LatticeState s0{{0, 0, 0}, YawBin(0)};
  VoxelMap m = random_map(7, s0, 0.1, 0.3, 0.0);
  std::vector<LatticeState> others;
  for (std::uint16_t y = 0; y < 16; y += 3) others.push_back({{1, 0, 0}, YawBin(y)});
  std::vector<std::uint32_t> before;
  for (const auto& o : others) before.push_back(excov::coverage_gain(m, t, o, scratch).value());
  const auto c0 = excov::coverage_gain(m, t, s0, scratch).value();
  EXPECT_EQ(excov::mark_observed(m, t, s0, scratch).value(), c0);
  EXPECT_EQ(excov::coverage_gain(m, t, s0, scratch).value(), 0u);
  for (std::size_t i = 0; i < others.size(); ++i) EXPECT_LE(excov::coverage_gain(m, t, others[i], scratch).value(), before[i]);
}

TEST(VoxelMapTest, CursorLabelsEqualLabelAlongAnyKeySequence) {
  VoxelMap m(100000);
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> at(-40, 40), lab(0, 2);
  for (int i = 0; i < 20000; ++i) m.set_label({at(rng), at(rng), at(rng)}, static_cast<Label>(lab(rng)));
  m.set_label({excov::kKeyLimit - 1, 0, 0}, Label::kOccupied);
  auto c = m.cursor();
  // Runs of neighbours (the same block, then across block edges), jumps,
  // and keys outside the key range.
  VoxelKey k{0, 0, 0};
  std::uniform_int_distribution<int> step(-1, 1), jump(0, 30);
  for (int i = 0; i < 200000; ++i) {
    if (jump(rng) == 0) k = {at(rng), at(rng), at(rng)};
    else k = k + VoxelKey{step(rng), step(rng), step(rng)};
    ASSERT_EQ(c.label(k), m.label(k)) << k.x << "," << k.y << "," << k.z;
  }
  for (const VoxelKey far : {VoxelKey{excov::kKeyLimit - 1, 0, 0}, VoxelKey{excov::kKeyLimit, 0, 0},
                             VoxelKey{-excov::kKeyLimit - 1, 0, 0}, VoxelKey{0, 0, excov::kKeyLimit}})
    EXPECT_EQ(c.label(far), m.label(far));
  EXPECT_EQ(c.label({excov::kKeyLimit - 1, 0, 0}), Label::kOccupied);
}

TEST(VoxelMapTest, LabelsFacesGatherAndClamping) {
  VoxelMap m(100000);
  const std::vector<VoxelKey> keys{{0, 0, 0}, {-1, -1, -1}, {15, 16, -17}, {-1000, 999, 3}, {excov::kKeyLimit - 1, 0, 0}};
  for (const auto& k : keys) m.set_label(k, Label::kOccupied);
  for (const auto& k : keys) EXPECT_EQ(m.label(k), Label::kOccupied);
  EXPECT_EQ(m.label({1, 0, 0}), Label::kUnknown);
  m.set_label({excov::kKeyLimit, 0, 0}, Label::kOccupied);  // outside the range: ignored
  EXPECT_EQ(m.label({excov::kKeyLimit, 0, 0}), Label::kUnknown);
  m.mark_faces_observed({-1, -1, -1}, 0x21);
  EXPECT_EQ(m.observed_faces({-1, -1, -1}), 0x21);
  EXPECT_EQ(m.label({-1, -1, -1}), Label::kOccupied);
  // gather == per-voxel reads, across block boundaries and negative keys.
  const excov::KeyBox box{{-20, -3, -18}, {17, 18, 4}};
  std::vector<std::uint8_t> out((17 + 21) * (18 + 4) * (4 + 19));
  m.gather(box, out.data());
  std::size_t i = 0;
  for (int z = box.min.z; z <= box.max.z; ++z)
    for (int y = box.min.y; y <= box.max.y; ++y)
      for (int x = box.min.x; x <= box.max.x; ++x, ++i)
        ASSERT_EQ(out[i], excov::pack_cell(m.label({x, y, z}), m.observed_faces({x, y, z}))) << x << "," << y << "," << z;
  // Log-odds clamp and labels follow the sign.
  m.integrate({3, 3, 3}, 30000);
  EXPECT_EQ(m.log_odds({3, 3, 3}), 896);
  EXPECT_EQ(m.label({3, 3, 3}), Label::kOccupied);
  m.integrate({3, 3, 3}, -30000);
  EXPECT_EQ(m.log_odds({3, 3, 3}), -512);
  EXPECT_EQ(m.label({3, 3, 3}), Label::kFree);
}

TEST(VoxelGridTest, CheckedAndUncheckedConversions) {
  const excov::VoxelGrid g(100000);
  EXPECT_EQ(*g.key(0.05, -0.05, 1.0), (VoxelKey{0, -1, 10}));
  EXPECT_EQ(g.key_unchecked(0.15, 0.25, -0.35), (VoxelKey{1, 2, -4}));
  EXPECT_FALSE(g.key(std::nan(""), 0, 0));
  EXPECT_FALSE(g.key(INFINITY, 0, 0));
  EXPECT_FALSE(g.key(0, 1e9, 0));
  EXPECT_TRUE(g.key(0, 0.1 * (excov::kKeyLimit - 1), 0));
}
