// The provenance record of a table file: the full generation config as a
// Boost.Serialization XML archive, plus the generator version. It is the only
// Boost-encoded part of a table; the runtime never needs to read it.
#pragma once

#include <cstdint>
#include <string>

#include "config.hpp"
#include "excov/config.hpp"

namespace excov::gen {

inline constexpr const char* kGeneratorVersion = "excov-gen " EXCOV_VERSION;

struct Provenance {
  std::string generator_version;
  Config config;
};

// XML archive of the config alone.
std::string config_archive(const Config& c);
std::string provenance_archive(const Provenance& p);
// Throws std::runtime_error when the text is not a provenance archive.
Provenance read_provenance(const std::string& xml);
// The config as canonical YAML that excov-gen accepts again; its FNV-1a 64
// is the table's config signature (independent of the Boost version). Both
// it and the archives leave out Config::planner, which is not table geometry.
std::string config_to_yaml(const Config& c);
// That signature: fnv1a64(config_to_yaml(c)), as in the table header.
std::uint64_t config_signature(const Config& c);

}  // namespace excov::gen
