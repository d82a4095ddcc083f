// `sceneglue merge` as a function: worker outputs into one file.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace sceneglue {

struct MergeOptions {
  std::string out, pairs, images, image_list;
  int workers = 0;

  void Check() const;
};

void RunMerge(const MergeOptions& o);

}  // namespace sceneglue
