// The verification step: two-view geometries for the matched pairs of a
// COLMAP database, by COLMAP's matches_importer or by our robust estimator.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "colmap_bridge/colmap_runner.h"
#include "pairs/pair_file.h"
#include "pipelines/option_vocabulary.h"

namespace sceneglue {

// The max error of the verification after keypoint refinement (`sfm
// --refine`, `colmap-match --refine`): refined keypoints agree to a fraction
// of a pixel, and the mapper then gets only the correspondences that do.
// Chosen on fountain-P11 and sacre_coeur (docs/RESULTS.md): fountain `sfm
// --refine` camera error 0.0080 (none) / 0.0071 (1 px) / 0.0065 (0.7 and
// 0.5 px) against COLMAP's 0.0070; sacre_coeur 0.389 / 0.321 / 0.295 px.
constexpr double kRefinedMaxErrorPx = 0.7;
// The trials of that re-verification: its input is the first verification's
// inliers, ~94% of which agree at the refined precision, so F is found in a
// few trials; what ran to the 20,000-trial cap was matches_importer's
// homography (its share of inliers at 0.7 px is low). fountain-P11 `sfm
// --refine`: 5.9 -> 1.5 s, 151,546 -> 151,522 inlier matches (one pair of
// 15 inliers dropped; docs/RESULTS.md).
constexpr int kRefinedMaxNumTrials = 2000;
// A pair that re-verification leaves with less than this share of its first
// inliers keeps the first geometry (its inliers now on the refined
// keypoints): the widest pairs' correct matches lie 0.5-1 px from their
// epipolar lines even refined, and at 0.7 px fountain-P11 lost 0000-0010
// (27 inliers -> none) and kept 19 of 44 / 23 of 62 of two more
// (docs/RESULTS.md, eleventh session).
constexpr double kRefinedKeepFirstBelowShare = 0.5;

struct VerifyOptions {
  std::string database;
  std::string pairs_file;                                   // the pairs (colmap matches_importer reads this file)
  VerificationMethod method = VerificationMethod::kColmap;  // colmap | ours | none (matches imported as inliers)
  ColmapVerificationOptions thresholds;                     // max error, trials, min inliers (also used by ours)
  bool use_essential = false;                               // ours: intrinsics are known, estimate E instead of F
  // Delete the pairs' two-view geometries first: a re-verification (after
  // keypoint refinement, at the refined keypoints' precision). Without it
  // matches_importer skips pairs it has verified before.
  bool replace_existing = false;
  // With replace_existing: a pair left with less than this share of its
  // previous inliers (none included) keeps its previous geometry (0: never).
  double keep_previous_below_share = 0;

  void Check() const;
};

struct VerifySummary {
  size_t pairs = 0;          // in the pair file
  size_t verified = 0;       // with at least thresholds.min_num_inliers inliers
  size_t inliers = 0;        // inlier matches over all pairs
  size_t kept_previous = 0;  // pairs whose previous geometry was kept (keep_previous_below_share)
};

// `colmap` runs matches_importer (method colmap; may be null otherwise).
VerifySummary RunVerify(const VerifyOptions& options, const ColmapRunner* colmap);

}  // namespace sceneglue
