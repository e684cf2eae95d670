// excov-dump: inspect and verify excov table files.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

#include "excov/config.hpp"
#include "cli_checks.hpp"
#include "excov/format/verify.hpp"
#include "footprint_image.hpp"
#include "json_string.hpp"
#include "provenance.hpp"
#include "tool_errors.hpp"

namespace fmt = excov::format;

namespace {

using excov::tools::kExitInvalid, excov::tools::kExitIo, excov::tools::kExitUsage;

// Reads the whole file into 8-byte aligned storage; only a regular file (a
// directory or a FIFO is refused, never read or waited on).
bool read_file(const std::string& path, std::vector<std::uint64_t>& words, std::size_t& size, std::string& err) {
  try {
    excov::tools::check_input_file(path, "table file");
  } catch (const excov::tools::IoError& e) {
    err = e.what();
    return false;
  }
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) {
    err = path + ": cannot open table file";
    return false;
  }
  size = static_cast<std::size_t>(f.tellg());
  words.assign((size + 7) / 8, 0);
  f.seekg(0);
  if (!f.read(reinterpret_cast<char*>(words.data()), static_cast<std::streamsize>(size))) {
    err = path + ": read failed";
    return false;
  }
  return true;
}

using excov::tools::json_str;

const char* kDirName[6] = {"-x", "+x", "-y", "+y", "-z", "+z"};

struct YawCounts {
  std::uint64_t voxels, occluders, coverage_voxels, occlusion, faces, good_faces, spans, pixels;
};
YawCounts counts(const fmt::TableView::Frustum& f) {
  YawCounts c{f.record->voxel_count, f.record->occluder_count, f.record->coverage_voxel_count, f.record->occlusion_count,
              f.record->face_count, 0, f.record->span_count, 0};
  for (const auto& fc : f.faces.records) {
    c.good_faces += (fc.flags & fmt::kFaceGood) != 0;
    c.pixels += fc.pixel_count;
  }
  return c;
}

