#include "util/command_line.h"

#include <mutex>

namespace sceneglue {
namespace {

std::mutex& CommandLineMutex() {
  static std::mutex mutex;
  return mutex;
}
std::string& StoredCommandLine() {
  static std::string text;
  return text;
}

std::string Quoted(const std::string& arg) {
  if (!arg.empty() && arg.find_first_of(" \t\n'\"\\$`*?;&|<>()") == std::string::npos) return arg;
  std::string out = "'";
  for (char c : arg) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

void SetCommandLine(int argc, const char* const* argv) {
  std::string text;
  for (int i = 0; i < argc; ++i) text += (i ? " " : "") + Quoted(argv[i]);
  std::lock_guard<std::mutex> lock(CommandLineMutex());
  StoredCommandLine() = text;
}

std::string CommandLine() {
  std::lock_guard<std::mutex> lock(CommandLineMutex());
  return StoredCommandLine();
}

}  // namespace sceneglue
