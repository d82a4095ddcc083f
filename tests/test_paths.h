// Where tests find ../shared (fixtures, data) and scratch space.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

namespace sceneglue::testing {

// $SCENEGLUE_SHARED, else ../shared beside the source tree.
inline std::filesystem::path SharedDir() {
  if (const char* env = std::getenv("SCENEGLUE_SHARED")) return env;
  return std::filesystem::path(SCENEGLUE_SOURCE_DIR).parent_path() / "shared";
}

// $SCENEGLUE_FIXTURES, else shared/fixtures/sceneglue_reference.
inline std::filesystem::path FixturesDir() {
  if (const char* env = std::getenv("SCENEGLUE_FIXTURES")) return env;
  return SharedDir() / "fixtures" / "sceneglue_reference";
}

// A fresh, empty scratch folder for one test, private to this process so that
// concurrent test runs (two checkouts, ctest -j) never share files.
inline std::filesystem::path ScratchDir(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("sceneglue_test_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace sceneglue::testing
