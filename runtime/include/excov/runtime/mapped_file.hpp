// A read-only, shared POSIX memory mapping of a whole file.
// If another process truncates or rewrites the file while it is mapped,
// reads may fault (SIGBUS) or see new bytes: excov-gen never does that (it
// writes a new file and renames it over the old one, which leaves existing
// mappings intact), and users replacing tables should do the same.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "excov/runtime/result.hpp"

namespace excov {

class MappedFile {
 public:
  MappedFile() = default;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  MappedFile(MappedFile&& o) noexcept;
  MappedFile& operator=(MappedFile&& o) noexcept;
  ~MappedFile();

  static Result<MappedFile> open(const std::string& path);

  [[nodiscard]] std::span<const std::byte> bytes() const { return {data_, size_}; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  const std::byte* data_ = nullptr;
  std::size_t size_ = 0;
  std::string path_;
};

}  // namespace excov
