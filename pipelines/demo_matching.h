// `sceneglue demo-matching` as a function.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sceneglue {

struct DemoMatchingOptions {
  uint64_t seed = 7;
  int max_keypoints = 1024;
  std::string weights;
  std::string precision = "auto";
  std::string save_dir;
  double ratio = 0.8;

  void Check() const;
};

void RunDemoMatching(const DemoMatchingOptions& options);

}  // namespace sceneglue
