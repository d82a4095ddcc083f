#include "colmap_bridge/colmap_runner.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>

#include "util/error.h"

extern char** environ;

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

std::string FindInPath(const std::string& name) {
  if (name.find('/') != std::string::npos) return fs::exists(name) ? name : "";
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return "";
}

struct ProcessResult {
  int status = 0;      // exit code, or 128 + signal
  std::string output;  // stdout and stderr interleaved
};

// Runs argv with stdout+stderr into one pipe; `on_line` sees each line.
template <typename OnLine>
ProcessResult RunProcess(const std::vector<std::string>& argv, OnLine on_line) {
  int fds[2];
  SG_CHECK(::pipe(fds) == 0, "pipe: ", std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  posix_spawn_file_actions_addclose(&actions, fds[1]);
  // Headless: COLMAP's Qt must not look for a display.
  std::vector<std::string> env_storage;
  for (char** e = environ; *e; ++e) {
    if (std::strncmp(*e, "QT_QPA_PLATFORM=", 16) != 0) env_storage.emplace_back(*e);
  }
  env_storage.emplace_back("QT_QPA_PLATFORM=offscreen");
  std::vector<char*> env, args;
  for (std::string& e : env_storage) env.push_back(e.data());
  env.push_back(nullptr);
  std::vector<std::string> argv_storage = argv;
  for (std::string& a : argv_storage) args.push_back(a.data());
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), env.data());
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  if (rc != 0) {
    ::close(fds[0]);
    SG_THROW("cannot start ", argv[0], ": ", std::strerror(rc));
  }
  ProcessResult result;
  std::string pending;
  char buffer[4096];
  ssize_t n;
  while ((n = ::read(fds[0], buffer, sizeof(buffer))) > 0 || (n < 0 && errno == EINTR)) {
    if (n < 0) continue;
    result.output.append(buffer, n);
    pending.append(buffer, n);
    size_t newline;
    while ((newline = pending.find('\n')) != std::string::npos) {
      on_line(pending.substr(0, newline));
      pending.erase(0, newline + 1);
    }
  }
  if (!pending.empty()) on_line(pending);
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

}  // namespace

void ColmapRunnerOptions::Check() const {
  SG_CHECK(error_tail_lines > 0, "colmap runner: error_tail_lines must be > 0");
}

void ColmapVerificationOptions::Check() const {
  SG_CHECK(max_num_trials > 0, "verification: max_num_trials must be > 0, got ", max_num_trials);
  SG_CHECK(min_inlier_ratio > 0 && min_inlier_ratio <= 1, "verification: min_inlier_ratio must be in (0, 1], got ",
           min_inlier_ratio);
  SG_CHECK(max_error > 0, "verification: max_error must be > 0 pixels, got ", max_error);
  SG_CHECK(min_num_inliers >= 1, "verification: min_num_inliers must be >= 1, got ", min_num_inliers);
}

ColmapVersion ParseColmapVersion(const std::string& help_text) {
  static const std::regex pattern(R"(COLMAP\s+(\d+)\.(\d+))");
  std::smatch match;
  SG_CHECK(std::regex_search(help_text, match, pattern), "cannot read the COLMAP version from its help text: '",
           help_text.substr(0, 120), "'");
  return {std::stoi(match[1]), std::stoi(match[2])};
}

std::map<std::string, double> ParseModelAnalyzerOutput(const std::string& text) {
  static const std::regex line_pattern(R"(([A-Za-z][A-Za-z ]*[A-Za-z]):\s*([-+0-9.eE]+)(px)?\s*$)");
  std::map<std::string, double> values;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::smatch match;
    if (std::regex_search(line, match, line_pattern)) values[match[1]] = std::stod(match[2]);
  }
  return values;
}

ColmapRunner::ColmapRunner(const ColmapRunnerOptions& options) : options_(options) {
  options_.Check();
  const std::string name = options.binary.empty() ? "colmap" : options.binary;
  binary_ = FindInPath(name);
  SG_CHECK(!binary_.empty(), "COLMAP binary '", name, "' not found",
           options.binary.empty() ? " in PATH (apt install colmap, or pass --colmap PATH)" : "");
  const ProcessResult help = RunProcess({binary_, "-h"}, [](const std::string&) {});
  version_ = ParseColmapVersion(help.output);
}

