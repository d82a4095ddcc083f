// `sceneglue bench refine`: keypoint refinement's cost per image and its
// memory on a synthetic image sequence of any length (issue #27: a
// 10,000-image track set must cost per image what a 1,000-image one does,
// within 2 GB). The camera pans over a procedural texture; every world point
// is seen in `track_length` consecutive images, its first observation exact
// (the anchor), the others perturbed; images are rendered when the refiner
// loads them, so only the refiner's own memory grows with the sequence.
#pragma once

#include <cstdint>

#include "refine/keypoint_refiner.h"

namespace sceneglue {

struct BenchRefineOptions {
  int images = 1000;
  int points_per_image = 40;  // world points whose track starts in each image
  int track_length = 5;       // consecutive images that see each point
  int width = 640, height = 480;
  int pan_px = 8;                // camera motion between images
  double perturbation_px = 1.5;  // uniform in [-p, p] per coordinate, non-anchor observations
  int threads = 0;
  uint64_t seed = 1;

  void Check() const;
};

struct BenchRefineSummary {
  size_t num_images = 0, num_tracks = 0, num_observations = 0;
  double seconds = 0;                                            // RefineKeypoints, rendering excluded
  double render_seconds = 0;                                     // the loader's rendering of the images
  double peak_rss_mb = 0;                                        // of the process, at the end
  double median_error_before_px = 0, median_error_after_px = 0;  // non-anchor observations vs the truth
  KeypointRefinementStats refinement;
};

BenchRefineSummary RunBenchRefine(const BenchRefineOptions& options);

}  // namespace sceneglue
