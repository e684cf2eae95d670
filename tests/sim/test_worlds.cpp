// Worlds: the procedural office, the larger office and the maze
// (deterministic, closed, every free voxel at 1.5 m reachable from the
// start, the rooms counted by hand), and the loaders, on small files written here with hand-computed voxels, on bad
// files, and on the real environments in ../shared/data (skipped if absent).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <queue>
#include <set>
#include <tuple>

#include "maze_world.hpp"
#include "storeys_world.hpp"
#include "office_world.hpp"
#include "procedural_worlds.hpp"
#include "tool_errors.hpp"
#include "world_loader.hpp"

#include <sys/stat.h>
#include <chrono>

#include <octomap/OcTree.h>

using excov::VoxelKey;
using excov::sim::WorldGrid;

// make_office({}).fingerprint() of the classic office (seed 1), recorded.
constexpr std::uint64_t kClassicOfficeFingerprint = 0x10256a029b15f982;

namespace {

// One scratch folder per test process, removed when the process ends.
const std::filesystem::path& scratch_dir() {
  struct Dir {
    std::filesystem::path path = std::filesystem::temp_directory_path() / ("excov-worlds-" + std::to_string(::getpid()));
    Dir() { std::filesystem::create_directories(path); }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir d;
  return d.path;
}

std::string tmp_file(const std::string& name, const std::string& content) {
  const auto p = (scratch_dir() / name).string();
  std::ofstream(p, std::ios::binary) << content;
  return p;
}

// The message of the error loading `path` throws ("" when it loads), with
// its class: "world" (invalid content, exit 4), "limit" (over a size limit,
// exit 4), "io" (cannot be read, exit 3) or "start" (exit 4).
std::string error_of(const std::string& path, const excov::sim::LoadOptions& o = {}, std::string* kind = nullptr) {
  auto set = [&](const char* k) {
    if (kind) *kind = k;
  };
  set("");
  try {
    excov::sim::load_world(path, o);
  } catch (const excov::sim::WorldError& e) {
    set("world");
    return e.what();
  } catch (const excov::tools::LimitError& e) {
    set("limit");
    return e.what();
  } catch (const excov::tools::IoError& e) {
    set("io");
    return e.what();
  } catch (const excov::sim::StartError& e) {
    set("start");
    return e.what();
  }
  return "";
}

// Free voxels reachable from the start (6-connected), and whether the fill
// touched the grid's border (it must not: worlds are closed).
std::size_t flood(const WorldGrid& w, bool& leaked) {
  std::vector<char> seen(static_cast<std::size_t>(w.size_x()) * w.size_y() * w.size_z(), 0);
  auto id = [&](VoxelKey k) {
    return (static_cast<std::size_t>(k.z - w.min().z) * w.size_y() + (k.y - w.min().y)) * w.size_x() + (k.x - w.min().x);
  };
  std::queue<VoxelKey> q;
  q.push(w.start);
  seen[id(w.start)] = 1;
  std::size_t n = 0;
  leaked = false;
  while (!q.empty()) {
    const VoxelKey k = q.front();
    q.pop();
    ++n;
    const VoxelKey nb[6] = {{k.x - 1, k.y, k.z}, {k.x + 1, k.y, k.z}, {k.x, k.y - 1, k.z},
                            {k.x, k.y + 1, k.z}, {k.x, k.y, k.z - 1}, {k.x, k.y, k.z + 1}};
    for (const auto& m : nb) {
      if (!w.inside(m)) {
        leaked = true;
        continue;
      }
      if (w.occupied(m) || seen[id(m)]) continue;
      seen[id(m)] = 1;
      q.push(m);
    }
  }
  return n;
}

const std::string kData = std::string(EXCOV_SOURCE_DIR) + "/../shared/data/environments/";

// Free voxels of the slice at height z that the 3D fill from the start
// does not reach (0 when the slice is one piece with the start's space).
std::size_t unreached_in_slice(const WorldGrid& w, int z) {
  std::vector<char> seen(static_cast<std::size_t>(w.size_x()) * w.size_y() * w.size_z(), 0);
  auto id = [&](VoxelKey k) {
    return (static_cast<std::size_t>(k.z - w.min().z) * w.size_y() + (k.y - w.min().y)) * w.size_x() + (k.x - w.min().x);
  };
  std::queue<VoxelKey> q;
  q.push(w.start);
  seen[id(w.start)] = 1;
  while (!q.empty()) {
    const VoxelKey k = q.front();
    q.pop();
    const VoxelKey nb[6] = {{k.x - 1, k.y, k.z}, {k.x + 1, k.y, k.z}, {k.x, k.y - 1, k.z},
                            {k.x, k.y + 1, k.z}, {k.x, k.y, k.z - 1}, {k.x, k.y, k.z + 1}};
    for (const auto& m : nb)
      if (w.inside(m) && !w.occupied(m) && !seen[id(m)]) seen[id(m)] = 1, q.push(m);
  }
  std::size_t n = 0;
  for (int y = w.min().y; y <= w.max().y; ++y)
    for (int x = w.min().x; x <= w.max().x; ++x) n += !w.occupied({x, y, z}) && !seen[id({x, y, z})];
  return n;
}

// Pieces of free space in the slice at height z, 4-connected within it.
std::size_t pieces_in_slice(const WorldGrid& w, int z) {
  std::set<std::pair<int, int>> seen;
  std::size_t pieces = 0;
  for (int y = w.min().y; y <= w.max().y; ++y)
    for (int x = w.min().x; x <= w.max().x; ++x) {
      if (w.occupied({x, y, z}) || seen.count({x, y})) continue;
      ++pieces;
      std::queue<std::pair<int, int>> q;
      q.push({x, y});
      seen.insert({x, y});
      while (!q.empty()) {
        const auto [a, b] = q.front();
        q.pop();
        for (const auto& [da, db] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const VoxelKey m{a + da, b + db, z};
          if (w.inside(m) && !w.occupied(m) && seen.insert({m.x, m.y}).second) q.push({m.x, m.y});
        }
      }
    }
  return pieces;
}

}  // namespace

TEST(OfficeWorld, DeterministicPerSeedAndSized) {
  const auto a = excov::sim::make_office({}), b = excov::sim::make_office({});
  EXPECT_EQ(a.fingerprint(), b.fingerprint());
  excov::sim::OfficeParams p;
  p.seed = 2;
  EXPECT_NE(excov::sim::make_office(p).fingerprint(), a.fingerprint());
  EXPECT_EQ(a.size_x(), 200);
  EXPECT_EQ(a.size_y(), 150);
  EXPECT_EQ(a.size_z(), 30);
  EXPECT_FALSE(a.occupied(a.start));
  EXPECT_EQ(a.start.z, 10);  // 1 m: the paper's flight height
}

TEST(OfficeWorld, TheClassicOfficeIsTheOneEveryResultWasMeasuredOn) {
  // Its fingerprint as recorded when the larger office was added beside it:
  // results across versions compare runs on this very world.
  EXPECT_EQ(excov::sim::make_office({}).fingerprint(), kClassicOfficeFingerprint);
  excov::sim::ProceduralSpec spec;
  EXPECT_EQ(excov::sim::make_procedural_world(spec).fingerprint(), kClassicOfficeFingerprint);
  spec.name = "office";
  EXPECT_EQ(excov::sim::make_procedural_world(spec).fingerprint(), kClassicOfficeFingerprint);
}

TEST(LargeOffice, SizedByHandClosedAndEveryRoomReachable) {
  for (const auto& [rx, ry] : {std::pair{6u, 4u}, {3u, 3u}, {1u, 1u}, {2u, 5u}})
    for (std::uint32_t seed : {1u, 2u}) {
      SCOPED_TRACE(std::to_string(rx) + "x" + std::to_string(ry) + " seed " + std::to_string(seed));
      excov::sim::OfficeParams p;
      p.rooms_x = rx, p.rooms_y = ry, p.seed = seed;
      const auto w = excov::sim::make_office(p);
      EXPECT_EQ(w.name, "office-" + std::to_string(rx) + "x" + std::to_string(ry) + "-seed" + std::to_string(seed));
      // Along x: wall, 2 m end corridor, wall, 6 m a room, wall, corridor, wall.
      EXPECT_EQ(w.size_x(), 1 + 20 + 1 + 60 * static_cast<int>(rx) + 1 + 20 + 1);
      // Along y: the outer wall; per row 6.5 m and its north wall; the wall
      // on a corridor south of a row (the north rows of each pair); 2 m per
      // corridor (one per two rows); the outer wall after a last corridor.
      const int r = static_cast<int>(ry), corridors = (r + 1) / 2;
      EXPECT_EQ(w.size_y(), 1 + r * 66 + r / 2 + corridors * 20 + r % 2);
      EXPECT_EQ(w.size_z(), 30);
      bool leaked = false;
      flood(w, leaked);
      EXPECT_FALSE(leaked) << "free space reaches the border";
      EXPECT_FALSE(w.occupied(w.start));
      EXPECT_EQ(w.start.z, 10);
      // At 1.5 m (above desks, below door tops) every free voxel is one
      // space with the start: every room has a door.
      EXPECT_EQ(unreached_in_slice(w, 15), 0u);
      // At 2.5 m (above the doors) each room is its own piece and the
      // corridors one more: exactly rooms_x x rooms_y rooms.
      EXPECT_EQ(pieces_in_slice(w, 25), rx * ry + 1);
    }
  excov::sim::OfficeParams a, b;
  a.rooms_x = b.rooms_x = 4, a.rooms_y = b.rooms_y = 2;
  EXPECT_EQ(excov::sim::make_office(a).fingerprint(), excov::sim::make_office(b).fingerprint());
  b.seed = 2;
  EXPECT_NE(excov::sim::make_office(a).fingerprint(), excov::sim::make_office(b).fingerprint());
  excov::sim::OfficeParams bad;
  bad.rooms_x = 3;  // and rooms_y 0
  EXPECT_THROW(excov::sim::make_office(bad), excov::tools::InputError);
}

TEST(Maze, SizedClosedAndEveryCellReachable) {
  for (std::uint32_t seed : {1u, 2u, 3u, 4u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    excov::sim::MazeParams p;
    p.seed = seed;
    const auto w = excov::sim::make_maze(p);
    EXPECT_EQ(w.name, "maze-seed" + std::to_string(seed));
    EXPECT_EQ(w.size_x(), 351);  // 7 cells of 5 m and the last wall
    EXPECT_EQ(w.size_y(), 351);
    bool leaked = false;
    flood(w, leaked);
    EXPECT_FALSE(leaked);
    EXPECT_EQ(w.start, (VoxelKey{25, 25, 10}));
    // The spanning tree joins every cell, floor to ceiling: at 1.5 m (above
    // the crates) and at 2.5 m the free space is one piece.
    EXPECT_EQ(unreached_in_slice(w, 15), 0u);
    EXPECT_EQ(pieces_in_slice(w, 25), 1u);
  }
  excov::sim::MazeParams a, b;
  b.seed = 2;
  EXPECT_NE(excov::sim::make_maze(a).fingerprint(), excov::sim::make_maze(b).fingerprint());
  EXPECT_EQ(excov::sim::make_maze(a).fingerprint(), excov::sim::make_maze(a).fingerprint());
}

TEST(TwoStoreyOffice, TwoOfficeFloorsJoinedOnlyByTheAtrium) {
  for (std::uint32_t seed : {1u, 2u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    excov::sim::StoreysParams p;
    p.seed = seed;
    const auto w = excov::sim::make_two_storey_office(p);
    EXPECT_EQ(w.name, "two-storey-seed" + std::to_string(seed));
    // Two 30-voxel office floors sharing one slab: 59 voxels (5.9 m).
    EXPECT_EQ(w.size_x(), 200);
    EXPECT_EQ(w.size_y(), 150);
    EXPECT_EQ(w.size_z(), 59);
    excov::sim::OfficeParams o;
    o.seed = seed;
    const auto ground = excov::sim::make_office(o);
    o.seed = seed + 1;
    const auto upper = excov::sim::make_office(o);
    EXPECT_EQ(w.start, ground.start);
    // Outside the atrium's 4 x 4 m (x 80..119, y 55..94) each floor is its
    // office, voxel for voxel; inside it every cell from z 1 to 57 is free.
    std::size_t differ = 0, atrium_occupied = 0;
    for (std::int32_t z = 0; z < 59; ++z)
      for (std::int32_t y = 0; y < 150; ++y)
        for (std::int32_t x = 0; x < 200; ++x) {
          const bool in_atrium = x >= 80 && x < 120 && y >= 55 && y < 95 && z >= 1 && z <= 57;
          if (in_atrium) {
            atrium_occupied += w.occupied({x, y, z});
            continue;
          }
          const bool expect = (z < 30 && ground.occupied({x, y, z})) || (z >= 29 && upper.occupied({x, y, z - 29}));
          differ += w.occupied({x, y, z}) != expect;
        }
    EXPECT_EQ(differ, 0u);
    EXPECT_EQ(atrium_occupied, 0u);
    // Closed, and one space: a 6-connected flood from the start reaches
    // every free voxel at 1.5 m above each floor (z 15 and 44): the doors
    // on each floor, the atrium between them.
    bool leaked = false;
    flood(w, leaked);
    EXPECT_FALSE(leaked);
    std::set<std::tuple<int, int, int>> seen{{w.start.x, w.start.y, w.start.z}};
    std::queue<VoxelKey> q;
    q.push(w.start);
    while (!q.empty()) {
      const VoxelKey k = q.front();
      q.pop();
      for (const VoxelKey d : {VoxelKey{1, 0, 0}, VoxelKey{-1, 0, 0}, VoxelKey{0, 1, 0}, VoxelKey{0, -1, 0}, VoxelKey{0, 0, 1},
                               VoxelKey{0, 0, -1}}) {
        const VoxelKey m = k + d;
        if (w.inside(m) && !w.occupied(m) && seen.insert({m.x, m.y, m.z}).second) q.push(m);
      }
    }
    for (const std::int32_t z : {15, 44}) {
      std::size_t unreached = 0, free = 0;
      for (std::int32_t y = 0; y < 150; ++y)
        for (std::int32_t x = 0; x < 200; ++x)
          if (!w.occupied({x, y, z})) ++free, unreached += !seen.count({x, y, z});
      EXPECT_EQ(unreached, 0u) << "z " << z;
      EXPECT_GT(free, 20000u) << "z " << z;
    }
  }
  excov::sim::StoreysParams a, b;
  b.seed = 2;
  EXPECT_EQ(excov::sim::make_two_storey_office(a).fingerprint(), excov::sim::make_two_storey_office(a).fingerprint());
  EXPECT_NE(excov::sim::make_two_storey_office(a).fingerprint(), excov::sim::make_two_storey_office(b).fingerprint());
  excov::sim::ProceduralSpec spec;
  spec.name = "two-storey";
  EXPECT_EQ(excov::sim::make_procedural_world(spec).fingerprint(), excov::sim::make_two_storey_office(a).fingerprint());
}

TEST(ProceduralWorlds, NamesAndMisuse) {
  EXPECT_EQ(excov::sim::procedural_world_names(), "office, two-rooms, maze or two-storey");
  EXPECT_TRUE(excov::sim::is_procedural_world(""));
  EXPECT_TRUE(excov::sim::is_procedural_world("maze"));
  EXPECT_FALSE(excov::sim::is_procedural_world("office.ply"));
  excov::sim::ProceduralSpec spec;
  spec.name = "maze";
  spec.rooms_x = spec.rooms_y = 2;
  EXPECT_THROW(excov::sim::make_procedural_world(spec), excov::tools::UsageError);
  spec.name = "castle";
  EXPECT_THROW(excov::sim::make_procedural_world(spec), excov::tools::UsageError);
}

TEST(OfficeWorld, ClosedAndConnectedThroughDoors) {
  for (std::uint32_t seed : {1u, 2u, 3u, 7u}) {
    excov::sim::OfficeParams p;
    p.seed = seed;
    const auto w = excov::sim::make_office(p);
    bool leaked = false;
    const std::size_t reach = flood(w, leaked);
    EXPECT_FALSE(leaked) << "seed " << seed << ": free space reaches the border";
    const std::size_t free = static_cast<std::size_t>(w.size_x()) * w.size_y() * w.size_z() - w.occupied_count();
    // Every room has a door: nearly all free space is reachable from the
    // corridor (what is not: cells boxed in by furniture against walls).
    EXPECT_GT(reach, free * 98 / 100) << "seed " << seed << ": " << reach << " of " << free;
  }
}

TEST(WorldLoader, PcdAsciiVoxelsByHand) {
  // 0.1 m voxels: (0.05, 0.05, 0.05) -> (0,0,0); (1.01, -0.01, 0.3) -> (10,-1,3):
  // the fields are F4, and 0.3 as a float32 is 0.300000012, above the voxel
  // boundary at 0.3 (as a double it would be 0.29999999999999999, below it).
  const auto path = tmp_file("a.pcd",
                             "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
                             "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n0.05 0.05 0.05\n1.01 -0.01 0.3\n0.05 0.05 0.05\n");
  const auto w = excov::sim::load_world(path);
  EXPECT_EQ(w.occupied_count(), 2u);
  EXPECT_TRUE(w.occupied({0, 0, 0}));
  EXPECT_TRUE(w.occupied({10, -1, 3}));
  EXPECT_EQ(w.min(), (VoxelKey{-1, -2, -1}));  // one voxel of margin
  EXPECT_EQ(w.max(), (VoxelKey{11, 1, 4}));
  EXPECT_FALSE(w.occupied(w.start));
}

TEST(WorldLoader, PcdBinaryFloatAndDoubleAndExtraFields) {
  std::string hdr = "VERSION 0.7\nFIELDS x y z intensity\nSIZE 8 8 8 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n";
  std::string body;
  const double pts[2][3] = {{0.25, 0.35, 0.45}, {-0.25, 0.05, 1.95}};
  for (const auto& p : pts) {
    body.append(reinterpret_cast<const char*>(p), 24);
    const float intensity = 7;
    body.append(reinterpret_cast<const char*>(&intensity), 4);
  }
  const auto w = excov::sim::load_world(tmp_file("b.pcd", hdr + body));
  EXPECT_EQ(w.occupied_count(), 2u);
  EXPECT_TRUE(w.occupied({2, 3, 4}));
  EXPECT_TRUE(w.occupied({-3, 0, 19}));
  // Truncated binary data names the byte offset.
  const std::string e = error_of(tmp_file("c.pcd", hdr + body.substr(0, 40)));
  EXPECT_NE(e.find("c.pcd:byte " + std::to_string(hdr.size() + 40) + ": truncated binary data"), std::string::npos) << e;
}

TEST(WorldLoader, BadFilesNameFileAndLine) {
  const std::string head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n";
  auto e = error_of(tmp_file("t.pcd", head + "0 0 0\n"));
  EXPECT_NE(e.find("t.pcd:line 9: truncated: header says 2 points, file has 1"), std::string::npos) << e;
  e = error_of(tmp_file("n.pcd", head + "0 0 0\n1 nan 2\n"));
  EXPECT_NE(e.find("n.pcd:line 10: point is not finite"), std::string::npos) << e;
  e = error_of(tmp_file("x.pcd", head + "0 0 0\n1 two 2\n"));
  EXPECT_NE(e.find("x.pcd:line 10: expected a number, got 'two'"), std::string::npos) << e;
  e = error_of(tmp_file("h.pcd", "VERSION 0.7\nFIELDS x y z\nbogus line\n"));
  EXPECT_NE(e.find("h.pcd:line 3: not a PCD header line"), std::string::npos) << e;
  e = error_of(tmp_file("e.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA ascii\n"));
  EXPECT_NE(e.find("e.pcd: PCD has no points (empty cloud)"), std::string::npos) << e;
  e = error_of(tmp_file("f.bt", "not an octree\n"));
  EXPECT_NE(e.find("f.bt:line 1: not an OctoMap binary (.bt) file"), std::string::npos) << e;
  e = error_of(tmp_file("g.stlx", "x"));
  EXPECT_NE(e.find("unknown world file type '.stlx'"), std::string::npos) << e;
  std::string kind;
  e = error_of("/nonexistent/w.pcd", {}, &kind);
  EXPECT_NE(e.find("/nonexistent/w.pcd: cannot open world file: no such file"), std::string::npos) << e;
  EXPECT_EQ(kind, "io");
}

TEST(WorldLoader, TransformFloorCeilingAndStart) {
  const auto path = tmp_file("t2.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n1.05 0.05 0.55\n1.05 0.05 1.55\n");
  excov::sim::LoadOptions o;
  o.transform.yaw_deg = 90;  // (1.05, 0.05) -> (-0.05, 1.05)
  o.transform.translate = {0, 0, 1};
  o.add_floor = o.add_ceiling = true;
  const auto w = excov::sim::load_world(path, o);
  EXPECT_TRUE(w.occupied({-1, 10, 15}));
  EXPECT_TRUE(w.occupied({-1, 10, 25}));
  EXPECT_TRUE(w.occupied({w.min().x, w.min().y, 14}));  // floor slab under the lowest point
  EXPECT_TRUE(w.occupied({w.max().x, w.max().y, 26}));  // ceiling slab above the highest
  // A start in a wall or outside the box says which, and where.
  std::string kind;
  o.start = {std::array<double, 3>{-0.05, 1.05, 1.55}};
  std::string e = error_of(path, o, &kind);
  EXPECT_EQ(e, "--start (-0.05, 1.05, 1.55) m is in an occupied voxel of the world, (-1, 10, 15)");
  EXPECT_EQ(kind, "start");
  o.start = {std::array<double, 3>{50, 1.05, 1.55}};
  e = error_of(path, o, &kind);
  EXPECT_NE(e.find("--start (50, 1.05, 1.55) m is outside the world's box, ("), std::string::npos) << e;
  EXPECT_EQ(kind, "start");
}

// --margin: free space around the points on every side but below the floor;
// the floor slab spans it, the ceiling goes above it. Points: voxels
// (10,0,5) and (10,0,15) at 0.1 m; margin 0.25 m is 3 voxels (rounded up).
TEST(WorldLoader, MarginAddsFreeSpaceAroundButNotUnderTheFloor) {
  const auto path = tmp_file("m.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n1.05 0.05 0.55\n1.05 0.05 1.55\n");
  excov::sim::LoadOptions o;
  o.margin_m = 0.25;
  const auto w = excov::sim::load_world(path, o);
  EXPECT_EQ(w.min(), (VoxelKey{10 - 1 - 3, 0 - 1 - 3, 5 - 1 - 3}));
  EXPECT_EQ(w.max(), (VoxelKey{10 + 1 + 3, 0 + 1 + 3, 15 + 1 + 3}));
  EXPECT_EQ(w.occupied_count(), 2u);
  o.add_floor = o.add_ceiling = true;
  const auto c = excov::sim::load_world(path, o);
  EXPECT_EQ(c.min(), (VoxelKey{6, -4, 3}));   // floor at z = 4, one voxel below it, no margin under it
  EXPECT_EQ(c.max(), (VoxelKey{14, 4, 20}));  // ceiling at z = 15 + 1 + 3 = 19, one voxel above it
  EXPECT_EQ(c.occupied_count(), 2u + 2u * 9u * 9u);  // both slabs span the 9 x 9 voxels of the grown box
  EXPECT_TRUE(c.occupied({6, -4, 4}));
  EXPECT_TRUE(c.occupied({14, 4, 19}));
  EXPECT_FALSE(c.occupied({10, 0, 18}));  // the margin below the ceiling is free
  // A start in the margin, outside the points' own box, is accepted.
  o.start = {std::array<double, 3>{0.75, 0.35, 0.55}};  // voxel (7, 3, 5)
  EXPECT_EQ(excov::sim::load_world(path, o).start, (VoxelKey{7, 3, 5}));
  o.margin_m = -1;
  EXPECT_NE(error_of(path, o).find("margin must be 0 to 1000 m"), std::string::npos);
}

TEST(RealEnvironments, Geb079MatchesItsDocumentedVoxelCount) {
  if (!std::filesystem::exists(kData + "geb079.bt")) GTEST_SKIP() << kData << " not found: shared data absent";
  excov::sim::LoadOptions o;
  o.voxel_size_um = 80000;
  const auto w = excov::sim::load_world(kData + "geb079.bt", o);
  // SOURCES.md: 185,673 occupied voxels at 0.08 m, x [-8.00, 30.96], z [-0.32, 2.80].
  EXPECT_EQ(w.occupied_count(), 185673u);
  EXPECT_EQ(w.min().x + 1, -100);  // -8.00 / 0.08
  EXPECT_EQ(w.min().z + 1, -4);    // -0.32 / 0.08
  bool leaked = false;
  (void)flood(w, leaked);  // a real scan has gaps: just check it runs
  EXPECT_FALSE(w.occupied(w.start));
}

TEST(RealEnvironments, PointCloudsWithinTheirDocumentedBoxes) {
  struct Case {
    const char* file;
    double lo[3], hi[3];
  } cases[] = {{"office_surface.pcd", {-9.56, -14.13, -0.65}, {9.83, 14.34, 2.56}},
               {"christmore.pcd", {-5.19, -18.40, -1.27}, {5.19, 18.31, 36.97}}};
  for (const auto& c : cases) {
    if (!std::filesystem::exists(kData + c.file)) GTEST_SKIP() << kData << " not found: shared data absent";
    excov::sim::LoadOptions o;
    o.add_floor = true;
    const auto w = excov::sim::load_world(kData + c.file, o);
    // Occupied keys (inside the 1-voxel margin) cover the documented box.
    const double s = 0.1;
    EXPECT_EQ(w.min().x + 1, static_cast<int>(std::floor(c.lo[0] / s))) << c.file;
    EXPECT_EQ(w.max().y - 1, static_cast<int>(std::floor(c.hi[1] / s))) << c.file;
    EXPECT_EQ(w.max().z - 1, static_cast<int>(std::floor(c.hi[2] / s))) << c.file;
    EXPECT_GT(w.occupied_count(), 10000u) << c.file;
  }
}

namespace {
// One triangle in the plane z = 1/16 m with vertices (1/16,1/16), (5/16,1/16),
// (1/16,5/16), at 0.125 m voxels: every coordinate is a dyadic number, so the
// geometry is exact. By hand, in layer z = 0: the hypotenuse x + y = 3/8
// passes through the voxel corners (1/4, 1/8) and (1/8, 1/4), so the closed
// cubes (2,1) and (1,2) touch it; with (0,0), (1,0), (2,0), (0,1), (1,1),
// (0,2) that is 8 voxels, and no other layer.
const std::set<std::array<int, 3>> kTriangleVoxels{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0},
                                                   {1, 1, 0}, {0, 2, 0}, {2, 1, 0}, {1, 2, 0}};
std::set<std::array<int, 3>> occupied_set(const WorldGrid& w) {
  std::set<std::array<int, 3>> s;
  for (int z = w.min().z; z <= w.max().z; ++z)
    for (int y = w.min().y; y <= w.max().y; ++y)
      for (int x = w.min().x; x <= w.max().x; ++x)
        if (w.occupied({x, y, z})) s.insert({x, y, z});
  return s;
}
excov::sim::LoadOptions eighth() {
  excov::sim::LoadOptions o;
  o.voxel_size_um = 125000;
  return o;
}
}  // namespace

TEST(MeshLoaders, OneTriangleExactlyInEveryFormat) {
  const std::string stl_ascii = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0.0625 0.0625 0.0625\n"
                                "vertex 0.3125 0.0625 0.0625\nvertex 0.0625 0.3125 0.0625\nendloop\nendfacet\nendsolid t\n";
  std::string stl_bin(80, ' ');
  const std::uint32_t one = 1;
  stl_bin.append(reinterpret_cast<const char*>(&one), 4);
  const float tri[12] = {0, 0, 1, 0.0625f, 0.0625f, 0.0625f, 0.3125f, 0.0625f, 0.0625f, 0.0625f, 0.3125f, 0.0625f};
  stl_bin.append(reinterpret_cast<const char*>(tri), 48);
  stl_bin.append(2, '\0');
  const std::string obj = "# one triangle\nv 0.0625 0.0625 0.0625\nv 0.3125 0.0625 0.0625\nv 0.0625 0.3125 0.0625\nf 1 2 3\n";
  const std::string ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                          "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                          "0.0625 0.0625 0.0625\n0.3125 0.0625 0.0625\n0.0625 0.3125 0.0625\n3 0 1 2\n";
  for (const auto& [name, content] : std::vector<std::pair<std::string, std::string>>{
           {"a.stl", stl_ascii}, {"b.stl", stl_bin}, {"c.obj", obj}, {"d.ply", ply}}) {
    const auto w = excov::sim::load_world(tmp_file(name, content), eighth());
    EXPECT_EQ(occupied_set(w), kTriangleVoxels) << name;
  }
}

TEST(MeshLoaders, PlyBinaryPointCloudAndObjPolygons) {
  std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
                    "property double z\nproperty uchar red\nend_header\n";
  const double pts[2][3] = {{0.0625, 0.0625, 0.0625}, {1.0625, 0.0625, 0.0625}};
  for (const auto& p : pts) {
    ply.append(reinterpret_cast<const char*>(p), 24);
    ply.push_back('\x7f');
  }
  auto w = excov::sim::load_world(tmp_file("p.ply", ply), eighth());
  EXPECT_EQ(occupied_set(w), (std::set<std::array<int, 3>>{{0, 0, 0}, {8, 0, 0}}));
  // A quad as one polygon (fanned) with a negative (relative) index.
  const std::string obj = "v 0.0625 0.0625 0.0625\nv 0.1875 0.0625 0.0625\nv 0.1875 0.1875 0.0625\nv 0.0625 0.1875 0.0625\n"
                          "f 1/1 2/2 3/3 -1\n";
  w = excov::sim::load_world(tmp_file("q.obj", obj), eighth());
  EXPECT_EQ(occupied_set(w), (std::set<std::array<int, 3>>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}));
}

TEST(MeshLoaders, BadFilesNameFileAndPlace) {
  std::string stl_bin(80, ' ');
  const std::uint32_t two = 2;
  stl_bin.append(reinterpret_cast<const char*>(&two), 4);
  stl_bin.append(60, '\0');  // 2 triangles need 100 bytes
  auto e = error_of(tmp_file("t.stl", stl_bin));
  EXPECT_NE(e.find("t.stl:byte 80: binary STL says 2 triangles (184 bytes) but the file has 144 bytes"), std::string::npos) << e;
  e = error_of(tmp_file("u.stl", "solid x\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"));
  EXPECT_NE(e.find("u.stl:line 4: truncated: a facet ends after 2 vertices"), std::string::npos) << e;
  e = error_of(tmp_file("n.stl", "solid x\nvertex 0 0 nan\nvertex 1 0 0\nvertex 0 1 0\n"));
  EXPECT_NE(e.find("n.stl:line 2: vertex is not finite"), std::string::npos) << e;
  e = error_of(tmp_file("i.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n"));
  EXPECT_NE(e.find("i.obj:line 3: face index 7 outside the 2 vertices so far"), std::string::npos) << e;
  e = error_of(tmp_file("e.obj", "# nothing\n"));
  EXPECT_NE(e.find("e.obj: OBJ has no faces (empty)"), std::string::npos) << e;
  e = error_of(tmp_file("h.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"));
  EXPECT_NE(e.find("h.ply:line 4: truncated header"), std::string::npos) << e;
  e = error_of(tmp_file("r.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
                                 "end_header\n0 0 0\n"));
  EXPECT_NE(e.find("r.ply:line 8: truncated: element vertex has fewer than 2 rows"), std::string::npos) << e;
  e = error_of(tmp_file("m.ply", "plx\n"));
  EXPECT_NE(e.find("m.ply:line 1: not a PLY file"), std::string::npos) << e;
}

TEST(WorldLoader, StrayFarPointIsAClearErrorNotAnOutOfMemory) {
  const auto path = tmp_file("far.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n0 0 0\n5000 5000 5000\n");
  std::string kind;
  const auto e = error_of(path, {}, &kind);
  EXPECT_EQ(kind, "limit");
  EXPECT_NE(e.find("far.pcd: its box is 50003 x 50003 x 50003 voxels of 0.1 m"), std::string::npos) << e;
  EXPECT_NE(e.find("over the limit of 8.0 GiB"), std::string::npos) << e;
}

TEST(WorldLoader, FuzzRegressionPointsWithoutACount) {
  // Found by fuzz_world: "POINTS" with no value threw std::out_of_range
  // past the loader's WorldError contract.
  const auto e = error_of(tmp_file("fz.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS \nDATA ascii\n"));
  EXPECT_NE(e.find("fz.pcd:line 4: header field POINTS: expected one count"), std::string::npos) << e;
}

TEST(WorldLoader, FuzzRegressionCoordinatesBeyondTheKeyRange) {
  // Found by fuzz_world (UBSan): an OBJ vertex at y = 1e19 in a degenerate
  // triangle passed the box-size check and overflowed the int conversion of
  // the voxeliser. Every coordinate is now checked against the key range
  // before it becomes a key: meshes, points and octree leaves alike.
  const auto obj = error_of(tmp_file("far.obj", "v 1 1e19 1\nv 1 1e19 1\nv 1 1e19 1\nf 1 2 3\n"));
  EXPECT_NE(obj.find("far.obj: a point at (1, 1e+19, 1) m lies outside excov's key range"), std::string::npos) << obj;
  const auto pcd = error_of(tmp_file("far2.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n3e30 0 0\n"));
  EXPECT_NE(pcd.find("far2.pcd: a point at (3e+30, 0, 0) m lies outside excov's key range"), std::string::npos) << pcd;
  // The edge: 2^20 voxels of 0.1 m is 104857.6 m. Just inside, the world loads
  // (a 1,048,573 x 3 x 3 box); just outside, it is the key-range error.
  EXPECT_EQ(error_of(tmp_file("edge.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n0 0 0\n104857 0 0\n")), "");
  const auto out = error_of(tmp_file("edge2.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n0 0 0\n104858 0 0\n"));
  EXPECT_NE(out.find("outside excov's key range"), std::string::npos) << out;
}

TEST(WorldLoader, CountsAndIndicesAreCheckedBeforeConversion) {
  // The same class as the fuzz finding above, found by reading the loaders
  // for every float-to-integer conversion: a PLY list length or face index
  // read as a number, and PCD SIZE / COUNT values, are range-checked first.
  const std::string ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                          "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
  auto e = error_of(tmp_file("len.ply", ply + "1e20 0 1 2\n"));
  EXPECT_NE(e.find("len.ply:line 13: list length"), std::string::npos) << e;
  e = error_of(tmp_file("neg.ply", ply + "3 0 -1 2\n"));
  EXPECT_NE(e.find("neg.ply:line 13: face vertex index -1"), std::string::npos) << e;
  e = error_of(tmp_file("frac.ply", ply + "3 0 1.5 2\n"));
  EXPECT_NE(e.find("face vertex index 1.5"), std::string::npos) << e;
  EXPECT_EQ(error_of(tmp_file("ok.ply", ply + "3 0 1 2\n")), "");
  e = error_of(tmp_file("cnt.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 99999999999 1\nPOINTS 1\nDATA ascii\n0 0 0\n"));
  EXPECT_NE(e.find("cnt.pcd:line 4: header field COUNT: expected a count in [1, 65536], got '99999999999'"), std::string::npos) << e;
  e = error_of(tmp_file("size0.pcd", "FIELDS x y z\nSIZE 4 0 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n0 0 0\n"));
  EXPECT_NE(e.find("header field SIZE: expected a count in [1, 65536], got '0'"), std::string::npos) << e;
}

TEST(WorldLoader, HugeOctreeLeavesAreAClearErrorNotAnOutOfMemory) {
  // A tree at 1 km resolution: one leaf is 10^12 voxels of 0.1 m.
  octomap::OcTree tree(1000.0);
  tree.updateNode(octomap::point3d(0, 0, 0), true);
  const auto path = (scratch_dir() / "km.bt").string();
  ASSERT_TRUE(tree.writeBinary(path));
  std::string kind;
  auto e = error_of(path, {}, &kind);
  EXPECT_EQ(kind, "limit");
  EXPECT_NE(e.find("km.bt: its box is 10003 x 10003 x 10003 voxels of 0.1 m"), std::string::npos) << e;
  // A box within the limit whose leaves still expand beyond it.
  excov::sim::LoadOptions o;
  o.max_bytes = 4.1e12;
  e = error_of(path, o, &kind);
  EXPECT_EQ(kind, "limit");
  EXPECT_NE(e.find("km.bt: its octree leaves expand to 1000000000000 voxels at this resolution (about 10.9 TiB)"),
            std::string::npos)
      << e;
}

// A building as a mesh in three frames: z up in metres (the original), y up
// in metres (what glTF and most exporters write) and z up in millimetres
// (a CAD export), and y up in millimetres as STL. Coordinates are whole
// millimetres, so "1.234" and 1234 / 1000 are the same double: each copy
// must load to the same world as the original, voxel for voxel.
namespace {
struct Mm {
  long x, y, z;
};
// Boxes as 12 triangles each: walls, a floor, and a ramp that meets voxels
// at angles (the exact voxeliser decides every cube it touches).
std::vector<std::array<Mm, 3>> building_mm() {
  std::vector<std::array<Mm, 3>> t;
  auto box = [&](Mm a, Mm b) {
    const Mm c[8] = {{a.x, a.y, a.z}, {b.x, a.y, a.z}, {b.x, b.y, a.z}, {a.x, b.y, a.z},
                     {a.x, a.y, b.z}, {b.x, a.y, b.z}, {b.x, b.y, b.z}, {a.x, b.y, b.z}};
    const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                          {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
    for (const auto& q : f) t.push_back({c[q[0]], c[q[1]], c[q[2]]});
  };
  box({0, 0, -100}, {6000, 4000, 0});         // floor
  box({0, 0, 0}, {6000, 120, 2700});          // walls
  box({0, 3880, 0}, {6000, 4000, 2700});
  box({0, 0, 0}, {120, 4000, 2700});
  box({5880, 0, 0}, {6000, 4000, 2700});
  box({2950, 0, 0}, {3050, 2800, 2100});      // a partition with a gap
  t.push_back({Mm{1234, 777, 0}, Mm{2345, 1777, 1333}, Mm{1234, 2777, 0}});  // a ramp
  return t;
}
std::string fmt_m(long mm) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", static_cast<double>(mm) / 1000);
  return b;
}
// The mesh as OBJ, each vertex mapped by `f` and printed by `num`.
template <class F, class N>
std::string obj_of(const std::vector<std::array<Mm, 3>>& tris, F f, N num) {
  std::string s;
  for (const auto& t : tris)
    for (const auto& v : t) {
      const Mm p = f(v);
      s += "v " + num(p.x) + " " + num(p.y) + " " + num(p.z) + "\n";
    }
  for (std::size_t i = 0; i < tris.size(); ++i)
    s += "f " + std::to_string(3 * i + 1) + " " + std::to_string(3 * i + 2) + " " + std::to_string(3 * i + 3) + "\n";
  return s;
}
void expect_same_world(const WorldGrid& a, const WorldGrid& b, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(a.min(), b.min());
  ASSERT_EQ(a.size_x(), b.size_x());
  ASSERT_EQ(a.size_y(), b.size_y());
  ASSERT_EQ(a.size_z(), b.size_z());
  std::size_t differ = 0;
  for (int z = a.min().z; z <= a.max().z; ++z)
    for (int y = a.min().y; y <= a.max().y; ++y)
      for (int x = a.min().x; x <= a.max().x; ++x) differ += a.occupied({x, y, z}) != b.occupied({x, y, z});
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(a.start, b.start);
}
}  // namespace

TEST(WorldTransform, YUpAndMillimetreCopiesLoadToTheSameVoxels) {
  const auto tris = building_mm();
  const auto id = [](Mm p) { return p; };
  const auto to_y_up = [](Mm p) { return Mm{p.x, p.z, -p.y}; };  // the file's y is the world's z
  const auto mm = [](long v) { return std::to_string(v); };
  excov::sim::LoadOptions o;
  o.voxel_size_um = 100000;
  const WorldGrid ref = excov::sim::load_world(tmp_file("b-zup-m.obj", obj_of(tris, id, fmt_m)), o);
  EXPECT_GT(ref.occupied_count(), 3000u);

  excov::sim::LoadOptions y = o;
  y.transform.up = "y";
  expect_same_world(ref, excov::sim::load_world(tmp_file("b-yup-m.obj", obj_of(tris, to_y_up, fmt_m)), y), "y up, metres");

  excov::sim::LoadOptions m = o;
  ASSERT_TRUE(m.transform.set_units("mm"));
  expect_same_world(ref, excov::sim::load_world(tmp_file("b-zup-mm.obj", obj_of(tris, id, mm)), m), "z up, millimetres");

  // y up and millimetres at once, as an ascii STL.
  std::string stl = "solid b\n";
  for (const auto& t : tris) {
    stl += "facet normal 0 0 0\nouter loop\n";
    for (const auto& v : t) {
      const Mm p = to_y_up(v);
      stl += "vertex " + mm(p.x) + " " + mm(p.y) + " " + mm(p.z) + "\n";
    }
    stl += "endloop\nendfacet\n";
  }
  stl += "endsolid b\n";
  excov::sim::LoadOptions ym = m;
  ym.transform.up = "y";
  expect_same_world(ref, excov::sim::load_world(tmp_file("b-yup-mm.stl", stl), ym), "y up, millimetres, STL");

  // The other up axes, each written so that turning it up gives the original.
  const std::pair<const char*, Mm (*)(Mm)> others[] = {
      {"-y", [](Mm p) { return Mm{p.x, -p.z, p.y}; }},
      {"x", [](Mm p) { return Mm{p.z, p.y, -p.x}; }},
      {"-x", [](Mm p) { return Mm{-p.z, p.y, p.x}; }},
      {"-z", [](Mm p) { return Mm{p.x, -p.y, -p.z}; }},
  };
  for (const auto& [up, f] : others) {
    excov::sim::LoadOptions u = o;
    u.transform.up = up;
    expect_same_world(ref, excov::sim::load_world(tmp_file(std::string("b-") + up + ".obj", obj_of(tris, f, fmt_m)), u),
                      std::string("up ") + up);
  }
}

TEST(WorldTransform, RotateComposesRollPitchYawThenYawThenTranslate) {
  // One point, worked out by hand: roll 90 about x takes (1, 2, 3) to
  // (1, -3, 2); pitch 90 about y then takes it to (2, -3, -1); yaw 90 about
  // z to (3, 2, -1); --yaw 90 to (-2, 3, -1); the translation adds (10, 20, 30).
  excov::sim::WorldTransform t;
  t.rotate_deg = {90, 90, 90};
  t.yaw_deg = 90;
  t.translate = {10, 20, 30};
  const auto p = t.apply({1, 2, 3});
  EXPECT_NEAR(p[0], 8, 1e-12);
  EXPECT_NEAR(p[1], 23, 1e-12);
  EXPECT_NEAR(p[2], 29, 1e-12);
  EXPECT_TRUE(t.axis_aligned());
  t.rotate_deg = {0, 0, 30};
  EXPECT_FALSE(t.axis_aligned());
  // Units: millimetres divide, so whole millimetres become the nearest
  // double to their value in metres.
  excov::sim::WorldTransform u;
  ASSERT_TRUE(u.set_units("mm"));
  EXPECT_EQ(u.apply({1234, 0, 0})[0], 1.234);
  ASSERT_TRUE(u.set_units("in"));
  EXPECT_EQ(u.apply({100, 0, 0})[0], 100 * 0.0254);
  EXPECT_FALSE(u.set_units("furlong"));
}

TEST(WorldTransform, AnAbsurdSizeWarnsWithTheLikelyUnit) {
  const auto tris = building_mm();
  std::vector<std::string> warnings;
  excov::sim::LoadOptions o;
  o.voxel_size_um = 100000;
  o.warn = [&](const std::string& w) { warnings.push_back(w); };
  // In millimetres without --units: 6000 x 4000 x 2800 "metres", whose box
  // at 0.1 m is over the default limit; the error carries the hint too.
  std::string kind;
  const auto path = tmp_file("big.obj", obj_of(tris, [](Mm p) { return p; }, [](long v) { return std::to_string(v); }));
  const std::string e = error_of(path, o, &kind);
  EXPECT_EQ(kind, "limit");
  EXPECT_NE(e.find("over the limit of 8.0 GiB"), std::string::npos) << e;
  EXPECT_NE(e.find("if the file is in millimetres, add --units mm (6 x 4 x 2.8 m)"), std::string::npos) << e;
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("over 1 km: if the file is in millimetres, add --units mm"), std::string::npos) << warnings[0];
  // A building of metres: no warning.
  warnings.clear();
  (void)excov::sim::load_world(tmp_file("ok.obj", obj_of(tris, [](Mm p) { return p; }, fmt_m)), o);
  EXPECT_TRUE(warnings.empty());
  // Under half a metre: a warning, and the world still loads.
  (void)excov::sim::load_world(tmp_file("tiny.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n0 0 0\n0.2 0.1 0\n"), o);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("under 0.5 m"), std::string::npos) << warnings[0];
}

