#include "mesh_files.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "tool_errors.hpp"
#include "world_loader.hpp"

namespace excov::sim {

namespace {
[[noreturn]] void fail(const std::string& path, const std::string& where, const std::string& what) {
  throw WorldError(path + (where.empty() ? "" : ":" + where) + ": " + what);
}
std::string slurp(const std::string& path) {
  std::ifstream f = tools::open_input(path, "world file");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
bool finite(const Vec3& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }
double number(const std::string& path, int line, const std::string& t) {
  char* end = nullptr;
  const double d = std::strtod(t.c_str(), &end);
  if (t.empty() || *end) fail(path, "line " + std::to_string(line), "expected a number, got '" + t + "'");
  return d;
}
}  // namespace

MeshData read_stl(const std::string& path) {
  const std::string data = slurp(path);
  MeshData m;
  // Binary: 80-byte header, uint32 count, 50 bytes per triangle, and the size says so.
  if (data.size() >= 84) {
    std::uint32_t n;
    std::memcpy(&n, data.data() + 80, 4);
    if (data.size() == 84 + std::uint64_t{n} * 50) {
      for (std::uint32_t i = 0; i < n; ++i) {
        Triangle t;
        for (int v = 0; v < 3; ++v)
          for (int a = 0; a < 3; ++a) {
            float f;
            std::memcpy(&f, data.data() + 84 + i * 50 + 12 + v * 12 + a * 4, 4);
            t[v][a] = f;
          }
        if (!finite(t[0]) || !finite(t[1]) || !finite(t[2]))
          fail(path, "byte " + std::to_string(84 + i * 50), "triangle " + std::to_string(i) + " is not finite");
        m.triangles.push_back(t);
      }
      if (m.triangles.empty()) fail(path, "", "STL has no triangles (empty)");
      return m;
    }
    if (data.compare(0, 5, "solid") != 0)
      fail(path, "byte 80", "binary STL says " + std::to_string(n) + " triangles (" + std::to_string(84 + std::uint64_t{n} * 50) +
                                 " bytes) but the file has " + std::to_string(data.size()) + " bytes (truncated?)");
  }
  if (data.compare(0, 5, "solid") != 0) fail(path, "line 1", "not an STL file (no 'solid' and not a binary STL)");
  std::istringstream in(data);
  std::string line;
  int ln = 0, nv = 0;
  Triangle t{};
  while (std::getline(in, line)) {
    ++ln;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key != "vertex") continue;
    std::string a, b, c;
    ls >> a >> b >> c;
    t[nv] = {number(path, ln, a), number(path, ln, b), number(path, ln, c)};
    if (!finite(t[nv])) fail(path, "line " + std::to_string(ln), "vertex is not finite (NaN or infinity)");
    if (++nv == 3) {
      m.triangles.push_back(t);
      nv = 0;
    }
  }
  if (nv != 0) fail(path, "line " + std::to_string(ln), "truncated: a facet ends after " + std::to_string(nv) + " vertices");
  if (m.triangles.empty()) fail(path, "", "STL has no triangles (empty)");
  return m;
}

MeshData read_obj(const std::string& path) {
  std::istringstream in(slurp(path));
  std::vector<Vec3> v;
  MeshData m;
  std::string line;
  int ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "v") {
      std::string a, b, c;
      ls >> a >> b >> c;
      v.push_back({number(path, ln, a), number(path, ln, b), number(path, ln, c)});
      if (!finite(v.back())) fail(path, "line " + std::to_string(ln), "vertex is not finite (NaN or infinity)");
    } else if (key == "f") {
      std::vector<std::size_t> idx;
      for (std::string t; ls >> t;) {
        const std::string first = t.substr(0, t.find('/'));
        long k = 0;
        try {
          k = std::stol(first);
        } catch (const std::exception&) {
          fail(path, "line " + std::to_string(ln), "bad face index '" + t + "'");
        }
        const long i = k > 0 ? k - 1 : static_cast<long>(v.size()) + k;  // negative: relative to the end
        if (k == 0 || i < 0 || i >= static_cast<long>(v.size()))
          fail(path, "line " + std::to_string(ln), "face index " + std::to_string(k) + " outside the " + std::to_string(v.size()) + " vertices so far");
        idx.push_back(static_cast<std::size_t>(i));
      }
      if (idx.size() < 3) fail(path, "line " + std::to_string(ln), "a face needs at least 3 vertices");
      for (std::size_t j = 1; j + 1 < idx.size(); ++j) m.triangles.push_back({v[idx[0]], v[idx[j]], v[idx[j + 1]]});
    }
  }
  if (m.triangles.empty()) fail(path, "", "OBJ has no faces (empty)");
  return m;
}

