// The picture excov-dump --png draws: the first visible layer of a yaw's
// face footprints, as if every frustum voxel were occupied. Each pixel shows
// the nearest face drawn there (voxels in distance order, faces in dir
// order): good faces in a colour per voxel, bad faces red, like Fig. 3 of the
// paper.
#pragma once

#include <string>

#include "excov/format/verify.hpp"

namespace excov::dump {

// Writes the PNG; throws std::runtime_error naming the path on failure.
void write_footprint_png(const format::TableView& t, unsigned yaw, const std::string& path);

}  // namespace excov::dump
