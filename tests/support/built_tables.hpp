// A config's table, generated in memory and opened as the runtime opens a
// mapped file: what the simulator tests that need real tables build once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "config.hpp"
#include "excov/runtime/tables.hpp"
#include "provenance.hpp"
#include "support/reference_config.hpp"
#include "table_builder.hpp"

namespace excov::test {

struct BuiltTables {
  gen::Config config;
  std::vector<std::uint64_t> image;  // the file's bytes; `tables` points into them (a move keeps the buffer)
  Tables tables;
};

inline BuiltTables build_tables(const gen::Config& c) {
  auto image = gen::build_table(c, {}).image;
  auto t = Tables::from_memory({reinterpret_cast<const std::byte*>(image.data()), image.size() * 8}, c.name);
  if (!t) throw std::runtime_error(t.error().message);
  return {c, std::move(image), std::move(t.value())};
}

// The reference config's table, once per process: the file that
// EXCOV_REFERENCE_TABLE names (the suite's reference_table fixture writes it
// with excov-gen, so the many simulator test processes map one file instead
// of each spending ~10 s building it) when it is of this very config, else
// built in memory.
inline const BuiltTables& reference_tables() {
  static const BuiltTables t = [] {
    auto c = reference_config();
    if (const char* f = std::getenv("EXCOV_REFERENCE_TABLE"); f && *f) {
      auto opened = Tables::open(f);
      if (opened && opened->view().header().config_signature == gen::config_signature(c))
        return BuiltTables{c, {}, std::move(opened.value())};
      std::fprintf(stderr, "reference_tables: %s is not the reference config's table (%s); building it in memory\n", f,
                   opened ? "another config signature" : opened.error().message.c_str());
    }
    return build_tables(c);
  }();
  return t;
}

}  // namespace excov::test
