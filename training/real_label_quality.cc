#include "training/real_label_quality.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "eval/homography_ground_truth.h"
#include "features/keypoint_budget.h"
#include "matcher/nn_matcher.h"
#include "scene/pixel_convention.h"
#include "util/error.h"

namespace sceneglue {
namespace {

struct GtEpipolar {
  Eigen::Matrix3d essential;  // x1n^T E x0n = 0 (normalised coordinates)
  double focal0 = 1, focal1 = 1;
  double px_per_canonical0 = 1, px_per_canonical1 = 1;
};

Eigen::Vector3d Normalized(const Camera& camera, const ImageFeatures& f, int i) {
  const Eigen::Vector2d xy(f.keypoints[2 * static_cast<size_t>(i)], f.keypoints[2 * static_cast<size_t>(i) + 1]);
  const Eigen::Vector2d n = ImageToNormalized(camera, ToColmapPixel(xy));
  return {n.x(), n.y(), 1.0};
}

// The larger of the two point-to-epipolar-line distances, in canonical pixels.
double EpipolarErrorCanonical(const GtEpipolar& g, const Eigen::Vector3d& x0, const Eigen::Vector3d& x1) {
  const Eigen::Vector3d line1 = g.essential * x0;
  const Eigen::Vector3d line0 = g.essential.transpose() * x1;
  const double residual = std::abs(x1.dot(line1));
  const double d1 = residual / std::max(1e-12, line1.head<2>().norm()) * g.focal1 / g.px_per_canonical1;
  const double d0 = residual / std::max(1e-12, line0.head<2>().norm()) * g.focal0 / g.px_per_canonical0;
  return std::max(d0, d1);
}

}  // namespace

void RealLabelQualityOptions::Check() const {
  SG_CHECK(epipolar_threshold_px > 0, "label quality: the epipolar threshold must be > 0");
  SG_CHECK(ratio > 0 && ratio <= 1, "label quality: the ratio must lie in (0, 1]");
}

RealLabelQuality& RealLabelQuality::operator+=(const RealLabelQuality& o) {
  num_matches += o.num_matches;
  num_matches_confirmed += o.num_matches_confirmed;
  num_unmatched += o.num_unmatched;
  num_unmatched_contradicted += o.num_unmatched_contradicted;
  num_ignored += o.num_ignored;
  num_consistent += o.num_consistent;
  num_consistent_labelled += o.num_consistent_labelled;
  return *this;
}

RealLabelQuality EvaluateRealPairLabels(const RealPairLabels& labels, const RealPairView& view0,
                                        const RealPairView& view1, const GtCameraView& gt0, const GtCameraView& gt1,
                                        double canonical_long_side, const RealLabelQualityOptions& options) {
  options.Check();
  SG_CHECK(gt0.camera && gt1.camera, "label quality: missing GT camera for ", labels.name0, " ", labels.name1);
  const Rigid3d cam1_from_cam0 = gt1.cam_from_world * gt0.cam_from_world.Inverse();
  GtEpipolar g;
  g.essential = CrossProductMatrix(cam1_from_cam0.translation) * cam1_from_cam0.rotation.toRotationMatrix();
  g.focal0 = MeanFocalLength(*gt0.camera);
  g.focal1 = MeanFocalLength(*gt1.camera);
  g.px_per_canonical0 = static_cast<double>(std::max(gt0.camera->width, gt0.camera->height)) / canonical_long_side;
  g.px_per_canonical1 = static_cast<double>(std::max(gt1.camera->width, gt1.camera->height)) / canonical_long_side;

  const ImageFeatures& f0 = *view0.features;
  const ImageFeatures& f1 = *view1.features;
  std::vector<Eigen::Vector3d> x0, x1;
  for (int i : labels.keypoints0) x0.push_back(Normalized(*gt0.camera, f0, i));
  for (int j : labels.keypoints1) x1.push_back(Normalized(*gt1.camera, f1, j));

  // nn + ratio between the kept keypoints: the confident partners.
  auto kept = [](const std::vector<int>& order, size_t full) {
    KeptKeypoints k;
    k.indices.assign(order.begin(), order.end());
    k.full_size = full;
    return k;
  };
  NearestNeighborOptions nn;
  nn.mutual_check = true;
  nn.ratio_threshold = options.ratio;
  const PairMatches confident = MatchNearestNeighbor(SubsetFeatures(f0, kept(labels.keypoints0, f0.Size())),
                                                     SubsetFeatures(f1, kept(labels.keypoints1, f1.Size())), nn);
  std::vector<int32_t> confident1(labels.keypoints1.size(), -1);
  for (size_t k = 0; k < confident.matches0.size(); ++k) {
    if (confident.matches0[k] >= 0) confident1[confident.matches0[k]] = static_cast<int32_t>(k);
  }

  RealLabelQuality q;
  for (size_t k = 0; k < labels.matches0.size(); ++k) {
    const int32_t m = labels.matches0[k];
    const int32_t c = confident.matches0[k];
    if (c >= 0 && EpipolarErrorCanonical(g, x0[k], x1[c]) <= options.epipolar_threshold_px) {
      ++q.num_consistent;
      if (m == c) ++q.num_consistent_labelled;
    }
    if (m >= 0) {
      ++q.num_matches;
      if (EpipolarErrorCanonical(g, x0[k], x1[m]) <= options.epipolar_threshold_px) ++q.num_matches_confirmed;
    } else if (m == kGtUnmatched) {
      ++q.num_unmatched;
      if (c >= 0 && EpipolarErrorCanonical(g, x0[k], x1[c]) <= options.epipolar_threshold_px) {
        ++q.num_unmatched_contradicted;
      }
    } else {
      ++q.num_ignored;
    }
  }
  for (size_t k = 0; k < labels.matches1.size(); ++k) {
    const int32_t m = labels.matches1[k];
    if (m == kGtUnmatched) {
      ++q.num_unmatched;
      const int32_t c = confident1[k];
      if (c >= 0 && EpipolarErrorCanonical(g, x0[c], x1[k]) <= options.epipolar_threshold_px) {
        ++q.num_unmatched_contradicted;
      }
    } else if (m == kGtIgnored) {
      ++q.num_ignored;
    }
  }
  return q;
}

}  // namespace sceneglue
