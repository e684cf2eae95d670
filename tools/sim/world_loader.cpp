#include "world_loader.hpp"

#include "mesh_files.hpp"
#include "tool_errors.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <vector>

namespace excov::sim {

namespace {

using P3 = std::array<double, 3>;

[[noreturn]] void fail(const std::string& path, const std::string& where, const std::string& what) {
  throw WorldError(path + (where.empty() ? "" : ":" + where) + ": " + what);
}
[[noreturn]] void fail_limit(const std::string& path, const std::string& what) { throw tools::LimitError(path + ": " + what); }

std::string extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  std::string e = dot == std::string::npos ? "" : path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

// Points of a PCD file (v0.7 / v0.6 header; DATA ascii or binary; x y z as F4 or F8).
// Bytes held per point while loading (the point, its cube, its key).
constexpr double kBytesPerPoint = sizeof(P3) + sizeof(std::pair<P3, double>) + sizeof(VoxelKey);

void check_points(const std::string& path, double points, double max_bytes) {
  if (points * kBytesPerPoint <= max_bytes) return;
  fail_limit(path, "the header asks for " + tools::human_count(points) + " points (about " +
                       tools::human_bytes(points * kBytesPerPoint) + " to load), over the limit of " +
                       tools::human_bytes(max_bytes) + ": --max-memory GIB raises it");
}

std::vector<P3> read_pcd(const std::string& path, double max_bytes) {
  std::ifstream f = tools::open_input(path, "world file");
  const double file_bytes = static_cast<double>(std::filesystem::file_size(path));
  std::vector<std::string> fields;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  std::size_t points = 0, width = 0, height = 1;
  std::string data, line;
  int line_no = 0;
  bool have_points = false;
  while (std::getline(f, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    auto rest = [&]() {
      std::vector<std::string> v;
      for (std::string t; ls >> t;) v.push_back(t);
      return v;
    };
    auto num = [&](const std::string& t) -> long long {
      try {
        std::size_t used = 0;
        const long long v = std::stoll(t, &used);
        if (used != t.size() || v < 0) throw std::invalid_argument(t);
        return v;
      } catch (const std::exception&) {
        fail(path, "line " + std::to_string(line_no), "header field " + key + ": expected a count, got '" + t + "'");
      }
    };
    auto small = [&](long long v, const std::string& t) {  // SIZE and COUNT: bytes and columns per field
      if (v < 1 || v > 1 << 16)
        fail(path, "line " + std::to_string(line_no), "header field " + key + ": expected a count in [1, 65536], got '" + t + "'");
      return static_cast<int>(v);
    };
    auto one = [&]() {  // the single value of WIDTH / HEIGHT / POINTS
      const auto v = rest();
      if (v.size() != 1) fail(path, "line " + std::to_string(line_no), "header field " + key + ": expected one count");
      return num(v[0]);
    };
    if (key == "VERSION") continue;
    if (key == "FIELDS") fields = rest();
    else if (key == "SIZE") for (const auto& t : rest()) sizes.push_back(small(num(t), t));
    else if (key == "TYPE") for (const auto& t : rest()) types.push_back(t.empty() ? '?' : t[0]);
    else if (key == "COUNT") for (const auto& t : rest()) counts.push_back(small(num(t), t));
    else if (key == "WIDTH") width = static_cast<std::size_t>(one());
    else if (key == "HEIGHT") height = static_cast<std::size_t>(one());
    else if (key == "VIEWPOINT") continue;
    else if (key == "POINTS") { points = static_cast<std::size_t>(one()); have_points = true; }
    else if (key == "DATA") { auto r = rest(); data = r.empty() ? "" : r[0]; break; }
    else fail(path, "line " + std::to_string(line_no), "not a PCD header line: '" + line.substr(0, 40) + "'");
  }
  if (data.empty()) fail(path, "line " + std::to_string(line_no), "no DATA line: not a PCD file, or truncated header");
  if (fields.empty()) fail(path, "", "PCD header has no FIELDS line");
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (sizes.size() != fields.size() || types.size() != fields.size() || counts.size() != fields.size())
    fail(path, "", "PCD header: FIELDS, SIZE, TYPE and COUNT have different lengths");
  if (!have_points) points = width * height;
  else if (width * height != points && width != 0)
    fail(path, "", "PCD header: POINTS " + std::to_string(points) + " is not WIDTH x HEIGHT = " + std::to_string(width) + " x " +
                       std::to_string(height));
  int ix = -1, iy = -1, iz = -1;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (fields[i] == "x") ix = static_cast<int>(i);
    if (fields[i] == "y") iy = static_cast<int>(i);
    if (fields[i] == "z") iz = static_cast<int>(i);
  }
  if (ix < 0 || iy < 0 || iz < 0) fail(path, "", "PCD has no x, y and z fields");
  for (int i : {ix, iy, iz})
    if (types[static_cast<std::size_t>(i)] != 'F' || (sizes[static_cast<std::size_t>(i)] != 4 && sizes[static_cast<std::size_t>(i)] != 8))
      fail(path, "", "PCD field '" + fields[static_cast<std::size_t>(i)] + "': expected type F size 4 or 8");
  if (points == 0) fail(path, "", "PCD has no points (empty cloud)");
  const std::streamoff header_end = f.tellg() < 0 ? static_cast<std::streamoff>(file_bytes) : static_cast<std::streamoff>(f.tellg());
  const double data_bytes = file_bytes - static_cast<double>(header_end);
  std::size_t columns = 0, stride = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    columns += static_cast<std::size_t>(counts[i]);
    stride += static_cast<std::size_t>(sizes[i]) * static_cast<std::size_t>(counts[i]);
  }
  // What the header claims, against the file's size, before any
  // allocation: an ascii row takes at least a character and a separator a
  // value (so a claim beyond that is found truncated by reading), a binary
  // one exactly `stride` bytes (checked here, at once).
  const double least = data == "ascii" ? 2.0 * static_cast<double>(columns) : static_cast<double>(stride);
  const auto start = static_cast<std::size_t>(header_end);
  if (data == "binary" && static_cast<double>(points) * least > data_bytes)
    fail(path, "byte " + std::to_string(start + static_cast<std::size_t>(data_bytes)),
         "truncated binary data: expected " + tools::human_count(static_cast<double>(points) * least) + " bytes for " +
             std::to_string(points) + " points, got " + tools::human_count(data_bytes));
  const double possible = std::min(static_cast<double>(points), std::floor(data_bytes / least));
  check_points(path, possible, max_bytes);
  std::vector<P3> out;
  out.reserve(static_cast<std::size_t>(possible));
  if (data == "ascii") {
    std::vector<std::size_t> col(fields.size());
    for (std::size_t i = 0, c = 0; i < fields.size(); c += static_cast<std::size_t>(counts[i]), ++i) col[i] = c;
    while (out.size() < points && std::getline(f, line)) {
      ++line_no;
      if (line.empty() || line == "\r") continue;
      std::istringstream ls(line);
      std::vector<double> v;
      for (std::string t; ls >> t;) {
        char* end = nullptr;
        const double d = std::strtod(t.c_str(), &end);
        if (end == t.c_str() || *end) fail(path, "line " + std::to_string(line_no), "expected a number, got '" + t + "'");
        v.push_back(d);
      }
      if (v.size() != columns)
        fail(path, "line " + std::to_string(line_no),
             "expected " + std::to_string(columns) + " values, got " + std::to_string(v.size()));
      // A field declared F4 holds a float32, as PCL reads it: 0.3 is 0.300000012.
      auto value = [&](int field) {
        const double d = v[col[static_cast<std::size_t>(field)]];
        return sizes[static_cast<std::size_t>(field)] == 4 ? static_cast<double>(static_cast<float>(d)) : d;
      };
      const P3 p{value(ix), value(iy), value(iz)};
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
        fail(path, "line " + std::to_string(line_no), "point is not finite (NaN or infinity)");
      out.push_back(p);
    }
    if (out.size() < points)
      fail(path, "line " + std::to_string(line_no),
           "truncated: header says " + std::to_string(points) + " points, file has " + std::to_string(out.size()));
    while (std::getline(f, line)) {
      ++line_no;
      if (line.find_first_not_of(" \t\r") != std::string::npos)
        fail(path, "line " + std::to_string(line_no), "a data row beyond the header's " + std::to_string(points) + " points");
    }
  } else if (data == "binary") {
    std::vector<std::size_t> off(fields.size());
    for (std::size_t i = 0, o = 0; i < fields.size(); o += static_cast<std::size_t>(sizes[i]) * static_cast<std::size_t>(counts[i]), ++i)
      off[i] = o;
    if (data_bytes >= static_cast<double>(points + 1) * least)
      fail(path, "byte " + std::to_string(start + points * stride),
           "data beyond the header's " + std::to_string(points) + " points (" + tools::human_count(data_bytes) + " bytes, expected " +
               std::to_string(points * stride) + ")");
    std::vector<char> buf(points * stride);
    f.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    if (static_cast<std::size_t>(f.gcount()) != buf.size())
      fail(path, "byte " + std::to_string(start + static_cast<std::size_t>(f.gcount())),
           "truncated binary data: expected " + std::to_string(buf.size()) + " bytes for " + std::to_string(points) +
               " points, got " + std::to_string(f.gcount()));
    auto read = [&](std::size_t p, int field) {
      const char* at = buf.data() + p * stride + off[static_cast<std::size_t>(field)];
      if (sizes[static_cast<std::size_t>(field)] == 4) {
        float v;
        std::memcpy(&v, at, 4);
        return static_cast<double>(v);
      }
      double v;
      std::memcpy(&v, at, 8);
      return v;
    };
    for (std::size_t p = 0; p < points; ++p) {
      const P3 q{read(p, ix), read(p, iy), read(p, iz)};
      if (!std::isfinite(q[0]) || !std::isfinite(q[1]) || !std::isfinite(q[2]))
        fail(path, "byte " + std::to_string(start + p * stride), "point " + std::to_string(p) + " is not finite (NaN or infinity)");
      out.push_back(q);
    }
  } else {
    fail(path, "line " + std::to_string(line_no), "DATA '" + data + "' not supported (ascii or binary)");
  }
  return out;
}

// Occupied cubes of an octree: centre and edge length.
std::vector<std::pair<P3, double>> read_octree(const std::string& path) {
  std::unique_ptr<octomap::OcTree> tree;
  tools::check_input_file(path, "world file");
  if (extension(path) == "bt") {
    std::ifstream f = tools::open_input(path, "world file");
    std::string first;
    std::getline(f, first);
    if (first.rfind("# Octomap OcTree binary file", 0) != 0) fail(path, "line 1", "not an OctoMap binary (.bt) file");
    f.seekg(0);
    tree = std::make_unique<octomap::OcTree>(0.1);
    if (!tree->readBinary(f)) fail(path, "", "OctoMap could not read the tree (truncated or corrupt)");
  } else {
    std::unique_ptr<octomap::AbstractOcTree> t(octomap::AbstractOcTree::read(path));
    auto* ot = dynamic_cast<octomap::OcTree*>(t.get());
    if (!ot) fail(path, "", "not an OctoMap OcTree (.ot) file, or truncated");
    t.release();
    tree.reset(ot);
  }
  std::vector<std::pair<P3, double>> out;
  for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it)
    if (tree->isNodeOccupied(*it)) out.push_back({{it.getX(), it.getY(), it.getZ()}, it.getSize()});
  if (out.empty()) fail(path, "", "the octree has no occupied voxels (empty)");
  return out;
}

}  // namespace

