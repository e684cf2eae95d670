// The shipped reference config (data/configs/reference.yaml), which the
// simulator tests fly: 640x480, 0.1 m voxels, 16 yaws, a 0.3 m body.
#pragma once

#include <string>

#include "config.hpp"

namespace excov::test {

inline gen::Config reference_config() {
  return gen::load_config(std::string(EXCOV_SOURCE_DIR) + "/data/configs/reference.yaml");
}

}  // namespace excov::test
