// The one place the project's pixel convention meets COLMAP's.
//
// Project (and HLoc): the top-left pixel's centre is (0, 0).
// COLMAP: the top-left pixel's centre is (0.5, 0.5).
#pragma once

#include <Eigen/Core>

namespace sceneglue {

constexpr double kColmapPixelOffset = 0.5;

inline Eigen::Vector2d ToColmapPixel(const Eigen::Vector2d& xy) {
  return xy + Eigen::Vector2d::Constant(kColmapPixelOffset);
}
inline Eigen::Vector2d FromColmapPixel(const Eigen::Vector2d& xy) {
  return xy - Eigen::Vector2d::Constant(kColmapPixelOffset);
}

}  // namespace sceneglue