WorldGrid load_world(const std::string& path, const LoadOptions& o) {
  const std::string ext = extension(path);
  std::vector<std::pair<P3, double>> cubes;  // edge 0: a point
  MeshData mesh;
  if (ext == "pcd") {
    for (const auto& p : read_pcd(path, o.max_bytes)) cubes.push_back({p, 0.0});
  } else if (ext == "bt" || ext == "ot") {
    cubes = read_octree(path);
  } else if (ext == "stl" || ext == "obj" || ext == "ply") {
    mesh = ext == "stl" ? read_stl(path) : ext == "obj" ? read_obj(path) : read_ply(path);
    for (const auto& p : mesh.points) cubes.push_back({p, 0.0});
  } else {
    tools::check_input_file(path, "world file");
    fail(path, "", "unknown world file type '." + ext + "' (expected .bt, .ot, .pcd, .ply, .stl or .obj)");
  }
  const double s = o.voxel_size_um / 1e6;
  const WorldTransform& tf = o.transform;
  // Everything in the world frame first: the box and the unit hint come
  // from the transformed geometry.
  for (auto& cube : cubes) cube = {tf.apply(cube.first), tf.scale_length(cube.second)};
  for (auto& t : mesh.triangles)
    for (auto& v : t) v = tf.apply(v);
  std::array<double, 3> lo_m{INFINITY, INFINITY, INFINITY}, hi_m{-INFINITY, -INFINITY, -INFINITY};
  auto extend = [&](const P3& p, double h) {
    for (int a = 0; a < 3; ++a) lo_m[a] = std::min(lo_m[a], p[a] - h), hi_m[a] = std::max(hi_m[a], p[a] + h);
  };
  for (const auto& [p, edge] : cubes) extend(p, edge / 2);
  for (const auto& t : mesh.triangles)
    for (const auto& v : t) extend(v, 0);
  const std::array<double, 3> sides{hi_m[0] - lo_m[0], hi_m[1] - lo_m[1], hi_m[2] - lo_m[2]};
  const std::optional<std::string> hint = cubes.empty() && mesh.triangles.empty() ? std::nullopt : unit_hint(sides);
  if (hint && o.warn) o.warn(path + ": " + *hint);
  // The box in voxels, checked before anything is allocated by it: a wrong
  // unit or a stray far point would otherwise ask for terabytes.
  auto check_box = [&](double nx, double ny, double nz) {
    try {
      check_world_box(nx, ny, nz, s, o.max_bytes, path);
    } catch (const tools::LimitError& e) {
      throw tools::LimitError(std::string(e.what()) + (hint ? " (" + *hint + ")" : ""));
    }
  };
  if (!cubes.empty() || !mesh.triangles.empty())
    check_box(std::floor(hi_m[0] / s) - std::floor(lo_m[0] / s) + 3, std::floor(hi_m[1] / s) - std::floor(lo_m[1] / s) + 3,
              std::floor(hi_m[2] / s) - std::floor(lo_m[2] / s) + 3);
  // Checked: a coordinate beyond the key range (or not finite) is an error
  // here, before any conversion to int could overflow.
  const VoxelGrid grid(o.voxel_size_um);
  auto key_of = [&](const P3& p) {
    const auto k = grid.key(p[0], p[1], p[2]);
    if (!k) {
      char b[160];
      std::snprintf(b, sizeof b, "a point at (%g, %g, %g) m lies outside excov's key range (|coordinate| < 2^20 voxels)", p[0], p[1], p[2]);
      fail(path, "", b);
    }
    return *k;
  };
  // Large octree leaves expand to (edge / s)^3 voxels each: bound the total
  // first (a corrupt resolution in a .bt header would otherwise ask for
  // terabytes).
  {
    double expanded = 0;
    for (const auto& cube : cubes)
      if (cube.second > s) expanded += std::pow(std::ceil(cube.second / s), 3);
    if (!(expanded * sizeof(VoxelKey) <= o.max_bytes))
      fail_limit(path, "its octree leaves expand to " + tools::human_count(expanded) + " voxels at this resolution (about " +
                           tools::human_bytes(expanded * sizeof(VoxelKey)) + "), over the limit of " +
                           tools::human_bytes(o.max_bytes) + ": --max-memory GIB raises it");
  }
  // Keys of the voxels each point (or cube) occupies.
  std::vector<VoxelKey> keys;
  for (const auto& [p, edge] : cubes) {
    if (edge <= s) {
      keys.push_back(key_of(p));
      continue;
    }
    // A large leaf: every voxel whose centre lies inside it (a rotation that
    // is not a quarter turn is ignored for the cube's extent).
    const double h = edge / 2;
    for (double z = p[2] - h + s / 2; z < p[2] + h; z += s)
      for (double y = p[1] - h + s / 2; y < p[1] + h; y += s)
        for (double x = p[0] - h + s / 2; x < p[0] + h; x += s) keys.push_back(key_of({x, y, z}));
  }
  // Triangles: every voxel whose closed cube meets one (exact predicates).
  for (const auto& t : mesh.triangles)
    for (const auto& v : t) (void)key_of(v);  // the voxeliser converts vertex coordinates to keys
  const auto tri_keys = voxelize_triangles(mesh.triangles, s);
  keys.insert(keys.end(), tri_keys.begin(), tri_keys.end());
  if (keys.empty()) fail(path, "", "nothing to voxelise (empty)");
  VoxelKey lo{INT32_MAX, INT32_MAX, INT32_MAX}, hi{INT32_MIN, INT32_MIN, INT32_MIN};
  for (const auto& k : keys) {
    if (!kKeyRange.contains(k)) fail(path, "", "a point lies outside excov's key range (coordinates too large)");
    lo = {std::min(lo.x, k.x), std::min(lo.y, k.y), std::min(lo.z, k.z)};
    hi = {std::max(hi.x, k.x), std::max(hi.y, k.y), std::max(hi.z, k.z)};
  }
  // One voxel of margin and the asked-for free space (none below a floor),
  // plus the optional floor and ceiling slabs.
  if (!(o.margin_m >= 0 && o.margin_m <= 1000)) fail(path, "", "the margin must be 0 to 1000 m");
  const std::int32_t m = static_cast<std::int32_t>(std::ceil(o.margin_m / s - 1e-9));
  const std::int32_t floor_z = lo.z - 1, ceiling_z = hi.z + 1 + m;
  const VoxelKey gmin{lo.x - 1 - m, lo.y - 1 - m, o.add_floor ? floor_z - 1 : lo.z - 1 - m};
  const VoxelKey gmax{hi.x + 1 + m, hi.y + 1 + m, o.add_ceiling ? ceiling_z + 1 : hi.z + 1 + m};
  check_box(double(gmax.x - gmin.x + 1), double(gmax.y - gmin.y + 1), double(gmax.z - gmin.z + 1));
  WorldGrid w(o.voxel_size_um, gmin, gmax.x - gmin.x + 1, gmax.y - gmin.y + 1, gmax.z - gmin.z + 1, o.max_bytes);
  w.name = path.substr(path.find_last_of('/') + 1);
  for (const auto& k : keys) w.set_occupied(k);
  if (o.add_floor) w.fill({gmin.x, gmin.y, floor_z}, {gmax.x, gmax.y, floor_z});
  if (o.add_ceiling) w.fill({gmin.x, gmin.y, ceiling_z}, {gmax.x, gmax.y, ceiling_z});
  // Start: as asked, or the free voxel nearest to the box centre at 1 m above its floor.
  if (o.start) {
    w.set_start(*o.start);
    return w;
  }
  const VoxelKey want = {(lo.x + hi.x) / 2, (lo.y + hi.y) / 2, std::min(hi.z, lo.z + static_cast<std::int32_t>(std::lround(1.0 / s)))};
  long best = std::numeric_limits<long>::max();
  for (std::int32_t z = gmin.z; z <= gmax.z; ++z)
    for (std::int32_t y = gmin.y; y <= gmax.y; ++y)
      for (std::int32_t x = gmin.x; x <= gmax.x; ++x) {
        const long d = long(x - want.x) * (x - want.x) + long(y - want.y) * (y - want.y) + 4L * (z - want.z) * (z - want.z);
        if (d < best && !w.occupied({x, y, z})) {
          best = d;
          w.start = {x, y, z};
        }
      }
  if (best == std::numeric_limits<long>::max()) fail(path, "", "no free voxel inside the world for a start");
  return w;
}

}  // namespace excov::sim
