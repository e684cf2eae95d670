// The tools' one exit-code contract and the errors behind it:
//   0 ok, 1 a run broke an invariant (excov-sim), 2 usage (options),
//   3 I/O (a file missing, unreadable, not a regular file, not writable),
//   4 invalid input (a file's content, or what it asks for is above a limit),
//   5 infeasible (bench_orienteering: no route within the budget).
// Messages are one line naming the file or option, what was expected and
// what was found. Input files are checked to be regular files before they
// are opened, so a directory is refused and a FIFO is never waited on.
#pragma once

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

namespace excov::tools {

inline constexpr int kExitOk = 0, kExitInvariant = 1, kExitUsage = 2, kExitIo = 3, kExitInvalid = 4, kExitInfeasible = 5;

// A file that cannot be opened, read or written (exit 3).
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Options that do not fit together or name nothing that exists (exit 2),
// found after parsing.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file whose content is invalid (exit 4); the message names the file.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An input that asks for more than a limit allows (exit 4): what it asks
// for, the limit, and the option that raises it.
class LimitError : public InputError {
 public:
  using InputError::InputError;
};

// Throws IoError unless `path` names an existing regular file it may read.
inline void check_input_file(const std::string& path, const std::string& what = "file") {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw IoError(path + ": cannot open " + what + ": " + (errno == ENOENT ? std::string("no such file") : std::strerror(errno)));
  if (S_ISDIR(st.st_mode)) throw IoError(path + ": expected a " + what + ", got a directory");
  if (!S_ISREG(st.st_mode)) throw IoError(path + ": expected a regular " + what + ", got a FIFO, socket or device");
}

// The file opened for reading, after check_input_file.
inline std::ifstream open_input(const std::string& path, const std::string& what = "file") {
  check_input_file(path, what);
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError(path + ": cannot open " + what + ": " + std::strerror(errno));
  return f;
}

// "12.3 GiB"-style byte counts for limit messages.
inline std::string human_bytes(double b) {
  const char* unit[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (b >= 1024 && u < 6) b /= 1024, ++u;
  char s[48];
  std::snprintf(s, sizeof s, u ? "%.1f %s" : "%.0f %s", b, unit[u]);
  return s;
}
// A count for messages: exact below 1e15, else in scientific notation.
inline std::string human_count(double n) {
  char s[48];
  if (n < 1e15) std::snprintf(s, sizeof s, "%.0f", n);
  else std::snprintf(s, sizeof s, "%.3g", n);
  return s;
}

}  // namespace excov::tools
