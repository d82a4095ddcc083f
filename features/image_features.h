// Keypoints and descriptors of one image, independent of the extractor.
//
// Pixel convention: keypoint (x, y) in pixels of the ORIGINAL image with pixel
// centres at integers (the top-left pixel's centre is (0, 0)), as in HLoc.
// COLMAP's convention (centre at +0.5) is applied only in colmap_bridge/.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace sceneglue {

struct ImageFeatures {
  std::vector<float> keypoints;     // [N x 2] (x, y), row-major
  std::vector<float> scores;        // [N] detection score in (0, 1]
  std::vector<float> scales;        // [N] detector scale in pixels (empty if unknown)
  std::vector<float> orientations;  // [N] radians (empty if unknown)
  std::vector<float> descriptors;   // [N x D], row-major
  int descriptor_dim = 0;
  int width = 0;  // original image size
  int height = 0;

  size_t Size() const { return scores.size(); }
  // Throws Error naming `what` when the arrays do not agree in size.
  void Check(const std::string& what) const;
};

// One pair's matches from image 0 to image 1.
struct PairMatches {
  std::vector<int32_t> matches0;   // [N0] index into image 1, or -1
  std::vector<float> scores0;      // [N0] matching confidence
  std::vector<float> visibility0;  // [N0] SceneGlue only: P(visible in image 1)
  std::vector<float> visibility1;  // [N1]
  // SceneGlue visibility pruning: keypoints that left after the first blocks (0: dense).
  size_t num_pruned0 = 0;
  size_t num_pruned1 = 0;

  size_t NumMatches() const;
};

}  // namespace sceneglue
