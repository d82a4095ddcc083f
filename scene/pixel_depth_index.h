// Pixels with known depth (an image's observed 3D points), bucketed on a
// uniform grid so that the depths near a pixel are found in constant time:
// the sparse depth map of an image.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace sceneglue {

class PixelDepthIndex {
 public:
  // cell_px > 0: the largest radius DepthsNear is asked for.
  explicit PixelDepthIndex(double cell_px);

  void Add(const Eigen::Vector2d& pixel, double depth);
  size_t Size() const { return size_; }

  // Depths of the samples within `radius` (<= the cell size) of `pixel`, in
  // no particular order.
  std::vector<double> DepthsNear(const Eigen::Vector2d& pixel, double radius) const;

 private:
  struct Sample {
    Eigen::Vector2d pixel;
    double depth;
  };
  int64_t Key(int64_t cx, int64_t cy) const { return cx * 2654435761LL ^ cy; }
  int64_t CellOf(double v) const;
  double cell_;
  size_t size_ = 0;
  std::unordered_map<int64_t, std::vector<Sample>> cells_;
};

// The median of `values` as one of them (the upper middle value for an even
// count: a depth some point has, unlike util/statistics.h's Median, which
// averages the two); NaN when empty.
double MedianOf(std::vector<double> values);

}  // namespace sceneglue
