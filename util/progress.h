// Progress of long jobs on stderr: a redrawn bar with rate and ETA on a
// terminal, periodic plain lines otherwise (logs, CI).
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace sceneglue {

class ProgressReporter {
 public:
  // `total` units of work named `unit` ("pairs", "images").
  ProgressReporter(std::string label, size_t total, std::string unit);
  void Advance(size_t count = 1);
  // Prints the final line (also on a terminal) and returns the elapsed seconds.
  double Finish();
  double ElapsedSeconds() const;
  size_t Done() const { return done_; }

 private:
  void Print(bool final_line);
  std::string label_, unit_;
  size_t total_, done_ = 0;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_print_;
};

// "1h02m03s" / "2m05s" / "12s".
std::string FormatDuration(double seconds);

// `value` with `digits` decimals ("0.344").
std::string FormatFixed(double value, int digits);

}  // namespace sceneglue
