#include "procedural_worlds.hpp"

#include "maze_world.hpp"
#include "office_world.hpp"
#include "storeys_world.hpp"
#include "tool_errors.hpp"
#include "two_rooms_world.hpp"

namespace excov::sim {

std::string procedural_world_names() {
  std::string s;
  const std::size_t n = std::size(kProceduralWorlds);
  for (std::size_t i = 0; i < n; ++i) s += (i == 0 ? "" : i + 1 == n ? " or " : ", ") + std::string(kProceduralWorlds[i].name);
  return s;
}

bool is_procedural_world(const std::string& name) {
  if (name.empty()) return true;
  for (const auto& w : kProceduralWorlds)
    if (name == w.name) return true;
  return false;
}

WorldGrid make_procedural_world(const ProceduralSpec& spec) {
  const std::string name = spec.name.empty() ? "office" : spec.name;
  if (!is_procedural_world(name)) throw tools::UsageError("no procedural world named '" + name + "' (" + procedural_world_names() + ")");
  if ((spec.rooms_x || spec.rooms_y) && name != "office")
    throw tools::UsageError("--rooms sizes the procedural office, not " + name);
  if (name == "two-rooms") return make_two_rooms(spec.voxel_size_um, spec.max_bytes);
  if (name == "maze") {
    MazeParams m;
    m.seed = spec.seed;
    m.voxel_size_um = spec.voxel_size_um;
    m.max_bytes = spec.max_bytes;
    return make_maze(m);
  }
  if (name == "two-storey") {
    StoreysParams m;
    m.seed = spec.seed;
    m.voxel_size_um = spec.voxel_size_um;
    m.max_bytes = spec.max_bytes;
    return make_two_storey_office(m);
  }
  OfficeParams o;
  o.seed = spec.seed;
  o.rooms_x = spec.rooms_x;
  o.rooms_y = spec.rooms_y;
  o.voxel_size_um = spec.voxel_size_um;
  o.max_bytes = spec.max_bytes;
  return make_office(o);
}

}  // namespace excov::sim
