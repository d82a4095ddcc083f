// Runs the built `sceneglue` executable (path from SCENEGLUE_CLI_PATH) and
// captures its exit code and combined stdout + stderr.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace sceneglue::testing {

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs a shell command line, capturing stdout and stderr together.
inline CommandResult RunShell(const std::string& command) {
  CommandResult result;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

// `environment`: "VAR=value ..." prefixed to the command line.
inline CommandResult RunCli(const std::string& arguments, const std::string& environment = "") {
  return RunShell(environment + " " + SCENEGLUE_CLI_PATH + " " + arguments);
}

}  // namespace sceneglue::testing
