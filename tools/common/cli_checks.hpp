// Option checks the tools' command lines share (CLI11): a failed check is
// a usage error (exit 2) whose message names the option, what was expected
// and what was given.
#pragma once

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

namespace excov::tools {

// A finite number ("nan" and "inf" parse as doubles, and are refused).
inline CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        try {
          std::size_t used = 0;
          const double v = std::stod(s, &used);
          if (used == s.size() && std::isfinite(v)) return {};
        } catch (const std::exception&) {
        }
        return "expected a finite number, got '" + s + "'";
      },
      "FINITE");
}

// A path whose extension is `ext` (".png"): the file written is of that
// type, so another extension would name it wrongly.
inline CLI::Validator extension(std::string ext) {
  return CLI::Validator(
      [ext](std::string& s) -> std::string {
        std::string tail = s.size() >= ext.size() ? s.substr(s.size() - ext.size()) : std::string();
        std::transform(tail.begin(), tail.end(), tail.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        return tail == ext ? std::string() : "expected a file name ending in " + ext + ", got '" + s + "'";
      },
      "*" + ext);
}

}  // namespace excov::tools
