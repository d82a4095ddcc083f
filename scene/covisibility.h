// How much two registered images of a reconstruction see of each other:
// shared 3D points (tracks through other views count) and the overlap, the
// sparse stand-in for MegaDepth's depth-map overlap score.
#pragma once

#include <cstdint>
#include <vector>

#include "scene/reconstruction.h"

namespace sceneglue {

// Image pairs (by image id, id0 < id1) observing >= min_shared_points common
// 3D points, with that count, in id order. Needs min_shared_points >= 1.
struct CovisiblePair {
  uint32_t image_id0 = 0, image_id1 = 0;
  int num_shared_points = 0;
};
std::vector<CovisiblePair> FindCovisiblePairs(const Reconstruction& model, int min_shared_points);

// overlap(a -> b): the share of the 3D points image a observes that lie in
// front of image b and project inside it (frustum overlap; occlusion is not
// tested). The pair's overlap is the smaller of both directions, in [0, 1];
// 0 when either image observes no point.
struct ImageOverlap {
  double a_in_b = 0, b_in_a = 0;
  double Pair() const { return a_in_b < b_in_a ? a_in_b : b_in_a; }
};
ImageOverlap ComputeImageOverlap(const Reconstruction& model, const ModelImage& a, const ModelImage& b);

}  // namespace sceneglue
