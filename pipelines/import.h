// `sceneglue import` as a function: features.h5 / matches.h5 into a COLMAP database.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace sceneglue {

struct ImportStepOptions {
  std::string database, features, matches, pairs, camera_mode = "per-image", intrinsics, colmap_version, colmap;
  double min_match_score = 0;
  bool skip_verification = false;
  bool overwrite = false;
  bool only_new = false;

  void Check() const;
};

struct ImportSummary {
  size_t images_added = 0, cameras_added = 0, pairs_written = 0, matches_written = 0;
};

ImportSummary RunImport(const ImportStepOptions& o);

}  // namespace sceneglue
