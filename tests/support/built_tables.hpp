// A config's table, generated in memory and opened as the runtime opens a
// mapped file: what the simulator tests that need real tables build once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "config.hpp"
#include "excov/runtime/tables.hpp"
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

}  // namespace excov::test
