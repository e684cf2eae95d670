// Report files, written like tables: to a temporary file next to the path,
// then renamed into place (format::TableWriter::write_file_atomically), so
// an interrupted or failed write never leaves a half-written file, and every
// error names the path (excov-sim maps it to exit 3).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "excov/format/writer.hpp"

namespace excov::tools {

inline void write_file(const std::string& path, const std::string& text) {
  format::TableWriter::write_file_atomically(path, std::as_bytes(std::span<const char>(text.data(), text.size())));
}

// Throws std::runtime_error naming the path when the file cannot be written.
inline void write_png(const std::string& path, const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(".png", image, bytes);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path + ": cannot encode PNG: " + e.what());
  }
  if (!ok) throw std::runtime_error(path + ": cannot encode PNG");
  format::TableWriter::write_file_atomically(path, std::as_bytes(std::span<const unsigned char>(bytes.data(), bytes.size())));
}

}  // namespace excov::tools
