// The tools' shared pieces: the input-file check behind exit code 3, the
// option checks behind exit code 2, and the progress lines a long step
// prints on a terminal and in a log.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "cli_checks.hpp"
#include "progress.hpp"
#include "tool_errors.hpp"

namespace t = excov::tools;

TEST(ToolErrors, OnlyARegularFileIsAnInput) {
  const auto dir = std::filesystem::temp_directory_path() / ("excov-tool-common-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "a.yaml").string(), fifo = (dir / "f").string();
  std::ofstream(file) << "x";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NO_THROW(t::check_input_file(file, "config file"));
  auto message = [](const std::string& p) {
    try {
      t::check_input_file(p, "config file");
    } catch (const t::IoError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message((dir / "missing").string()), (dir / "missing").string() + ": cannot open config file: no such file");
  EXPECT_EQ(message(dir.string()), dir.string() + ": expected a config file, got a directory");
  EXPECT_EQ(message(fifo), fifo + ": expected a regular config file, got a FIFO, socket or device");  // and no wait for a writer
  std::filesystem::remove_all(dir);
}

TEST(ToolErrors, CountsBytesAndTimesForMessages) {
  EXPECT_EQ(t::human_bytes(512), "512 B");
  EXPECT_EQ(t::human_bytes(8.0 * 1024 * 1024 * 1024), "8.0 GiB");
  EXPECT_EQ(t::human_count(123456789), "123456789");
  EXPECT_EQ(t::human_count(1.25e20), "1.25e+20");
  EXPECT_EQ(t::human_seconds(5.4), "5 s");
  EXPECT_EQ(t::human_seconds(125), "2 min 5 s");
  EXPECT_EQ(t::human_seconds(3 * 3600 + 125), "3 h 2 min");
}

TEST(CliChecks, FiniteNumbersAndExtensions) {
  const auto finite = t::finite_number();
  for (std::string ok : {"1", "-2.5", "1e3"}) EXPECT_EQ(finite(ok), "") << ok;
  for (std::string bad : {"nan", "inf", "-inf", "1x", ""}) EXPECT_NE(finite(bad), "") << bad;
  std::string nan = "nan";
  EXPECT_EQ(finite(nan), "expected a finite number, got 'nan'");
  const auto png = t::extension(".png");
  for (std::string ok : {"a.png", "dir/B.PNG"}) EXPECT_EQ(png(ok), "") << ok;
  std::string jpg = "x.jpg";
  EXPECT_EQ(png(jpg), "expected a file name ending in .png, got 'x.jpg'");
}

TEST(Progress, InALogALineAnIntervalWithPercentElapsedAndTimeLeft) {
  testing::internal::CaptureStderr();
  {
    t::ProgressReporter r("excov-sim: upper bound", true, /*tty=*/0, /*interval_s=*/0.05);
    r.report(0.1, "nothing yet");  // under the interval since the start: silent
    std::this_thread::sleep_for(std::chrono::milliseconds(80));
    r.report(0.5, "50 / 100 lattice states rendered");
    r.report(0.6, "60 / 100");  // under the interval since the last line
    r.done("100 / 100 lattice states rendered");
  }
  const std::string out = testing::internal::GetCapturedStderr();
  EXPECT_EQ(out.find("nothing yet"), std::string::npos) << out;
  EXPECT_EQ(out.find("60 / 100"), std::string::npos) << out;
  EXPECT_NE(out.find("excov-sim: upper bound: 50 %: 50 / 100 lattice states rendered, 0 s elapsed, about 0 s left\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("excov-sim: upper bound: 100 / 100 lattice states rendered in 0 s\n"), std::string::npos) << out;
}

TEST(Progress, AShortStepInALogPrintsNothingAndATerminalDrawsInPlace) {
  testing::internal::CaptureStderr();
  {
    t::ProgressReporter r("excov-gen", true, /*tty=*/0, /*interval_s=*/10);
    r.report(0.5, "building");
    r.done("built");
  }
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  testing::internal::CaptureStderr();
  {
    t::ProgressReporter r("excov-sim", true, /*tty=*/1);
    r.report(-1, "12 states, 3.0 m");  // a run: no percent
    r.done("flown");
  }
  const std::string out = testing::internal::GetCapturedStderr();
  EXPECT_EQ(out.rfind("\rexcov-sim: 12 states, 3.0 m   \rexcov-sim: flown in 0 s   \n", 0), 0u) << out;
  testing::internal::CaptureStderr();
  {
    t::ProgressReporter r("excov-sim", false, 0, 0);  // --quiet
    r.report(0.5, "x");
    r.done("y");
  }
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}
