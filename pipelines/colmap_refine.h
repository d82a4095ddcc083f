// Track-level keypoint refinement on a COLMAP database (`colmap-match
// --refine`, `sceneglue refine --database`): the verified inlier matches form
// the tracks, the images give the appearance (refine/keypoint_refiner.h), and
// the moved keypoints are written to a copy of the database (default) or, opt
// in, to the database itself with the extracted keypoints kept restorable
// (ColmapDatabase::SaveKeypointsOnce). Matches and two-view geometries stay as
// verified: the mapper triangulates the refined positions.
#pragma once

#include <cstddef>
#include <string>

#include "refine/keypoint_refiner.h"
#include "refine/track_graph.h"

namespace sceneglue {

struct ColmapRefineOptions {
  std::string database_path;  // matched and verified
  std::string image_path;     // the images the database names
  std::string output_path;    // the refined copy; default: <database without .db>.refined.db beside it
  bool in_place = false;      // refine database_path itself (the extracted keypoints saved in it)
  KeypointRefinementOptions refinement;

  void Check() const;
  std::string ResolvedOutputPath() const;  // where the refined keypoints go
};

struct ColmapRefineSummary {
  std::string database_path;  // the refined database
  size_t num_images = 0, num_pairs = 0;
  TrackGraphStats tracks;
  KeypointRefinementStats refinement;
  double seconds = 0;
};

ColmapRefineSummary RefineDatabaseKeypoints(const ColmapRefineOptions& options);

// Puts back the keypoints an in-place refinement replaced; returns the images restored (0: none saved).
size_t RestoreDatabaseKeypoints(const std::string& database_path);

}  // namespace sceneglue
