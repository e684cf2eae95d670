// The planners of the library by name: what the command line, the config
// and the experiment read (names, descriptions, the settings each reads,
// whether a seed changes its run) and how each is made. Adding a planner is
// one entry in planner_registry.cpp. Standard library only.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "excov/planner/exploration_planner.hpp"
#include "excov/planner/nbv_planner.hpp"
#include "excov/planner/planner.hpp"

namespace excov {

// Everything a planner of the registry may read; the caller fills it from
// its config and options (tools/sim: the config's planner section, then the
// command line). Each entry names the settings it reads (PlannerInfo::reads).
struct PlannerSettings {
  PlannerOptions exploration;  // goal (lambda, min_gain), replan fraction, coverage path, finishing, far goals, caches
  KeyBox volume = kKeyRange;   // the flight volume
  std::uint32_t seed = 1;      // every random draw of the planner
  bool trace = false;          // keep the last replan in detail (Planner::trace)
};

struct PlannerInfo {
  std::string_view name;
  std::string_view description;  // one line, for --help and the reports
  // The settings it reads, by the names of the config's planner section
  // (docs/config.md) and the command line.
  std::vector<std::string_view> reads;
  bool draws_random = false;  // a seed changes its run (else one run stands for every seed)
  std::unique_ptr<Planner> (*make)(const Lattice& lattice, const PlannerSettings& settings) = nullptr;
};

// Every planner, in the order the reports list them.
[[nodiscard]] std::span<const PlannerInfo> planner_registry();
// The planner named `name`, or nullptr.
[[nodiscard]] const PlannerInfo* find_planner(std::string_view name);
// The names, for option checks.
[[nodiscard]] std::vector<std::string> planner_names();

}  // namespace excov