namespace {

// What a failure status says, in words. Only matching and extraction open an
// OpenGL context in 3.8 (use_gpu); any other abort is a failed COLMAP check,
// whose message is in the quoted last lines.
std::string FailureHint(const std::string& command, int status) {
  constexpr int kSignalBase = 128, kAbortStatus = kSignalBase + 6;
  const bool uses_gpu_option = command == "matches_importer" || command == "feature_extractor" ||
                               (command.size() > 8 && command.compare(command.size() - 8, 8, "_matcher") == 0);
  if (status == kAbortStatus && uses_gpu_option) {
    return " (3.8 aborts like this when it tries to open an OpenGL context; matching/verification need "
           "--SiftMatching.use_gpu 0)";
  }
  if (status == kAbortStatus) return " (COLMAP aborted: a failed internal check, see the last lines)";
  if (status > kSignalBase) return " (killed by signal " + std::to_string(status - kSignalBase) + ")";
  return "";
}

}  // namespace

std::string ColmapRunner::Run(const std::string& command,
                              const std::vector<std::pair<std::string, std::string>>& options) const {
  std::vector<std::string> argv = {binary_, command};
  for (const auto& [key, value] : options) {
    argv.push_back("--" + key);
    argv.push_back(value);
  }
  std::string command_line;
  for (const std::string& a : argv) command_line += (command_line.empty() ? "" : " ") + a;
  std::ofstream log;
  if (!options_.log_path.empty()) {
    log.open(options_.log_path, std::ios::app);
    SG_CHECK(log, options_.log_path, ": cannot open the COLMAP log for writing");
    log << "$ " << command_line << "\n";
  }
  std::deque<std::string> tail;
  const ProcessResult result = RunProcess(argv, [&](const std::string& line) {
    if (log) log << line << "\n";
    if (options_.echo) std::cerr << "  colmap| " << line << "\n";
    tail.push_back(line);
    if (tail.size() > options_.error_tail_lines) tail.pop_front();
  });
  if (result.status != 0) {
    std::string quoted;
    for (const std::string& line : tail) quoted += "\n  | " + line;
    const std::string hint = FailureHint(command, result.status);
    SG_THROW("colmap ", command, " failed with status ", result.status, hint, "\n  command: ", command_line,
             options_.log_path.empty() ? "" : "\n  log: " + options_.log_path, "\n  last lines:", quoted);
  }
  return result.output;
}

void ColmapRunner::VerifyMatches(const std::string& database, const std::string& pairs_file,
                                 const ColmapVerificationOptions& options) const {
  options.Check();
  const std::string prefix = VerificationPrefix();
  Run("matches_importer", {{"database_path", database},
                           {"match_list_path", pairs_file},
                           {"match_type", "pairs"},
                           {"SiftMatching.use_gpu", "0"},
                           {"SiftMatching.num_threads", std::to_string(options.num_threads)},
                           {prefix + "max_num_trials", std::to_string(options.max_num_trials)},
                           {prefix + "min_inlier_ratio", std::to_string(options.min_inlier_ratio)},
                           {prefix + "max_error", std::to_string(options.max_error)},
                           {prefix + "min_num_inliers", std::to_string(options.min_num_inliers)}});
}

void ColmapRunner::Map(const std::string& database, const std::string& image_dir, const std::string& output_dir,
                       const std::vector<std::pair<std::string, std::string>>& extra) const {
  std::vector<std::pair<std::string, std::string>> options = {
      {"database_path", database}, {"image_path", image_dir}, {"output_path", output_dir}};
  options.insert(options.end(), extra.begin(), extra.end());
  Run("mapper", options);
}

void ColmapRunner::TriangulatePoints(const std::string& database, const std::string& image_dir,
                                     const std::string& input_model, const std::string& output_model,
                                     const std::vector<std::pair<std::string, std::string>>& extra) const {
  std::vector<std::pair<std::string, std::string>> options = {{"database_path", database},
                                                              {"image_path", image_dir},
                                                              {"input_path", input_model},
                                                              {"output_path", output_model}};
  options.insert(options.end(), extra.begin(), extra.end());
  Run("point_triangulator", options);
}

DatabaseFormat DatabaseFormatForVersion(const ColmapVersion& version) {
  if (version.AtLeast(4, 0)) return DatabaseFormatForColmapVersion("4");
  if (version.AtLeast(3, 12)) return DatabaseFormatForColmapVersion("3.12");
  if (version.AtLeast(3, 10)) return DatabaseFormatForColmapVersion("3.10");
  if (version.AtLeast(3, 9)) return DatabaseFormatForColmapVersion("3.9");
  return DatabaseFormatForColmapVersion("3.8");
}

DatabaseFormat DatabaseFormatOfInstalledColmap(const std::string& binary) {
  try {
    ColmapRunnerOptions options;
    options.binary = binary;
    return DatabaseFormatForVersion(ColmapRunner(options).Version());
  } catch (const Error&) {
    return DatabaseFormatForColmapVersion("3.8");  // no COLMAP here: the layout most tools read
  }
}

}  // namespace sceneglue