void print_summary(const fmt::TableView& t, const std::string& path, std::size_t size, bool json) {
  const auto& h = t.header();
  const auto& m = t.metadata();
  std::string config_yaml, generator;
  try {
    const auto p = excov::gen::read_provenance(std::string(t.provenance()));
    config_yaml = excov::gen::config_to_yaml(p.config);
    generator = p.generator_version;
  } catch (const std::exception& e) {
    config_yaml = std::string("# ") + e.what() + "\n";
  }
  std::vector<YawCounts> fc;
  for (const auto& f : t.frustums()) fc.push_back(counts(f));
  if (json) {
    std::ostringstream o;
    o << "{\"file\":" << json_str(path) << ",\"size\":" << size << ",\"format\":\"" << h.major << "." << h.minor
      << "\",\"config_signature\":\"" << std::hex << h.config_signature << std::dec << "\",\"generator\":"
      << json_str(generator) << ",\"config_yaml\":" << json_str(config_yaml) << ",\"voxel_size_um\":" << m.voxel_size_um
      << ",\"lattice_spacing_voxels\":" << m.lattice_spacing_voxels << ",\"image\":[" << m.image_width << ","
      << m.image_height << "],\"sections\":[";
    for (std::size_t i = 0; i < t.sections().size(); ++i) {
      const auto& e = t.sections()[i];
      o << (i ? "," : "") << "{\"type\":" << json_str(fmt::section_name(e.type)) << ",\"index\":" << e.index
        << ",\"offset\":" << e.offset << ",\"size\":" << e.size << ",\"count\":" << e.count << "}";
    }
    o << "],\"yaws\":[";
    for (std::size_t k = 0; k < t.yaws().size(); ++k) {
      const auto& y = t.yaws()[k];
      const auto& c = fc[y.frustum];
      o << (k ? "," : "") << "{\"angle_deg\":" << y.angle_udeg / 1e6 << ",\"heading\":[" << y.heading_x << ","
        << y.heading_y << "],\"frustum\":" << y.frustum << ",\"quarter_turns\":" << int(y.quarter_turns)
        << ",\"voxels\":" << c.voxels << ",\"occluders\":" << c.occluders << ",\"coverage_voxels\":" << c.coverage_voxels << ",\"occlusion\":"
        << c.occlusion << ",\"faces\":" << c.faces << ",\"good_faces\":" << c.good_faces << ",\"spans\":"
        << c.spans << ",\"pixels\":" << c.pixels << ",\"primitives\":" << t.primitives_of_yaw(k).size() << "}";
    }
    o << "],\"primitives\":[";
    for (std::size_t i = 0; i < t.primitives().size(); ++i) {
      const auto& p = t.primitives()[i];
      o << (i ? "," : "") << "{\"id\":" << i << ",\"start_yaw\":" << p.start_yaw << ",\"end_yaw\":" << p.end_yaw
        << ",\"kind\":\"" << (p.kind == 0 ? "turn" : "straight") << "\",\"offset\":[" << p.dx << "," << p.dy << ","
        << p.dz << "],\"cost_ms\":" << p.cost_ms << ",\"length_um\":" << p.length_um << ",\"swath_voxels\":"
        << t.swath_of(i).size() << "}";
    }
    o << "]}\n";
    std::cout << o.str();
    return;
  }
  std::printf("file        %s (%zu bytes, %.2f MiB)\n", path.c_str(), size, size / 1048576.0);
  std::printf("format      %u.%u, config signature %016llx, generator %s\n", h.major, h.minor,
              static_cast<unsigned long long>(h.config_signature), generator.c_str());
  std::printf("grid        voxel %.3f m, lattice step %u voxels, image %ux%u, depth %.2f-%.2f m, coverage to %.2f m\n",
              m.voxel_size_um / 1e6, m.lattice_spacing_voxels, m.image_width, m.image_height, m.depth_near_um / 1e6,
              m.depth_far_um / 1e6, m.coverage_far_um / 1e6);
  std::printf("faces       good when angle < %.2f deg and >= %u pixels\n", m.theta_max_udeg / 1e6, m.min_face_pixels);
  std::printf("\nconfig (provenance):\n");
  std::istringstream cy(config_yaml);
  for (std::string line; std::getline(cy, line);) std::printf("  %s\n", line.c_str());
  std::printf("\nsections (%zu):\n  %-20s %5s %12s %12s %10s\n", t.sections().size(), "type", "index", "offset",
              "bytes", "count");
  for (const auto& e : t.sections())
    std::printf("  %-20s %5u %12llu %12llu %10llu\n", fmt::section_name(e.type), e.index,
                static_cast<unsigned long long>(e.offset), static_cast<unsigned long long>(e.size),
                static_cast<unsigned long long>(e.count));
  std::printf("\nyaws (%zu; %u stored frustums, the rest quarter turns of them; voxels = V_psi + occluders):\n",
              t.yaws().size(), m.frustum_count);
  std::printf("  %3s %9s %8s %4s %3s %7s %7s %7s %8s %7s %6s %8s %10s %5s\n", "yaw", "angle", "heading", "frus", "rot",
              "voxels", "occlud", "cov", "occlusion", "faces", "good", "spans", "pixels", "prims");
  for (std::size_t k = 0; k < t.yaws().size(); ++k) {
    const auto& y = t.yaws()[k];
    const auto& c = fc[y.frustum];
    char hd[16];
    std::snprintf(hd, sizeof hd, "(%d,%d)", y.heading_x, y.heading_y);
    std::printf("  %3zu %9.4f %8s %4u %3u %7llu %7llu %7llu %8llu %7llu %6llu %8llu %10llu %5zu\n", k, y.angle_udeg / 1e6, hd,
                y.frustum, y.quarter_turns, static_cast<unsigned long long>(c.voxels), static_cast<unsigned long long>(c.occluders),
                static_cast<unsigned long long>(c.coverage_voxels), static_cast<unsigned long long>(c.occlusion),
                static_cast<unsigned long long>(c.faces), static_cast<unsigned long long>(c.good_faces),
                static_cast<unsigned long long>(c.spans), static_cast<unsigned long long>(c.pixels),
                t.primitives_of_yaw(k).size());
  }
  std::printf("\nprimitives (%zu):\n  %4s %5s %5s %-8s %16s %8s %9s %6s\n", t.primitives().size(), "id", "from", "to",
              "kind", "offset (voxels)", "cost ms", "length m", "swath");
  for (std::size_t i = 0; i < t.primitives().size(); ++i) {
    const auto& p = t.primitives()[i];
    char off[32];
    std::snprintf(off, sizeof off, "(%d,%d,%d)", p.dx, p.dy, p.dz);
    std::printf("  %4zu %5u %5u %-8s %16s %8u %9.3f %6zu\n", i, p.start_yaw, p.end_yaw, p.kind == 0 ? "turn" : "straight",
                off, p.cost_ms, p.length_um / 1e6, t.swath_of(i).size());
  }
}

