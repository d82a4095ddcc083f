// A rendered scene for keypoint refinement tests: SIFT keypoints of view 0
// (the anchors), their exact projections into two more views perturbed by up
// to 2 px (test_refine.cc, test_colmap_refine.cc). `last_view_zoom` scales the
// last view's focal length (a scale change between the views; its keypoints'
// sizes scale alike, as a detector's would); `arc_degrees` is the arc the
// three cameras span around the scene, the anchor's view at one end.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "features/sift_extractor.h"
#include "refine/keypoint_refiner.h"
#include "refine/track_graph.h"
#include "scene/pixel_convention.h"
#include "synthetic/rendered_scene.h"

namespace sceneglue::testing {

constexpr int kViews = 3;
constexpr double kPerturbationPx = 2.0;

struct RefineScene {
  std::vector<cv::Mat> images;
  std::vector<ImageFeatures> truth, perturbed;  // per view, keypoint t belongs to track t
  std::vector<Track> tracks;
};

inline Eigen::Vector2d ProjectInto(const PinholeIntrinsics& in, const Rigid3d& cam_from_world, const Eigen::Vector3d& x,
                                   double* depth) {
  const Eigen::Vector3d p = cam_from_world * x;
  *depth = p.z();
  return FromColmapPixel({in.fx * p.x() / p.z() + in.cx, in.fy * p.y() / p.z() + in.cy});
}

inline RefineScene MakeRefineScene(uint64_t seed, double last_view_zoom = 1.0, double arc_degrees = 12.0) {
  const SyntheticScene scene = MakeBlocksScene(BlocksSceneOptions{}, seed);
  const PinholeIntrinsics in;
  std::vector<PinholeIntrinsics> view_in(kViews, in);
  view_in.back().fx *= last_view_zoom;
  view_in.back().fy *= last_view_zoom;
  const std::vector<Rigid3d> cams = OrbitCameras(scene, kViews, 9.0, 2.5, arc_degrees, 0.0, 0.2);
  RefineScene s;
  for (int v = 0; v < kViews; ++v) s.images.push_back(RenderView(scene, view_in[v], cams[v]).image);
  SiftOptions sift;
  sift.resize_max = 0;
  sift.max_keypoints = 400;
  const ImageFeatures detected = SiftExtractor(sift).Extract(s.images[0]);
  s.truth.resize(kViews);
  for (ImageFeatures& f : s.truth) {
    f.width = in.width;
    f.height = in.height;
    f.descriptor_dim = 0;
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(0, 2 * M_PI), radius(0, 1);
  for (size_t k = 0; k < detected.Size(); ++k) {
    const Eigen::Vector2d p0(detected.keypoints[2 * k], detected.keypoints[2 * k + 1]);
    const double d0 = SurfaceDepths(scene, in, cams[0], {ToColmapPixel(p0)})[0];
    if (!std::isfinite(d0)) continue;
    // Only keypoints on one surface: at a depth edge the blob's appearance
    // changes with parallax and "the true projection" is not defined.
    std::vector<Eigen::Vector2d> ring;
    const double r = std::max(4.0, 2.5 * detected.scales[k]);
    for (int a = 0; a < 8; ++a)
      ring.push_back(ToColmapPixel(p0 + r * Eigen::Vector2d(std::cos(a * M_PI / 4), std::sin(a * M_PI / 4))));
    bool one_surface = true;
    for (double d : SurfaceDepths(scene, in, cams[0], ring)) one_surface = one_surface && std::abs(d - d0) < 0.05 * d0;
    if (!one_surface) continue;
    const Eigen::Vector2d n((ToColmapPixel(p0).x() - in.cx) / in.fx, (ToColmapPixel(p0).y() - in.cy) / in.fy);
    const Eigen::Vector3d x = cams[0].Inverse() * Eigen::Vector3d(n.x() * d0, n.y() * d0, d0);
    std::vector<Eigen::Vector2d> at(kViews);
    bool visible = true;
    for (int v = 0; v < kViews && visible; ++v) {
      double depth;
      at[v] = ProjectInto(view_in[v], cams[v], x, &depth);
      const double surface = SurfaceDepths(scene, view_in[v], cams[v], {ToColmapPixel(at[v])})[0];
      visible = at[v].x() > 12 && at[v].y() > 12 && at[v].x() < in.width - 13 && at[v].y() < in.height - 13 &&
                std::isfinite(surface) && std::abs(surface - depth) < 0.01 * depth;
    }
    if (!visible) continue;
    Track track;
    for (int v = 0; v < kViews; ++v) {
      ImageFeatures& f = s.truth[v];
      track.observations.push_back({v, static_cast<int>(f.Size()), kViews - 1});
      f.keypoints.push_back(static_cast<float>(at[v].x()));
      f.keypoints.push_back(static_cast<float>(at[v].y()));
      f.scores.push_back(v == 0 ? 1.0f : 0.5f);  // view 0 is the anchor
      f.scales.push_back(detected.scales[k] * static_cast<float>(view_in[v].fx / in.fx));
      f.orientations.push_back(detected.orientations[k]);
    }
    s.tracks.push_back(track);
  }
  s.perturbed = s.truth;
  for (int v = 1; v < kViews; ++v) {
    for (size_t k = 0; k < s.perturbed[v].Size(); ++k) {
      const double a = angle(rng), r = kPerturbationPx * std::sqrt(radius(rng));
      s.perturbed[v].keypoints[2 * k] += static_cast<float>(r * std::cos(a));
      s.perturbed[v].keypoints[2 * k + 1] += static_cast<float>(r * std::sin(a));
    }
  }
  return s;
}

inline std::vector<double> Errors(const RefineScene& s, const std::vector<ImageFeatures>& refined) {
  std::vector<double> e;
  for (int v = 1; v < kViews; ++v) {
    for (size_t k = 0; k < refined[v].Size(); ++k) {
      e.push_back(std::hypot(refined[v].keypoints[2 * k] - s.truth[v].keypoints[2 * k],
                             refined[v].keypoints[2 * k + 1] - s.truth[v].keypoints[2 * k + 1]));
    }
  }
  return e;
}

inline double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

}  // namespace sceneglue::testing