// Inputs that ask for more than they hold, or more memory than the limit:
// refused within a second, before anything of their size is allocated.
TEST(WorldLoader, ClaimsBeyondTheFileOrTheLimitAreRefusedAtOnce) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string kind;
  // A binary PCD claiming 4e8 points in a 105-byte file.
  const std::string bin = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 400000000\nHEIGHT 1\nPOINTS 400000000\nDATA binary\n";
  std::string e = error_of(tmp_file("claim.pcd", bin + std::string(105 - bin.size(), '\0')), {}, &kind);
  EXPECT_NE(e.find("truncated binary data: expected 4800000000 bytes for 400000000 points"), std::string::npos) << e;
  EXPECT_EQ(kind, "world");
  // An ascii PCD claiming 1e14 points.
  e = error_of(tmp_file("claim2.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 100000000000000\nHEIGHT 1\n"
                                      "POINTS 100000000000000\nDATA ascii\n0 0 0\n"),
               {}, &kind);
  EXPECT_NE(e.find("truncated: header says 100000000000000 points, file has 1"), std::string::npos) << e;
  // More points than a small limit allows, in a file that holds them.
  excov::sim::LoadOptions small;
  small.max_bytes = 1000;
  std::string rows;
  for (int i = 0; i < 100; ++i) rows += "0 0 0\n";
  e = error_of(tmp_file("many.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 100\nDATA ascii\n" + rows), small, &kind);
  EXPECT_EQ(kind, "limit");
  EXPECT_NE(e.find("the header asks for 100 points"), std::string::npos) << e;
  EXPECT_NE(e.find("--max-memory"), std::string::npos) << e;
  // The world's box over the limit (a 1 mm voxel over a 6 m building).
  excov::sim::LoadOptions fine;
  fine.voxel_size_um = 1000;
  e = error_of(tmp_file("fine.obj", obj_of(building_mm(), [](Mm p) { return p; }, fmt_m)), fine, &kind);
  EXPECT_EQ(kind, "limit");
  EXPECT_NE(e.find("voxels of 0.001 m"), std::string::npos) << e;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  // The procedural office at 1 mm: the same check.
  excov::sim::OfficeParams op;
  op.voxel_size_um = 1000;
  EXPECT_THROW(excov::sim::make_office(op), excov::tools::LimitError);
}

