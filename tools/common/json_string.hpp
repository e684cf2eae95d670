// A string as a JSON string literal (quotes, backslashes and control
// characters escaped), for the tools' --json output and reports.
#pragma once

#include <cstdio>
#include <string>

namespace excov::tools {

inline std::string json_str(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += c;
    else if (c == '\n') o += "\\n";
    else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      o += b;
    } else o += c;
  }
  return o + "\"";
}

}  // namespace excov::tools
