#include "run_files.hpp"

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
    "known_free_percent,plan_total_ms,run_s,stop_reason";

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
    << "," << r.replans << "," << r.path_m << "," << r.known_free_percent << "," << plan << "," << r.run_s << ","
    << quoted(r.stop_reason) << "\n";
  return o.str();
}

RunSummary parse_run_csv(const std::string& text, const std::string& file) {
  std::istringstream in(text);
  std::string header, row;
  std::getline(in, header);
  if (header != kHeader) throw std::runtime_error(file + ": not a run.csv (its header is not the one excov-sim writes)");
  if (!std::getline(in, row)) throw std::runtime_error(file + ": no row after the header");
  const auto names = split_csv(header), f = split_csv(row);
  if (f.size() != names.size())
    throw std::runtime_error(file + ": the row has " + std::to_string(f.size()) + " fields, expected " + std::to_string(names.size()));
  auto num = [&](std::size_t i) {
    try {
      std::size_t used = 0;
      const double v = std::stod(f[i], &used);
      if (used != f[i].size()) throw std::invalid_argument("trailing characters");
      return v;
    } catch (const std::exception&) {
      throw std::runtime_error(file + ": field " + names[i] + " is \"" + f[i] + "\", expected a number");
    }
  };
  auto count = [&](std::size_t i) {
    const double v = num(i);
    if (v < 0 || v != static_cast<double>(static_cast<std::size_t>(v)))
      throw std::runtime_error(file + ": field " + names[i] + " is \"" + f[i] + "\", expected a count");
    return static_cast<std::size_t>(v);
  };
  RunSummary s;
  s.world = f[0];
  s.pilot = f[1];
  s.seed = static_cast<std::uint32_t>(count(2));
  s.states = count(3);
  s.exposed_faces = count(4);
  s.observed_faces = count(5);
  s.observable_faces = count(6);
  s.observed_in_bound = count(7);
  s.collisions = count(8);
  s.replans = count(9);
  s.path_m = num(10);
  s.known_free_percent = num(11);
  s.plan_total_ms = num(12);
  s.run_s = num(13);
  s.stop_reason = f[14];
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
  std::istringstream in(read_text_file(path));
  std::string line;
  std::getline(in, line);
  if (line.rfind("step,x,y,z,", 0) != 0) throw std::runtime_error(path + ": not a steps.csv (unexpected header)");
  std::vector<VoxelKey> keys;
  while (std::getline(in, line)) {
    const auto f = split_csv(line);
    if (f.size() < 4) throw std::runtime_error(path + ": line " + std::to_string(keys.size() + 2) + " has fewer than 4 fields");
    try {
      keys.push_back({std::stoi(f[1]), std::stoi(f[2]), std::stoi(f[3])});
    } catch (const std::exception&) {
      throw std::runtime_error(path + ": line " + std::to_string(keys.size() + 2) + ": x, y, z are not integers");
    }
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
