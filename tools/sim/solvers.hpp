// The second orienteering solver of the coverage planner, for excov-sim:
// the CBC MIP (planner/cbc/, optional: built only when coinor-libcbc-dev is
// installed; never part of the flight build), warm-started from the
// heuristic's route.
#pragma once

#include "excov/planner/coverage_path.hpp"

namespace excov::sim {

// Whether this excov-sim was built with CBC.
bool have_cbc();
// The MIP with `time_limit_s` per instance. Throws tools::UsageError
// when CBC was not built in.
OrienteeringSolver cbc_solver(double time_limit_s);

}  // namespace excov::sim
