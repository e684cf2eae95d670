// The tiny table opened as the runtime opens a mapped file, with its lattice:
// what the lattice and planner tests share (built once per test process).
#pragma once

#include <utility>

#include "excov/planner/lattice.hpp"
#include "excov/runtime/tables.hpp"
#include "support/tiny_table.hpp"

namespace excov::test {

struct TinyLattice {
  BuiltTable built = build(tiny_config());
  Tables tables = std::move(Tables::from_memory(built.bytes(), "tiny").value());
  Lattice lattice{tables};
};

inline TinyLattice& tiny_lattice() {
  static TinyLattice f;
  return f;
}

}  // namespace excov::test