void print_voxel(const fmt::TableView& t, unsigned yaw, std::uint32_t v, bool json) {
  const auto& y = t.yaws()[yaw];
  const auto& f = t.frustums()[y.frustum];
  auto offset = [&](std::uint32_t i) {
    const auto& r = f.voxels.records[i];
    int dx = r.dx, dy = r.dy;
    fmt::rotate_quarter(dx, dy, y.quarter_turns);
    return std::array<int, 3>{dx, dy, r.dz};
  };
  const auto o = offset(v);
  const auto occ = f.occluded_by(v);
  const auto faces = f.faces_of(v);
  const std::uint32_t fb = f.face_begin(v);
  if (json) {
    std::ostringstream s;
    s << "{\"yaw\":" << yaw << ",\"voxel\":" << v << ",\"offset\":[" << o[0] << "," << o[1] << "," << o[2]
      << "],\"distance_um\":" << f.voxels.records[v].distance_um << ",\"occluder\":" << (f.is_occluder(v) ? "true" : "false")
      << ",\"occludes\":[";
    for (std::size_t i = 0; i < occ.size(); ++i) {
      const auto oo = offset(occ[i]);
      s << (i ? "," : "") << "{\"voxel\":" << occ[i] << ",\"offset\":[" << oo[0] << "," << oo[1] << "," << oo[2] << "]}";
    }
    s << "],\"faces\":[";
    for (std::size_t k = 0; k < faces.size(); ++k) {
      const auto dir = fmt::rotate_quarter(static_cast<fmt::FaceDir>(faces[k].dir), y.quarter_turns);
      s << (k ? "," : "") << "{\"dir\":\"" << kDirName[static_cast<int>(dir)] << "\",\"good\":"
        << ((faces[k].flags & fmt::kFaceGood) ? "true" : "false") << ",\"pixels\":" << faces[k].pixel_count << ",\"spans\":[";
      const auto spans = f.spans_of_face(fb + k);
      for (std::size_t j = 0; j < spans.size(); ++j)
        s << (j ? "," : "") << "[" << spans[j].row << "," << spans[j].x_begin << "," << spans[j].x_end << "]";
      s << "]}";
    }
    s << "]}\n";
    std::cout << s.str();
    return;
  }
  std::printf("yaw %u voxel %u: offset (%d, %d, %d), distance %.6f m, %s\n", yaw, v, o[0], o[1], o[2],
              f.voxels.records[v].distance_um / 1e6,
              f.is_occluder(v) ? "occluder (outside V_psi: hides what is behind it, never counted by I(s))" : "in V_psi");
  std::printf("occludes %zu voxels when occupied, O(v):", occ.size());
  for (std::size_t i = 0; i < occ.size(); ++i) {
    const auto oo = offset(occ[i]);
    std::printf("%s %u(%d,%d,%d)", i % 6 ? "" : "\n ", occ[i], oo[0], oo[1], oo[2]);
  }
  std::printf("\n%zu candidate faces with pixels:\n", faces.size());
  for (std::size_t k = 0; k < faces.size(); ++k) {
    const auto dir = fmt::rotate_quarter(static_cast<fmt::FaceDir>(faces[k].dir), y.quarter_turns);
    std::printf("  face %s: %s, %u pixels, spans (row: x_begin-x_end):", kDirName[static_cast<int>(dir)],
                (faces[k].flags & fmt::kFaceGood) ? "good" : "bad", faces[k].pixel_count);
    const auto spans = f.spans_of_face(fb + k);
    for (std::size_t j = 0; j < spans.size(); ++j)
      std::printf("%s %u: %u-%u", j % 8 ? "" : "\n   ", spans[j].row, spans[j].x_begin, spans[j].x_end);
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"excov-dump: inspect and verify excov table files (see docs/format.md)"};
  std::string path, png;
  bool verify_only = false, json = false, quiet = false;
  int yaw = -1;
  long long voxel = -1;
  app.add_option("file", path, "table file")->required();
  app.add_flag("--verify", verify_only, "verify everything (structure and checksums); exit 0 only if sound");
  auto* yaw_opt = app.add_option("--yaw", yaw, "yaw bin for --voxel and --png")->check(CLI::NonNegativeNumber);
  auto* voxel_opt = app.add_option("--voxel", voxel, "print this frustum voxel's offset, distance, whether it is an occluder, occlusion list and face spans")
                        ->check(CLI::NonNegativeNumber)
                        ->needs(yaw_opt);
  auto* png_opt = app.add_option("--png", png, "write the face footprints (first visible layer) of --yaw over a floor + wall scene as a PNG")
                      ->check(excov::tools::extension(".png"))
                      ->needs(yaw_opt);
  excov::dump::Scene scene;
  app.add_option("--floor", scene.floor_drop_m, "--png scene: floor this far below the MAV, metres")
      ->capture_default_str()
      ->check(excov::tools::finite_number())
      ->needs(png_opt);
  app.add_option("--wall", scene.wall_m, "--png scene: wall this far ahead, metres")
      ->capture_default_str()
      ->check(excov::tools::finite_number())
      ->needs(png_opt);
  app.add_flag("--all-occupied", scene.all_occupied, "--png: every frustum voxel occupied instead of floor + wall")->needs(png_opt);
  auto* verify_opt = app.get_option("--verify");
  verify_opt->excludes(voxel_opt)->excludes(png_opt);
  app.add_flag("--json", json, "machine-readable output");
  app.add_flag("-q,--quiet", quiet, "print nothing on stdout (errors still go to stderr): with --verify, just the exit code");
  app.set_version_flag("--version", "excov-dump " EXCOV_VERSION " (table format " + std::to_string(fmt::kFormatMajor) + "." +
                                        std::to_string(fmt::kFormatMinor) + ")");
  app.footer("Exit codes: 0 ok, 2 usage, 3 I/O error (a file missing, unreadable, not a regular file, or not writable), "
             "4 invalid table file.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitUsage;
  }
  std::vector<std::uint64_t> words;
  std::size_t size = 0;
  std::string err;
  if (!read_file(path, words, size, err)) {
    std::cerr << "excov-dump: " << err << "\n";
    return kExitIo;
  }
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(words.data()), size);
  fmt::TableView t;
  if (const auto e = fmt::TableView::open(bytes, t)) {
    if (json && !quiet) std::cout << "{\"file\":" << json_str(path) << ",\"valid\":false,\"error\":" << json_str(e->to_string()) << "}\n";
    std::cerr << "excov-dump: " << path << ": invalid table file: " << e->to_string() << "\n";
    return kExitInvalid;
  }
  if (verify_only) {
    if (quiet) return 0;
    if (json) std::cout << "{\"file\":" << json_str(path) << ",\"valid\":true}\n";
    else std::cout << path << ": OK (format " << t.header().major << "." << t.header().minor << ", "
                                << t.sections().size() << " sections, all checksums match)\n";
    return 0;
  }
  const bool need_yaw = voxel >= 0 || !png.empty();
  if (need_yaw && (yaw < 0 || static_cast<std::size_t>(yaw) >= t.yaws().size())) {
    std::cerr << "excov-dump: --yaw: expected a yaw bin in [0, " << t.yaws().size() - 1 << "], got " << yaw << "\n";
    return kExitUsage;
  }
  if (voxel >= 0) {
    const auto n = t.frustums()[t.yaws()[static_cast<std::size_t>(yaw)].frustum].voxels.records.size();
    if (static_cast<std::size_t>(voxel) >= n) {
      std::cerr << "excov-dump: --voxel: expected a voxel index in [0, " << n - 1 << "] for yaw " << yaw << ", got "
                << voxel << "\n";
      return kExitUsage;
    }
    if (!quiet) print_voxel(t, static_cast<unsigned>(yaw), static_cast<std::uint32_t>(voxel), json);
  }
  if (!png.empty()) {
    try {
      excov::dump::write_footprint_png(t, static_cast<unsigned>(yaw), png, scene);
    } catch (const std::exception& e) {
      std::cerr << "excov-dump: " << e.what() << "\n";
      return kExitIo;
    }
    if (!json && !quiet) std::cout << "wrote " << png << "\n";
  }
  if (!need_yaw && !quiet) print_summary(t, path, size, json);
  return 0;
}
