// Assembles a table file from typed sections: lays them out 64-byte aligned
// after the header and section table, fills in sizes and CRC-32C checksums,
// and writes the result atomically (temporary file in the same directory,
// then rename), so an interrupted run never leaves a file that looks valid.
// (The atomic write uses POSIX getpid; everything else is standard C++.)
#pragma once

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "excov/format/crc32c.hpp"
#include "excov/format/records.hpp"

namespace excov::format {

// FNV-1a 64: the config signature (stable, simple, no table).
inline std::uint64_t fnv1a64(std::string_view s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

class TableWriter {
 public:
  explicit TableWriter(std::uint64_t config_signature) : signature_(config_signature) {}

  template <class T>
  void add(SectionType type, std::uint32_t index, std::span<const T> records) {
    static_assert(std::is_trivially_copyable_v<T>);
    Section s{static_cast<std::uint32_t>(type), index, sizeof(T), records.size(), {}};
    s.bytes.resize(records.size_bytes());
    if (!records.empty()) std::memcpy(s.bytes.data(), records.data(), records.size_bytes());
    sections_.push_back(std::move(s));
  }
  template <class T>
  void add(SectionType type, std::uint32_t index, const std::vector<T>& records) {
    add(type, index, std::span<const T>(records));
  }
  void add_bytes(std::uint32_t type, std::uint32_t index, std::string_view bytes) {
    Section s{type, index, 1, bytes.size(), std::vector<std::byte>(bytes.size())};
    std::memcpy(s.bytes.data(), bytes.data(), bytes.size());
    sections_.push_back(std::move(s));
  }

  // The complete file image. Stored in uint64 words so that it is 8-byte
  // aligned and can be verified in place.
  [[nodiscard]] std::vector<std::uint64_t> build() const {
    const std::uint64_t table_off = kSectionAlignment;
    std::uint64_t pos = align(table_off + sections_.size() * sizeof(SectionEntry));
    std::vector<SectionEntry> table;
    for (const Section& s : sections_) {
      SectionEntry e{};
      e.type = s.type;
      e.index = s.index;
      e.offset = pos;
      e.size = s.bytes.size();
      e.element_size = s.element_size;
      e.count = s.count;
      e.crc = crc32c(s.bytes.data(), s.bytes.size());
      table.push_back(e);
      pos = align(pos + e.size);
    }
    std::vector<std::uint64_t> words(pos / 8, 0);
    auto* out = reinterpret_cast<std::byte*>(words.data());
    for (std::size_t i = 0; i < sections_.size(); ++i)
      if (!sections_[i].bytes.empty())
        std::memcpy(out + table[i].offset, sections_[i].bytes.data(), sections_[i].bytes.size());
    std::memcpy(out + table_off, table.data(), table.size() * sizeof(SectionEntry));
    FileHeader h{};
    std::memcpy(h.magic, kMagic, sizeof kMagic);
    h.major = kFormatMajor;
    h.minor = kFormatMinor;
    h.header_size = sizeof(FileHeader);
    h.file_size = pos;
    h.section_table_offset = table_off;
    h.section_count = static_cast<std::uint32_t>(sections_.size());
    h.section_entry_size = sizeof(SectionEntry);
    h.config_signature = signature_;
    h.section_table_crc = crc32c(out + table_off, table.size() * sizeof(SectionEntry));
    std::memcpy(out, &h, sizeof h);
    h.header_crc = crc32c(out, offsetof(FileHeader, header_crc));
    std::memcpy(out, &h, sizeof h);
    return words;
  }

  // Writes `<path>.partial-<n>` next to `path`, then renames it over `path`.
  // On any failure the temporary file is removed and std::runtime_error names
  // the path and the reason.
  void write_atomically(const std::filesystem::path& path) const {
    const auto words = build();
    write_file_atomically(path, std::span<const std::byte>(reinterpret_cast<const std::byte*>(words.data()),
                                                           words.size() * 8));
  }

  static void write_file_atomically(const std::filesystem::path& path, std::span<const std::byte> bytes) {
    // Unique per process and call, so concurrent writers never share a temporary.
    static std::atomic<unsigned> counter{0};
    const std::filesystem::path tmp = path.string() + ".partial-" + std::to_string(::getpid()) + "-" +
                                      std::to_string(counter.fetch_add(1));
    {
      std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
      if (!f) throw std::runtime_error(tmp.string() + ": cannot create file for writing");
      f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
      f.flush();
      if (!f) {
        f.close();
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw std::runtime_error(tmp.string() + ": write failed (disk full?)");
      }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error(path.string() + ": cannot rename temporary file into place: " + ec.message());
    }
  }

 private:
  struct Section {
    std::uint32_t type, index, element_size;
    std::uint64_t count;
    std::vector<std::byte> bytes;
  };
  static std::uint64_t align(std::uint64_t x) { return (x + kSectionAlignment - 1) / kSectionAlignment * kSectionAlignment; }

  std::uint64_t signature_;
  std::vector<Section> sections_;
};

}  // namespace excov::format
