#include "scene/pixel_depth_index.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "util/error.h"

namespace sceneglue {

PixelDepthIndex::PixelDepthIndex(double cell_px) : cell_(cell_px) {
  SG_CHECK(cell_px > 0, "pixel depth index: the cell size must be > 0, got ", cell_px);
}

int64_t PixelDepthIndex::CellOf(double v) const { return static_cast<int64_t>(std::floor(v / cell_)); }

void PixelDepthIndex::Add(const Eigen::Vector2d& pixel, double depth) {
  cells_[Key(CellOf(pixel.x()), CellOf(pixel.y()))].push_back({pixel, depth});
  ++size_;
}

std::vector<double> PixelDepthIndex::DepthsNear(const Eigen::Vector2d& pixel, double radius) const {
  SG_CHECK(radius <= cell_, "pixel depth index: radius ", radius, " beyond the cell size ", cell_);
  std::vector<double> depths;
  const int64_t cx = CellOf(pixel.x()), cy = CellOf(pixel.y());
  for (int64_t y = cy - 1; y <= cy + 1; ++y) {
    for (int64_t x = cx - 1; x <= cx + 1; ++x) {
      const auto it = cells_.find(Key(x, y));
      if (it == cells_.end()) continue;
      for (const Sample& s : it->second) {
        if ((s.pixel - pixel).squaredNorm() <= radius * radius) depths.push_back(s.depth);
      }
    }
  }
  return depths;
}

double MedianOf(std::vector<double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

}  // namespace sceneglue
