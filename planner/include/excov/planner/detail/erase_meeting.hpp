// What a cache keyed by something other than a state id does when the map
// changed (frontier_index.hpp's blocks): one pass over its entries, dropping
// (or otherwise updating) each whose box (what the cached value read) meets
// a changed box. A hull of the changed boxes rejects most entries with one
// test.
#pragma once

#include <algorithm>
#include <iterator>
#include <span>

#include "excov/runtime/voxel_key.hpp"

namespace excov::detail {

// Whether entry `key`, whose value depends on keys of `f` = box_of(key), may
// depend on a key of one of `boxes`; `reads(key, box)` is the finer test
// (as FrustumFootprints), asked only for boxes that meet f.
template <class Key, class Reads>
bool reads_any(const Key& key, const KeyBox& f, std::span<const KeyBox> boxes, Reads reads) {
  return std::any_of(boxes.begin(), boxes.end(), [&](const KeyBox& c) { return f.meets(c) && reads(key, c); });
}
// `box_of(key)`: a box holding the keys the entry's value depends on;
// `reads(key, box)`: whether the entry may depend on a key of `box`, asked
// only when box_of(key) meets it. `act(entry, box_of(entry key))` is called
// for each entry that may depend on a changed box, and says whether to
// erase it.
template <class Map, class BoxOf, class Reads, class Act>
void visit_meeting(Map& entries, std::span<const KeyBox> changed, BoxOf box_of, Reads reads, Act act) {
  if (changed.empty() || entries.empty()) return;
  KeyBox hull = changed.front();
  for (const KeyBox& c : changed) hull = hull.hull(c);
  for (auto it = entries.begin(); it != entries.end();) {
    const KeyBox f = box_of(it->first);
    const bool meets = f.meets(hull) && reads_any(it->first, f, changed, reads);
    it = meets && act(*it, f) ? entries.erase(it) : std::next(it);
  }
}
template <class Map, class BoxOf, class Reads>
void erase_meeting(Map& entries, std::span<const KeyBox> changed, BoxOf box_of, Reads reads) {
  visit_meeting(entries, changed, box_of, reads, [](const auto&, const KeyBox&) { return true; });
}
// The same when an entry may depend on every key of its box.
template <class Map, class BoxOf>
void erase_meeting(Map& entries, std::span<const KeyBox> changed, BoxOf box_of) {
  erase_meeting(entries, changed, box_of, [](const auto&, const KeyBox&) { return true; });
}

}  // namespace excov::detail
