// `sceneglue localize` (HLoc localize_sfm) and `eval localization` as functions.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "geometry/rigid3d.h"
#include "pipelines/option_vocabulary.h"
#include "refine/keypoint_refiner.h"

namespace sceneglue {

struct LocalizeOptions {
  std::string reference, queries, pairs, features, features_ref, matches, out, log;
  PoseNameFormat names = PoseNameFormat::kBasename;
  double threshold = 12.0;
  bool covisibility_clustering = false;
  bool skip_failed = false;
  int threads = 0;
  // Refine each query's keypoints against the reference observations they
  // match before PnP (pipelines/query_refinement.h); `images`: the root the
  // query names are relative to, `images_ref` the reference names' (default: images).
  bool refine = false;
  std::string images, images_ref;
  KeypointRefinementOptions refinement;

  void Check() const;
};

struct LocalizeSummary {
  size_t queries = 0, localized = 0;
  size_t fallbacks = 0;                            // given the top retrieved image's pose (HLoc's policy)
  size_t skipped = 0;                              // omitted from the poses file
  size_t refined_keypoints = 0;                    // with refine: query keypoints moved
  std::map<std::string, Rigid3d> localized_poses;  // cam_from_world of each localized query, by name
};

struct EvalLocalizationOptions {
  std::string poses, gt, gt_model, align_model, thresholds = "aachen";

  void Check() const;
};

LocalizeSummary RunLocalize(const LocalizeOptions& o);
void RunEvalLocalization(const EvalLocalizationOptions& o);

}  // namespace sceneglue
