// What both replan caches (gain_cache.hpp, edge_cache.hpp) do when the map
// changed: one pass over their entries, dropping each whose box (what the
// cached value read) meets a changed box. A hull of the changed boxes
// rejects most entries with one test.
#pragma once

#include <algorithm>
#include <iterator>
#include <span>

#include "excov/runtime/voxel_key.hpp"

namespace excov::detail {

// `box_of(key)`: the keys the entry's value depends on.
template <class Map, class BoxOf>
void erase_meeting(Map& entries, std::span<const KeyBox> changed, BoxOf box_of) {
  if (changed.empty() || entries.empty()) return;
  KeyBox hull = changed.front();
  for (const KeyBox& c : changed)
    hull = {{std::min(hull.min.x, c.min.x), std::min(hull.min.y, c.min.y), std::min(hull.min.z, c.min.z)},
            {std::max(hull.max.x, c.max.x), std::max(hull.max.y, c.max.y), std::max(hull.max.z, c.max.z)}};
  for (auto it = entries.begin(); it != entries.end();) {
    const KeyBox f = box_of(it->first);
    const bool meets = f.meets(hull) && std::any_of(changed.begin(), changed.end(), [&](const KeyBox& c) { return f.meets(c); });
    it = meets ? entries.erase(it) : std::next(it);
  }
}

}  // namespace excov::detail
