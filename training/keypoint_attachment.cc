#include "training/keypoint_attachment.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "scene/pixel_convention.h"
#include "util/error.h"

namespace sceneglue {

AttachedModelImage AttachModelPoints(const ModelImage& image, const ImageFeatures& features, double radius_px) {
  SG_CHECK(radius_px > 0, "attach model points: the radius must be > 0, got ", radius_px, " (image ", image.name, ")");
  SG_CHECK(image.points2D.size() == image.point3D_ids.size(), "attach model points: image ", image.name, " has ",
           image.points2D.size(), " points2D but ", image.point3D_ids.size(), " point3D ids");
  AttachedModelImage out;
  out.image = image;
  const size_t n = features.Size();
  out.image.points2D.resize(n);
  out.image.point3D_ids.assign(n, kInvalidPoint3DId);
  for (size_t k = 0; k < n; ++k) {
    out.image.points2D[k] = ToColmapPixel({features.keypoints[2 * k], features.keypoints[2 * k + 1]});
  }
  // Candidate (distance, observation, keypoint) within the radius; a uniform
  // grid of cells of the radius keeps it linear in the point counts.
  std::vector<std::tuple<double, size_t, size_t>> candidates;
  const double cell = radius_px;
  std::vector<std::vector<size_t>> grid;
  long columns = 0, rows = 0;
  double min_x = 0, min_y = 0;
  if (n > 0) {
    double max_x = out.image.points2D[0].x(), max_y = out.image.points2D[0].y();
    min_x = max_x, min_y = max_y;
    for (const Eigen::Vector2d& p : out.image.points2D) {
      min_x = std::min(min_x, p.x()), min_y = std::min(min_y, p.y());
      max_x = std::max(max_x, p.x()), max_y = std::max(max_y, p.y());
    }
    columns = static_cast<long>((max_x - min_x) / cell) + 1;
    rows = static_cast<long>((max_y - min_y) / cell) + 1;
    grid.resize(static_cast<size_t>(columns * rows));
    for (size_t k = 0; k < n; ++k) {
      const long cx = static_cast<long>((out.image.points2D[k].x() - min_x) / cell);
      const long cy = static_cast<long>((out.image.points2D[k].y() - min_y) / cell);
      grid[static_cast<size_t>(cy * columns + cx)].push_back(k);
    }
  }
  for (size_t o = 0; o < image.points2D.size(); ++o) {
    if (image.point3D_ids[o] == kInvalidPoint3DId) continue;
    ++out.num_observed;
    if (n == 0) continue;
    const Eigen::Vector2d& p = image.points2D[o];
    const long cx = static_cast<long>(std::floor((p.x() - min_x) / cell));
    const long cy = static_cast<long>(std::floor((p.y() - min_y) / cell));
    for (long y = std::max(0L, cy - 1); y <= std::min(rows - 1, cy + 1); ++y) {
      for (long x = std::max(0L, cx - 1); x <= std::min(columns - 1, cx + 1); ++x) {
        for (size_t k : grid[static_cast<size_t>(y * columns + x)]) {
          const double d = (out.image.points2D[k] - p).norm();
          if (d <= radius_px) candidates.emplace_back(d, o, k);
        }
      }
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<uint8_t> observation_used(image.points2D.size(), 0);
  for (const auto& [d, o, k] : candidates) {
    if (observation_used[o] || out.image.point3D_ids[k] != kInvalidPoint3DId) continue;
    observation_used[o] = 1;
    out.image.point3D_ids[k] = image.point3D_ids[o];
    ++out.num_attached;
  }
  return out;
}

}  // namespace sceneglue
