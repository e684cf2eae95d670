// excov-gen: camera + MAV config in, verified table file out.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <span>
#include <unistd.h>

#include "excov/config.hpp"
#include "cli_checks.hpp"
#include "config.hpp"
#include "excov/format/verify.hpp"
#include "excov/format/writer.hpp"
#include "progress.hpp"
#include "table_builder.hpp"
#include "tool_errors.hpp"

int main(int argc, char** argv) {
  CLI::App app{"excov-gen: build the state-lattice and view-frustum tables of a camera + MAV config\n"
               "into a verified, memory-mappable excov table file (see docs/config.md, docs/format.md)."};
  std::string config_path, out_path;
  unsigned threads = 0;
  bool quiet = false, progress = false, json = false;
  double max_memory_gib = 8;
  app.add_option("-c,--config", config_path, "YAML camera + MAV config")->required();
  app.add_option("-o,--out", out_path, "table file to write (written atomically)")->required();
  app.add_option("-j,--threads", threads, "worker threads, 0 = all cores")->default_val(0)->capture_default_str()->check(CLI::Range(0u, 1024u));
  app.add_option("--max-memory", max_memory_gib,
                 "GiB the build may take (estimated from the config before anything is built; a config asking for more is refused)")
      ->capture_default_str()
      ->check(excov::tools::finite_number())
      ->check(CLI::PositiveNumber);
  auto* quiet_opt = app.add_flag("-q,--quiet", quiet, "print nothing but errors");
  app.add_flag("--progress", progress,
               "a line per quarter of each step on stderr, also when it is not a terminal (there, without it, a line every 10 s)")
      ->excludes(quiet_opt);
  app.add_flag("--json", json, "print the table's figures as JSON on stdout");
  app.set_version_flag("--version", "excov-gen " EXCOV_VERSION " (table format " + std::to_string(excov::format::kFormatMajor) + "." +
                                        std::to_string(excov::format::kFormatMinor) + ")");
  app.footer("Exit codes: 0 ok, 2 usage, 3 I/O error (the config missing or unreadable, the table not writable), 4 invalid config "
             "(or one asking for more than --max-memory).");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : excov::tools::kExitUsage;
  }

  const auto t0 = std::chrono::steady_clock::now();
  try {
    const excov::gen::Config config = excov::gen::load_config(config_path);
    excov::gen::BuildOptions opt;
    opt.threads = threads;
    opt.max_bytes = max_memory_gib * 1024 * 1024 * 1024;
    // Lines per quarter step on a terminal or when asked; elsewhere a line
    // every 10 s, so that a long build in a log is not silent.
    if (!quiet && (progress || ::isatty(2)))
      opt.progress = [](const std::string& line) { std::cerr << "excov-gen: " << line << "\n"; };
    excov::tools::ProgressReporter reporter("excov-gen", !quiet && !progress && !::isatty(2), 0);
    opt.fraction = [&](double f) { reporter.report(f, "building " + out_path); };
    const auto built = excov::gen::build_table(config, opt);
    reporter.done("built " + out_path);
    const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(built.image.data()),
                                           built.image.size() * 8);
    // Never write a file the runtime would reject.
    if (const auto err = excov::format::verify(bytes)) {
      std::cerr << "excov-gen: internal error: generated table fails verification: " << err->to_string() << "\n";
      return 4;
    }
    excov::format::TableWriter::write_file_atomically(out_path, bytes);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (json) {
      std::printf("{\"file\":\"%s\",\"bytes\":%zu,\"seconds\":%.3f,\"primitives\":%zu,\"swath_voxels\":%zu,\"frustums\":[",
                  out_path.c_str(), bytes.size(), secs, built.primitives, built.swath_voxels);
      for (std::size_t i = 0; i < built.frustums.size(); ++i) {
        const auto& f = built.frustums[i];
        std::printf("%s{\"voxels\":%u,\"occluders\":%u,\"coverage_voxels\":%u,\"occlusion_pairs\":%llu,\"faces\":%llu,"
                    "\"good_faces\":%llu,\"spans\":%llu,\"pixels\":%llu}",
                    i ? "," : "", f.voxels, f.occluders, f.coverage_voxels, static_cast<unsigned long long>(f.occlusion_pairs),
                    static_cast<unsigned long long>(f.faces), static_cast<unsigned long long>(f.good_faces),
                    static_cast<unsigned long long>(f.spans), static_cast<unsigned long long>(f.pixels));
      }
      std::printf("]}\n");
    }
    if (!quiet) {
      std::uint64_t vox = 0, occluders = 0, pairs = 0, spans = 0;
      for (const auto& f : built.frustums) {
        vox += f.voxels;
        occluders += f.occluders;
        pairs += f.occlusion_pairs;
        spans += f.spans;
      }
      std::fprintf(stderr,
                   "excov-gen: wrote %s: %.1f MiB, %zu stored frustums, %llu voxels (%llu of them occluders), "
                   "%llu occlusion pairs, %llu spans, %zu primitives, in %.1f s\n",
                   out_path.c_str(), static_cast<double>(bytes.size()) / (1 << 20), built.frustums.size(),
                   static_cast<unsigned long long>(vox), static_cast<unsigned long long>(occluders),
                   static_cast<unsigned long long>(pairs),
static_cast<unsigned long long>(spans), built.primitives, secs);
    }
  } catch (const excov::gen::ConfigError& e) {
    const std::string what = e.what();
    // Errors found after parsing (e.g. by the camera model) do not carry the file name yet.
    std::cerr << "excov-gen: invalid config: " << (what.rfind(config_path, 0) == 0 ? "" : config_path + ": ") << what << "\n";
    return excov::tools::kExitInvalid;
  } catch (const excov::tools::LimitError& e) {
    std::cerr << "excov-gen: " << config_path << ": " << e.what() << "\n";
    return excov::tools::kExitInvalid;
  } catch (const std::exception& e) {  // IoError and the writer's errors
    std::cerr << "excov-gen: " << e.what() << "\n";
    return excov::tools::kExitIo;
  }
  return 0;
}
