#include <gtest/gtest.h>

#include <string>

#include "excov/format/crc32c.hpp"

using excov::format::crc32c;

TEST(Crc32c, StandardCheckValue) {
  // The CRC-32C check value from the iSCSI spec (RFC 3720 B.4).
  const std::string s = "123456789";
  EXPECT_EQ(crc32c(s.data(), s.size()), 0xE3069283u);
}

TEST(Crc32c, Rfc3720Vectors) {
  unsigned char zeros[32] = {}, ones[32], inc[32];
  for (int i = 0; i < 32; ++i) ones[i] = 0xFF, inc[i] = static_cast<unsigned char>(i);
  EXPECT_EQ(crc32c(zeros, 32), 0x8A9136AAu);
  EXPECT_EQ(crc32c(ones, 32), 0x62A8AB43u);
  EXPECT_EQ(crc32c(inc, 32), 0x46DD794Eu);
}

TEST(Crc32c, ChainsAcrossSplits) {
  std::string s(1000, '\0');
  for (std::size_t i = 0; i < s.size(); ++i) s[i] = static_cast<char>(i * 7 + 3);
  const auto whole = crc32c(s.data(), s.size());
  for (std::size_t cut : {0u, 1u, 7u, 8u, 9u, 500u, 999u, 1000u})
    EXPECT_EQ(crc32c(s.data() + cut, s.size() - cut, crc32c(s.data(), cut)), whole) << "cut " << cut;
}
