// libFuzzer target: the YAML config parser on arbitrary text. It may throw
// ConfigError (that is its contract for bad input), never anything else,
// and never crash.
#include <cstdint>
#include <string>

#include "config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)excov::gen::parse_config(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
  } catch (const excov::gen::ConfigError&) {
  }
  return 0;
}
