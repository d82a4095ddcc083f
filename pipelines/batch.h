// `sceneglue batch` as a function: sfm over many scenes, one summary table.
#pragma once

#include <cstddef>
#include <string>
#include <vector>
#include "pipelines/sfm.h"

namespace sceneglue {

struct BatchOptions {
  std::string scenes, out;
  SfmOptions sfm;  // images and out come from each scene's line

  void Check() const;
};

struct BatchSummary {
  size_t scenes = 0;
  std::string csv_path, markdown_path;
};

// Throws after every scene ran when any failed (the table names them).
BatchSummary RunBatch(const BatchOptions& o);

}  // namespace sceneglue
