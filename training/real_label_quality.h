// How far ground-truth cameras confirm the labels of real training pairs
// (training/real_pair_labels.h), e.g. fountain-P11's Strecha cameras against
// labels from our own nn + ratio reconstruction. Torch-free.
//   match labels: confirmed when the GT epipolar geometry puts both keypoints
//     within the threshold of each other's epipolar line;
//   unmatched labels: contradicted when some kept keypoint of the other image
//     is a mutual nearest neighbour passing the ratio test and lies on the GT
//     epipolar line (a confident, geometrically consistent partner);
//   recall: of those confident, GT-consistent correspondences (mutual nearest
//     neighbours passing the ratio test, on each other's GT epipolar lines),
//     the share labelled as that match (a lower bound's stand-in: it counts
//     only what nn + ratio finds between the kept keypoints).
#pragma once

#include <cstddef>

#include "scene/reconstruction.h"
#include "training/real_pair_labels.h"

namespace sceneglue {

struct RealLabelQualityOptions {
  double epipolar_threshold_px = 3.0;  // canonical pixels, as the labels' own thresholds
  double ratio = 0.8;                  // the contradicting partner's Lowe ratio

  void Check() const;
};

struct RealLabelQuality {
  size_t num_matches = 0, num_matches_confirmed = 0;
  size_t num_unmatched = 0, num_unmatched_contradicted = 0;
  size_t num_ignored = 0;
  size_t num_consistent = 0, num_consistent_labelled = 0;  // the recall's counts (image 0's side)

  double MatchPrecision() const { return num_matches ? double(num_matches_confirmed) / num_matches : 0.0; }
  double UnmatchedContradictedShare() const {
    return num_unmatched ? double(num_unmatched_contradicted) / num_unmatched : 0.0;
  }
  double MatchRecall() const { return num_consistent ? double(num_consistent_labelled) / num_consistent : 0.0; }
  RealLabelQuality& operator+=(const RealLabelQuality& o);
};

// A view's GT camera and pose (the same image as in `labels`).
struct GtCameraView {
  const Camera* camera = nullptr;
  Rigid3d cam_from_world;
};

// Both directions of the pair (unmatched labels of image 0 and of image 1).
RealLabelQuality EvaluateRealPairLabels(const RealPairLabels& labels, const RealPairView& view0,
                                        const RealPairView& view1, const GtCameraView& gt0, const GtCameraView& gt1,
                                        double canonical_long_side, const RealLabelQualityOptions& options);

}  // namespace sceneglue
