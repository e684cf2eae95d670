// The reference config's table and lattice, once per test process, for the
// simulator tests that fly whole runs, and a bound cache file per process
// and world (the runs of one world share its upper bound).
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

#include "excov/planner/lattice.hpp"
#include "support/built_tables.hpp"

namespace excov::test {

struct ReferenceLattice {
  const BuiltTables& built = reference_tables();
  const gen::Config& config = built.config;
  Lattice lattice{built.tables};
};
inline ReferenceLattice& reference_lattice() {
  static ReferenceLattice r;
  return r;
}

inline std::string bound_cache(const std::string& world) {
  return (std::filesystem::temp_directory_path() / ("excov-test-" + std::to_string(::getpid()) + "-" + world + ".bound")).string();
}

}  // namespace excov::test
