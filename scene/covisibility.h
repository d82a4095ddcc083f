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

// overlap(a -> b): the share of the 3D points image a observes that image b
// sees: in front of b, projecting inside it, and not behind the surface b
// observes there (b's sparse depth: the median depth of b's own points within
// visibility_radius of the projection; a point more than depth_tolerance
// behind it is occluded, and with no point of b nearby it is not counted as
// seen). The sparse stand-in for MegaDepth's depth-map overlap. The pair's
// overlap is the smaller of both directions, in [0, 1]; 0 when either image
// observes no point.
struct ImageOverlap {
  double a_in_b = 0, b_in_a = 0;
  double Pair() const { return a_in_b < b_in_a ? a_in_b : b_in_a; }
};
struct ImageOverlapOptions {
  double visibility_radius = 0.03;  // share of the image's long side
  double depth_tolerance = 0.1;     // relative
};
ImageOverlap ComputeImageOverlap(const Reconstruction& model, const ModelImage& a, const ModelImage& b,
                                 const ImageOverlapOptions& options = {});

}  // namespace sceneglue
