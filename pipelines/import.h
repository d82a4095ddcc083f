// `sceneglue import` as a function: features.h5 / matches.h5 into a COLMAP database.
#include "pipelines/option_vocabulary.h"
#pragma once
#include "pipelines/option_vocabulary.h"

#include <cstddef>
#include <string>
#include <vector>
#include "pipelines/option_vocabulary.h"

#include "pipelines/option_vocabulary.h"
namespace sceneglue {
#include "pipelines/option_vocabulary.h"

#include "pipelines/option_vocabulary.h"
struct ImportStepOptions {
#include "pipelines/option_vocabulary.h"
  std::string database, features, matches, pairs, intrinsics, colmap_version, colmap;
#include "pipelines/option_vocabulary.h"
  CameraMode camera_mode = CameraMode::kPerImage;
#include "pipelines/option_vocabulary.h"
  double min_match_score = 0;
#include "pipelines/option_vocabulary.h"
  bool skip_verification = false;
#include "pipelines/option_vocabulary.h"
  bool overwrite = false;
#include "pipelines/option_vocabulary.h"
  bool only_new = false;
#include "pipelines/option_vocabulary.h"

#include "pipelines/option_vocabulary.h"
  void Check() const;
#include "pipelines/option_vocabulary.h"
};
#include "pipelines/option_vocabulary.h"

#include "pipelines/option_vocabulary.h"
struct ImportSummary {
#include "pipelines/option_vocabulary.h"
  size_t images_added = 0, cameras_added = 0, pairs_written = 0, matches_written = 0;
#include "pipelines/option_vocabulary.h"
};
#include "pipelines/option_vocabulary.h"

#include "pipelines/option_vocabulary.h"
ImportSummary RunImport(const ImportStepOptions& o);
#include "pipelines/option_vocabulary.h"

#include "pipelines/option_vocabulary.h"
}  // namespace sceneglue
#include "pipelines/option_vocabulary.h"