MeshData read_ply(const std::string& path) {
  const std::string data = slurp(path);
  std::istringstream in(data);
  std::string line;
  int ln = 0;
  std::getline(in, line);
  ++ln;
  if (line.rfind("ply", 0) != 0) fail(path, "line 1", "not a PLY file (no 'ply' magic)");
  std::string format;
  struct Prop {
    std::string name, type, count_type;  // count_type non-empty: a list
  };
  struct Element {
    std::string name;
    std::size_t count;
    std::vector<Prop> props;
  };
  std::vector<Element> elems;
  for (;;) {
    if (!std::getline(in, line)) fail(path, "line " + std::to_string(ln), "truncated header (no end_header)");
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "format") ls >> format;
    else if (key == "element") {
      Element e;
      ls >> e.name >> e.count;
      if (!ls) fail(path, "line " + std::to_string(ln), "bad element line");
      elems.push_back(e);
    } else if (key == "property") {
      if (elems.empty()) fail(path, "line " + std::to_string(ln), "property before any element");
      Prop p;
      std::string t;
      ls >> t;
      if (t == "list") ls >> p.count_type >> p.type >> p.name;
      else {
        p.type = t;
        ls >> p.name;
      }
      elems.back().props.push_back(p);
    } else if (key == "end_header") break;
    else if (key != "comment" && key != "obj_info" && !key.empty())
      fail(path, "line " + std::to_string(ln), "unknown header line '" + line + "'");
  }
  if (format != "ascii" && format != "binary_little_endian")
    fail(path, "", "PLY format '" + format + "' not supported (ascii or binary_little_endian)");
  auto type_size = [&](const std::string& t) -> std::size_t {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
    if (t == "double" || t == "float64") return 8;
    fail(path, "", "unknown PLY property type '" + t + "'");
  };
  const bool binary = format == "binary_little_endian";
  std::size_t pos = binary ? static_cast<std::size_t>(in.tellg()) : 0;
  auto read_bin = [&](const std::string& t) -> double {
    const std::size_t n = type_size(t);
    if (pos + n > data.size()) fail(path, "byte " + std::to_string(pos), "truncated binary data");
    const char* p = data.data() + pos;
    pos += n;
    if (t == "float" || t == "float32") { float f; std::memcpy(&f, p, 4); return f; }
    if (t == "double" || t == "float64") { double d; std::memcpy(&d, p, 8); return d; }
    if (n == 1) return t[0] == 'u' ? static_cast<double>(static_cast<unsigned char>(*p)) : static_cast<double>(static_cast<signed char>(*p));
    if (n == 2) { std::uint16_t u; std::memcpy(&u, p, 2); return t[0] == 'u' ? u : static_cast<std::int16_t>(u); }
    std::uint32_t u; std::memcpy(&u, p, 4); return t[0] == 'u' ? static_cast<double>(u) : static_cast<std::int32_t>(u);
  };
  std::vector<Vec3> verts;
  MeshData m;
  for (const auto& e : elems) {
    int ix = -1, iy = -1, iz = -1;
    for (std::size_t i = 0; i < e.props.size(); ++i) {
      if (e.props[i].name == "x") ix = static_cast<int>(i);
      if (e.props[i].name == "y") iy = static_cast<int>(i);
      if (e.props[i].name == "z") iz = static_cast<int>(i);
    }
    for (std::size_t r = 0; r < e.count; ++r) {
      std::vector<std::string> tokens;
      std::size_t tk = 0;
      const std::size_t row_at = binary ? pos : static_cast<std::size_t>(ln + 1);
      if (!binary) {
        if (!std::getline(in, line)) fail(path, "line " + std::to_string(ln), "truncated: element " + e.name + " has fewer than " + std::to_string(e.count) + " rows");
        ++ln;
        std::istringstream ls(line);
        for (std::string t; ls >> t;) tokens.push_back(t);
      }
      auto next = [&](const std::string& type) -> double {
        if (binary) return read_bin(type);
        if (tk >= tokens.size()) fail(path, "line " + std::to_string(ln), "too few values in this row");
        return number(path, ln, tokens[tk++]);
      };
      Vec3 p{};
      std::vector<std::size_t> face;
      for (std::size_t i = 0; i < e.props.size(); ++i) {
        const auto& pr = e.props[i];
        if (!pr.count_type.empty()) {
          // Checked before any conversion: a count or an index read as a
          // double may be anything (negative, fractional, 1e20, NaN).
          const double cnt = next(pr.count_type);
          const std::string at = binary ? "byte " + std::to_string(row_at) : "line " + std::to_string(ln);
          if (!(cnt >= 0 && cnt <= 1 << 16 && cnt == std::floor(cnt)))
            fail(path, at, "list length " + std::to_string(cnt) + ": expected a whole number in [0, 65536]");
          for (int k = 0; k < static_cast<int>(cnt); ++k) {
            const double ix_d = next(pr.type);
            if (!(ix_d >= 0 && ix_d < 9e15 && ix_d == std::floor(ix_d)))
              fail(path, at, "face vertex index " + std::to_string(ix_d) + ": expected a whole number >= 0");
            face.push_back(static_cast<std::size_t>(ix_d));
          }
          continue;
        }
        const double val = next(pr.type);
        if (static_cast<int>(i) == ix) p[0] = val;
        if (static_cast<int>(i) == iy) p[1] = val;
        if (static_cast<int>(i) == iz) p[2] = val;
      }
      const std::string where = binary ? "byte " + std::to_string(row_at) : "line " + std::to_string(ln);
      if (e.name == "vertex") {
        if (ix < 0 || iy < 0 || iz < 0) fail(path, "", "PLY vertex element has no x, y and z");
        if (!finite(p)) fail(path, where, "vertex " + std::to_string(r) + " is not finite (NaN or infinity)");
        verts.push_back(p);
      } else if (e.name == "face" && !face.empty()) {
        for (std::size_t f : face)
          if (f >= verts.size()) fail(path, where, "face vertex index " + std::to_string(f) + " outside the " + std::to_string(verts.size()) + " vertices");
        for (std::size_t j = 1; j + 1 < face.size(); ++j) m.triangles.push_back({verts[face[0]], verts[face[j]], verts[face[j + 1]]});
      }
    }
  }
  if (m.triangles.empty()) m.points = verts;
  if (m.triangles.empty() && m.points.empty()) fail(path, "", "PLY has no vertices (empty)");
  return m;
}

}  // namespace excov::sim
