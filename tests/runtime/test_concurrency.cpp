// Many threads querying one shared Tables, each with its own scratch and
// read-only map: every answer equals the single-threaded one. Built also
// with ThreadSanitizer (test_concurrency_tsan) to catch any data race.
#include <gtest/gtest.h>

#include <random>
#include <thread>

#include "excov/runtime/queries.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "support/tiny_table.hpp"

TEST(Concurrency, SharedTablesManyThreads) {
  const auto built = excov::test::build(excov::test::tiny_config(), 1);
  auto t = excov::Tables::from_memory(built.bytes(), "tiny");
  ASSERT_TRUE(t);
  excov::VoxelMap map(t->voxel_size_um());
  std::mt19937 rng(5);
  for (int z = -12; z <= 12; ++z)
    for (int y = -20; y <= 20; ++y)
      for (int x = -20; x <= 20; ++x) {
        const auto r = rng() % 10;
        if (r < 1) map.set_label({x, y, z}, excov::Label::kOccupied);
        else if (r < 6) map.set_label({x, y, z}, excov::Label::kFree);
      }
  std::vector<excov::LatticeState> states;
  for (std::uint16_t y = 0; y < 16; ++y)
    for (int x = -3; x <= 3; x += 3) states.push_back({{x, y % 3, 0}, excov::YawBin(y)});
  std::vector<std::uint32_t> want_i, want_c;
  {
    excov::QueryScratch s(*t);
    for (const auto& st : states) {
      want_i.push_back(excov::information_gain(map, *t, st, s).value());
      want_c.push_back(excov::coverage_gain(map, *t, st, s).value());
    }
  }
  constexpr int kThreads = 8;
  std::vector<int> mismatches(kThreads, 0);
  std::vector<std::thread> pool;
  for (int k = 0; k < kThreads; ++k)
    pool.emplace_back([&, k] {
      excov::QueryScratch s(*t);
      for (int round = 0; round < 3; ++round)
        for (std::size_t i = 0; i < states.size(); ++i) {
          const std::size_t j = (i + static_cast<std::size_t>(k) * 7) % states.size();
          mismatches[static_cast<std::size_t>(k)] += excov::information_gain(map, *t, states[j], s).value() != want_i[j];
          mismatches[static_cast<std::size_t>(k)] += excov::coverage_gain(map, *t, states[j], s).value() != want_c[j];
        }
    });
  for (auto& th : pool) th.join();
  for (int k = 0; k < kThreads; ++k) EXPECT_EQ(mismatches[static_cast<std::size_t>(k)], 0) << "thread " << k;
}
