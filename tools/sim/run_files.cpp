#include "run_files.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "report_file.hpp"

namespace excov::sim {

namespace {
constexpr char kMagic[9] = "EXCOVOF1";
constexpr const char* kHeader =
    "world,pilot,seed,states,exposed_faces,observed_faces,observable_faces,observed_in_bound,collisions,replans,path_m,"
    "flight_s,known_free_percent,plan_total_ms,run_s,stop_reason";

std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// One CSV line: fields separated by commas, a field in double quotes may
// hold commas and doubled quotes.
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out(1);
  bool in_quotes = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (in_quotes) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') out.back() += '"', ++i;
      else if (c == '"') in_quotes = false;
      else out.back() += c;
    } else if (c == '"') {
      in_quotes = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}
}  // namespace

std::string to_run_csv(const RunReport& r) {
  double plan = 0;
  for (const auto& t : r.timings) plan += t.total_ms;
  std::ostringstream o;
  o.precision(10);
  o << kHeader << "\n"
    << quoted(r.world) << "," << quoted(r.pilot) << "," << r.seed << "," << r.steps.size() << "," << r.exposed_faces << ","
    << r.observed_faces << "," << r.observable_faces << "," << r.observed_faces - r.observed_outside_bound << "," << r.collisions
    << "," << r.replans << "," << r.path_m << "," << r.flight_s << "," << r.known_free_percent << "," << plan << "," << r.run_s << ","
    << quoted(r.stop_reason) << "\n";
  return o.str();
}

CsvTable CsvTable::parse(const std::string& text, const std::string& file) {
  CsvTable t;
  t.file_ = file;
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || line.empty()) throw std::runtime_error(file + ": empty, expected a CSV header");
  t.header_ = split_csv(line);
  for (std::size_t n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    auto f = split_csv(line);
    if (f.size() != t.header_.size())
      throw std::runtime_error(file + ": line " + std::to_string(n) + " has " + std::to_string(f.size()) + " fields, the header " +
                               std::to_string(t.header_.size()));
    t.rows_.push_back(std::move(f));
  }
  return t;
}

CsvTable CsvTable::read(const std::string& path) { return parse(read_text_file(path), path); }

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return i;
  throw std::runtime_error(file_ + ": no column " + name + " (written by an older excov-sim?)");
}

double CsvTable::number(std::size_t row, std::size_t col) const {
  const std::string& f = rows_[row][col];
  try {
    std::size_t used = 0;
    const double v = std::stod(f, &used);
    if (used != f.size() || !std::isfinite(v)) throw std::invalid_argument("not a finite number");
    return v;
  } catch (const std::exception&) {
    throw std::runtime_error(file_ + ": line " + std::to_string(row + 2) + ", column " + header_[col] + ": \"" + f +
                             "\", expected a number");
  }
}

std::size_t CsvTable::count(std::size_t row, std::size_t col) const {
  const double v = number(row, col);
  if (v < 0 || v != static_cast<double>(static_cast<std::size_t>(v)))
    throw std::runtime_error(file_ + ": line " + std::to_string(row + 2) + ", column " + header_[col] + ": \"" + rows_[row][col] +
                             "\", expected a count");
  return static_cast<std::size_t>(v);
}

std::vector<double> CsvTable::numbers(const std::string& name) const {
  const std::size_t c = column(name);
  std::vector<double> out;
  for (std::size_t r = 0; r < rows_.size(); ++r)
    if (!rows_[r][c].empty()) out.push_back(number(r, c));
  return out;
}

std::vector<std::pair<double, double>> CsvTable::pairs(const std::string& x, const std::string& y) const {
  const std::size_t cx = column(x), cy = column(y);
  std::vector<std::pair<double, double>> out;
  for (std::size_t r = 0; r < rows_.size(); ++r)
    if (!rows_[r][cx].empty() && !rows_[r][cy].empty()) out.emplace_back(number(r, cx), number(r, cy));
  return out;
}

RunSummary parse_run_csv(const std::string& text, const std::string& file) {
  const CsvTable t = CsvTable::parse(text, file);
  if (t.rows() != 1) throw std::runtime_error(file + ": " + std::to_string(t.rows()) + " rows after the header, expected 1");
  auto text_of = [&](const char* name) { return t.cell(0, t.column(name)); };
  auto num = [&](const char* name) { return t.number(0, t.column(name)); };
  auto count = [&](const char* name) { return t.count(0, t.column(name)); };
  RunSummary s;
  s.world = text_of("world");
  s.pilot = text_of("pilot");
  s.seed = static_cast<std::uint32_t>(count("seed"));
  s.states = count("states");
  s.exposed_faces = count("exposed_faces");
  s.observed_faces = count("observed_faces");
  s.observable_faces = count("observable_faces");
  s.observed_in_bound = count("observed_in_bound");
  s.collisions = count("collisions");
  s.replans = count("replans");
  s.path_m = num("path_m");
  s.flight_s = num("flight_s");
  s.known_free_percent = num("known_free_percent");
  s.plan_total_ms = num("plan_total_ms");
  s.run_s = num("run_s");
  s.stop_reason = text_of("stop_reason");
  return s;
}

void write_observed_faces(const RunReport& r, const std::string& path) {
  std::string bytes(kMagic, 8);
  auto put = [&](std::uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes += static_cast<char>((v >> (8 * i)) & 0xff);
  };
  put(r.observed_face_keys.size());
  for (auto k : r.observed_face_keys) put(k);
  tools::write_file(path, bytes);
}

std::vector<std::uint64_t> read_observed_faces(const std::string& path) {
  const std::string b = read_text_file(path);
  auto get = [&](std::size_t at) {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(b[at + i])) << (8 * i);
    return v;
  };
  if (b.size() < 16 || std::memcmp(b.data(), kMagic, 8) != 0)
    throw std::runtime_error(path + ": not an observed-faces file (magic EXCOVOF1 expected)");
  const std::uint64_t n = get(8);
  if (n != (b.size() - 16) / 8 || (b.size() - 16) % 8 != 0)
    throw std::runtime_error(path + ": count field says " + std::to_string(n) + " faces, the file holds " +
                             std::to_string((b.size() - 16) / 8));
  std::vector<std::uint64_t> keys(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    keys[i] = get(16 + 8 * i);
    if (i && keys[i] <= keys[i - 1]) throw std::runtime_error(path + ": face keys are not strictly ascending at entry " + std::to_string(i));
  }
  return keys;
}

std::vector<VoxelKey> read_steps_positions(const std::string& path) {
  const CsvTable t = CsvTable::read(path);
  const std::size_t cx = t.column("x"), cy = t.column("y"), cz = t.column("z");
  std::vector<VoxelKey> keys;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const auto key = [&](std::size_t c) {
      const double v = t.number(r, c);
      if (v != std::floor(v) || std::fabs(v) > 1e9)
        throw std::runtime_error(path + ": line " + std::to_string(r + 2) + ": " + t.cell(r, c) + " is not a voxel key");
      return static_cast<std::int32_t>(v);
    };
    keys.push_back({key(cx), key(cy), key(cz)});
  }
  return keys;
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open for reading");
  std::ostringstream o;
  o << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path + ": read error");
  return o.str();
}

}  // namespace excov::sim
