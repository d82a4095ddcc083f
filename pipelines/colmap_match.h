// `sceneglue colmap-match` as a function: match the features of a COLMAP database, then verify.
#pragma once

#include <cstddef>
#include <string>
#include <vector>
#include "colmap_bridge/colmap_features.h"
#include "pipelines/colmap_refine.h"
#include "pipelines/match.h"
#include "pipelines/option_vocabulary.h"
#include "pipelines/verify.h"

namespace sceneglue {

struct ColmapMatchOptions {
  std::string database_path;
  bool exhaustive = false;
  bool sequential = false;
  int overlap = 10;
  bool quadratic_overlap = false;
  std::string match_list;
  // matcher, weights, precision, ratio; nn: COLMAP's SIFT matching ratio 0.8
  // (the mutual check is always on), the default of the CLI and Python alike;
  // SceneGlue: the adaptive keypoints (MatchOptions::UseAdaptiveKeypoints).
  MatchOptions match = [] {
    MatchOptions m;
    m.ratio = 0.8;
    m.UseAdaptiveKeypoints();
    return m;
  }();
  VerificationMethod verification = VerificationMethod::kAuto;  // colmap for 3.8 files, ours for newer layouts
  std::string colmap;
  bool overwrite = false;
  size_t batch_size = 32;  // pairs per transaction
  float keypoint_score = kDefaultColmapKeypointScore;
  std::string worker;     // K/N or auto: match this share into a worker file, do not touch the database
  int merge_workers = 0;  // > 0: write the N workers' matches into the database (the single writer), then verify
  // After verification: refine the keypoints across the verified tracks
  // (pipelines/colmap_refine.h) into a copy of the database (refine.output_path,
  // default <db>.refined.db) or, with refine.in_place, the database itself.
  bool refine = false;
  ColmapRefineOptions refinement;  // its database_path is database_path
  // With refine: the refined database's matches verified again on the refined
  // keypoints at this max error (pixels; 0: keep the first verification's).
  double refined_max_error = kRefinedMaxErrorPx;
  bool restore_keypoints = false;  // only put back the keypoints an in-place refinement replaced

  void Check() const;
};

struct ColmapMatchSummary {
  size_t pairs = 0;              // selected
  size_t pairs_matched = 0;      // by this run (a worker: its share)
  size_t matches = 0;            // written to the database by this run
  size_t verified = 0;           // pairs with a verified geometry (0 for a worker)
  std::string refined_database;  // with refine: the database to map
};

ColmapMatchSummary RunColmapMatch(const ColmapMatchOptions& options);

}  // namespace sceneglue