TEST(WorldLoader, RowsBeyondPointsAndAHeaderThatDisagreesAreRejected) {
  const std::string head = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n";
  std::string e = error_of(tmp_file("extra.pcd", head + "0 0 0\n1 1 1\n2 2 2\n"));
  EXPECT_NE(e.find("extra.pcd:line 10: a data row beyond the header's 2 points"), std::string::npos) << e;
  EXPECT_EQ(error_of(tmp_file("trail.pcd", head + "0 0 0\n1 1 1\n\n  \n")), "");  // blank lines are no rows
  e = error_of(tmp_file("wh.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 1\nPOINTS 2\nDATA ascii\n0 0 0\n1 1 1\n"));
  EXPECT_NE(e.find("POINTS 2 is not WIDTH x HEIGHT = 3 x 1"), std::string::npos) << e;
  // Binary: a whole row of bytes beyond POINTS.
  const std::string bh = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary\n";
  e = error_of(tmp_file("extrab.pcd", bh + std::string(24, '\0')));
  EXPECT_NE(e.find("data beyond the header's 1 points"), std::string::npos) << e;
}

TEST(WorldLoader, ADirectoryOrAFifoIsAnIoErrorNotAHang) {
  std::string kind;
  const std::string e = error_of(scratch_dir().string() + "/", {}, &kind);
  EXPECT_EQ(kind, "io");
  const auto dir = scratch_dir() / "d.pcd";
  std::filesystem::create_directories(dir);
  EXPECT_NE(error_of(dir.string(), {}, &kind).find("expected a world file, got a directory"), std::string::npos);
  EXPECT_EQ(kind, "io");
  const auto fifo = (scratch_dir() / "f.pcd").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(error_of(fifo, {}, &kind).find("expected a regular world file, got a FIFO"), std::string::npos);
  EXPECT_EQ(kind, "io");
}
