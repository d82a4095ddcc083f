// `sceneglue viz` as a function.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace sceneglue {

struct VizOptions {
  std::string images, features, matches, pair, out;
  bool visibility = false;

  void Check() const;
};

void RunViz(const VizOptions& o);

}  // namespace sceneglue
