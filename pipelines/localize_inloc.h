// `sceneglue localize-inloc` as a function.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "pipelines/option_vocabulary.h"

namespace sceneglue {

// HLoc's InLoc query camera: an iPhone 7 (28 mm equivalent) at 4032 px width.
constexpr double kInlocQueryFocal = 4032.0 * 28.0 / 36.0;

struct LocalizeInlocOptions {
  std::string dataset, pairs, features, matches, out;
  double threshold = 48.0;
  int skip_matches = 20;
  double query_focal = kInlocQueryFocal;
  PoseNameFormat names = PoseNameFormat::kBasename;  // basename | full

  void Check() const;
};

struct LocalizeInlocSummary {
  size_t queries = 0, localized = 0;
};

LocalizeInlocSummary RunLocalizeInloc(const LocalizeInlocOptions& o);

}  // namespace sceneglue
