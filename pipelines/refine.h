// `sceneglue refine`: keypoints of an HLoc features file refined across the
// tracks their matches form (refine/keypoint_refiner.h), written as a new
// features file (keypoints replaced, everything else copied).
#pragma once

#include <string>

#include "refine/keypoint_refiner.h"
#include "refine/track_graph.h"

namespace sceneglue {

struct RefineOptions {
  std::string features;  // features.h5 (HLoc layout)
  std::string matches;   // matches.h5 (raw or verified); not read when `database` is given
  // A COLMAP database of these features, matched and verified: the tracks come
  // from its inlier matches (the order match -> verify -> refine), and the
  // refined keypoints also replace its keypoints (the extracted ones kept in
  // it, restorable: RestoreDatabaseKeypoints).
  std::string database;
  std::string pairs;             // pairs to read (default: every pair of images that the matches file holds)
  std::string images;            // image root
  std::string out;               // refined features.h5
  double min_match_score = 0.0;  // matches scoring below this do not join tracks
  KeypointRefinementOptions refinement;

  void Check() const;
};

struct RefineSummary {
  size_t num_images = 0, num_pairs = 0;
  TrackGraphStats tracks;
  KeypointRefinementStats refinement;
  double seconds = 0;
};

RefineSummary RunRefine(const RefineOptions& options);

}  // namespace sceneglue
