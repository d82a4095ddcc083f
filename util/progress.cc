#include "util/progress.h"

#include <iomanip>
#include <sstream>

#include <unistd.h>

#include <cstdio>
#include <memory>
#include <mutex>

namespace sceneglue {
namespace {

std::mutex& SinkMutex() {
  static std::mutex mutex;
  return mutex;
}
// Shared so a call in flight keeps its sink alive while another replaces it.
std::shared_ptr<const std::function<void(const ProgressUpdate&)>>& Sink() {
  static std::shared_ptr<const std::function<void(const ProgressUpdate&)>> sink;
  return sink;
}
std::shared_ptr<const std::function<void(const ProgressUpdate&)>> CurrentSink() {
  std::lock_guard<std::mutex> lock(SinkMutex());
  return Sink();
}

// A terminal redraws at most this often; plain logs get a line this often.
constexpr double kTtyIntervalSeconds = 0.2;
constexpr double kLogIntervalSeconds = 10.0;
constexpr int kBarWidth = 30;

}  // namespace

std::string FormatDuration(double seconds) {
  const long total = static_cast<long>(seconds + 0.5);
  char text[32];
  if (total >= 3600)
    std::snprintf(text, sizeof(text), "%ldh%02ldm%02lds", total / 3600, total / 60 % 60, total % 60);
  else if (total >= 60)
    std::snprintf(text, sizeof(text), "%ldm%02lds", total / 60, total % 60);
  else
    std::snprintf(text, sizeof(text), "%lds", total);
  return text;
}

void SetProgressSink(std::function<void(const ProgressUpdate&)> sink) {
  std::lock_guard<std::mutex> lock(SinkMutex());
  Sink() = sink ? std::make_shared<const std::function<void(const ProgressUpdate&)>>(std::move(sink)) : nullptr;
}

std::string ProgressUpdate::Message() const {
  char text[512];
  const double fraction = total ? static_cast<double>(done) / total : 1.0;
  std::snprintf(text, sizeof(text), "%s: %zu/%zu %s (%.0f%%), %.1f %s/s, elapsed %s, ETA %s", label.c_str(), done,
                total, unit.c_str(), 100.0 * fraction, rate, unit.c_str(), FormatDuration(elapsed_seconds).c_str(),
                FormatDuration(eta_seconds).c_str());
  return text;
}

ProgressReporter::ProgressReporter(std::string label, size_t total, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      tty_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

double ProgressReporter::ElapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressReporter::Advance(size_t count) {
  done_ += count;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  const bool plain = !tty_ || CurrentSink() != nullptr;
  if (since >= (plain ? kLogIntervalSeconds : kTtyIntervalSeconds)) {
    last_print_ = now;
    Print(false);
  }
}

double ProgressReporter::Finish() {
  Print(true);
  return ElapsedSeconds();
}

void ProgressReporter::Print(bool final_line) {
  const double elapsed = ElapsedSeconds();
  const double rate = elapsed > 0 ? done_ / elapsed : 0.0;
  const double eta = rate > 0 && total_ > done_ ? (total_ - done_) / rate : 0.0;
  const double fraction = total_ ? static_cast<double>(done_) / total_ : 1.0;
  if (const auto sink = CurrentSink()) {
    static std::mutex call_mutex;  // one call at a time, whichever thread reports
    std::lock_guard<std::mutex> lock(call_mutex);
    (*sink)({label_, unit_, done_, total_, elapsed, rate, eta, final_line});
    return;
  }
  if (tty_) {
    const int filled = static_cast<int>(fraction * kBarWidth);
    std::fprintf(stderr, "\r%s [%s%s] %zu/%zu %s, %.1f %s/s, ETA %s   ", label_.c_str(),
                 std::string(filled, '#').c_str(), std::string(kBarWidth - filled, ' ').c_str(), done_, total_,
                 unit_.c_str(), rate, unit_.c_str(), FormatDuration(eta).c_str());
    if (final_line) std::fprintf(stderr, "\n");
  } else {
    std::fprintf(stderr, "%s\n",
                 ProgressUpdate{label_, unit_, done_, total_, elapsed, rate, eta, final_line}.Message().c_str());
  }
  std::fflush(stderr);
}

std::string FormatFixed(double value, int digits) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << value;
  return out.str();
}

}  // namespace sceneglue
