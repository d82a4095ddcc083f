// Progress of long jobs on stderr: a redrawn bar with rate and ETA on a
// terminal, periodic plain lines otherwise (logs, CI).
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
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

// One progress line's content, for a sink other than stderr.
struct ProgressUpdate {
  std::string label, unit;
  size_t done = 0, total = 0;
  double elapsed_seconds = 0, rate = 0, eta_seconds = 0;
  bool final = false;

  // "label: done/total unit (p%), r unit/s, elapsed E, ETA T" (the log line).
  std::string Message() const;
};

// Where every ProgressReporter's lines go from now on, at the plain-log
// cadence (e.g. the Python module's `logging`); an empty function restores
// stderr. The sink may be called from worker threads, one call at a time.
void SetProgressSink(std::function<void(const ProgressUpdate&)> sink);

// "1h02m03s" / "2m05s" / "12s".
std::string FormatDuration(double seconds);

// `value` with `digits` decimals ("0.344").
std::string FormatFixed(double value, int digits);

}  // namespace sceneglue
