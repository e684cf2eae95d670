// Progress of a long step on stderr, for whoever waits on it: on a terminal
// one line redrawn in place (at most five times a second); elsewhere (a
// log, a script, CI) a line every `interval` seconds with the percent done,
// the time elapsed and an estimate of the time left, so that a step of
// minutes is never silent and a step of seconds prints nothing.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

namespace excov::tools {

// "1 h 2 min", "3 min 4 s", "5 s".
inline std::string human_seconds(double s) {
  char b[48];
  const long t = std::lround(std::max(0.0, s));
  if (t >= 3600) std::snprintf(b, sizeof b, "%ld h %ld min", t / 3600, t / 60 % 60);
  else if (t >= 60) std::snprintf(b, sizeof b, "%ld min %ld s", t / 60, t % 60);
  else std::snprintf(b, sizeof b, "%ld s", t);
  return b;
}

class ProgressReporter {
 public:
  using Clock = std::chrono::steady_clock;
  // `prefix` starts every line ("excov-sim: upper bound"); `tty`: stderr is a
  // terminal (the default asks); `enabled` false: silent.
  explicit ProgressReporter(std::string prefix, bool enabled = true, int tty = -1, double interval_s = 10)
      : prefix_(std::move(prefix)), enabled_(enabled), tty_(tty < 0 ? ::isatty(2) != 0 : tty != 0), interval_(interval_s),
        t0_(Clock::now()), last_(t0_) {}

  // `fraction` of the work done, in [0, 1] (negative: unknown, as for a run
  // that ends when its planner stops), and what is being done.
  void report(double fraction, const std::string& text) {
    if (!enabled_) return;
    const auto now = Clock::now();
    const double since = seconds(last_, now), elapsed = seconds(t0_, now);
    if (tty_) {
      if (drawn_ && since < 0.2 && fraction < 1) return;
      std::fprintf(stderr, "\r%s: %s%s   ", prefix_.c_str(), percent(fraction).c_str(), text.c_str());
      drawn_ = true;
    } else {
      if (since < interval_) return;
      std::fprintf(stderr, "%s: %s%s, %s elapsed%s\n", prefix_.c_str(), percent(fraction).c_str(), text.c_str(),
                   human_seconds(elapsed).c_str(), left(fraction, elapsed).c_str());
      printed_ = true;
    }
    last_ = now;
  }
  // The step is over: ends the terminal's line, or says so in the log when
  // anything was printed there.
  void done(const std::string& text) {
    if (!enabled_) return;
    const double elapsed = seconds(t0_, Clock::now());
    if (tty_ && drawn_) std::fprintf(stderr, "\r%s: %s in %s   \n", prefix_.c_str(), text.c_str(), human_seconds(elapsed).c_str());
    else if (!tty_ && printed_) std::fprintf(stderr, "%s: %s in %s\n", prefix_.c_str(), text.c_str(), human_seconds(elapsed).c_str());
    drawn_ = printed_ = false;
  }

 private:
  static double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }
  static std::string percent(double f) {
    if (f < 0) return "";
    char b[16];
    std::snprintf(b, sizeof b, "%.0f %%: ", 100 * std::min(1.0, f));
    return b;
  }
  static std::string left(double f, double elapsed) {
    if (f <= 0.01 || f >= 1) return "";
    return ", about " + human_seconds(elapsed * (1 - f) / f) + " left";
  }

  std::string prefix_;
  bool enabled_, tty_;
  double interval_;
  Clock::time_point t0_, last_;
  bool drawn_ = false, printed_ = false;
};

}  // namespace excov::tools
