#include "scene/covisibility.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "scene/pixel_depth_index.h"
#include "util/error.h"

namespace sceneglue {
namespace {

constexpr double kMinCameraDepth = 1e-9;  // points at or behind this depth do not project

// The depths of `image`'s observed points at their projections (COLMAP pixels).
PixelDepthIndex SparseDepth(const Reconstruction& model, const ModelImage& image, double radius) {
  const Camera& camera = model.cameras.at(image.camera_id);
  PixelDepthIndex index(radius);
  for (uint64_t id : image.point3D_ids) {
    if (id == kInvalidPoint3DId) continue;
    const auto it = model.points3D.find(id);
    if (it == model.points3D.end()) continue;
    const Eigen::Vector3d x = image.cam_from_world * it->second.xyz;
    if (x.z() > kMinCameraDepth) index.Add(ProjectToImage(camera, x), x.z());
  }
  return index;
}

// Share of `from`'s observed points that `to` sees (COLMAP pixels: the image
// spans [0, width] x [0, height]).
double ShareSeen(const Reconstruction& model, const ModelImage& from, const ModelImage& to,
                 const ImageOverlapOptions& o) {
  const Camera& camera = model.cameras.at(to.camera_id);
  const double radius = o.visibility_radius * std::max(camera.width, camera.height);
  const PixelDepthIndex depth = SparseDepth(model, to, radius);
  size_t observed = 0, seen = 0;
  for (uint64_t id : from.point3D_ids) {
    if (id == kInvalidPoint3DId) continue;
    const auto it = model.points3D.find(id);
    if (it == model.points3D.end()) continue;
    ++observed;
    const Eigen::Vector3d in_to = to.cam_from_world * it->second.xyz;
    if (in_to.z() <= kMinCameraDepth) continue;
    const Eigen::Vector2d p = ProjectToImage(camera, in_to);
    if (!(p.x() >= 0 && p.y() >= 0 && p.x() <= camera.width && p.y() <= camera.height)) continue;
    const double surface = MedianOf(depth.DepthsNear(p, radius));
    if (!std::isnan(surface) && in_to.z() <= surface * (1 + o.depth_tolerance)) ++seen;
  }
  return observed ? static_cast<double>(seen) / observed : 0.0;
}

}  // namespace

std::vector<CovisiblePair> FindCovisiblePairs(const Reconstruction& model, int min_shared_points) {
  SG_CHECK(min_shared_points >= 1, "covisible pairs: the minimum of shared points must be >= 1, got ",
           min_shared_points);
  std::map<std::pair<uint32_t, uint32_t>, int> shared;
  for (const auto& [id, point] : model.points3D) {
    std::vector<uint32_t> images;
    for (const TrackElement& e : point.track) images.push_back(e.image_id);
    std::sort(images.begin(), images.end());
    images.erase(std::unique(images.begin(), images.end()), images.end());
    for (size_t a = 0; a < images.size(); ++a) {
      for (size_t b = a + 1; b < images.size(); ++b) ++shared[{images[a], images[b]}];
    }
  }
  std::vector<CovisiblePair> pairs;
  for (const auto& [key, count] : shared) {
    if (count >= min_shared_points) pairs.push_back({key.first, key.second, count});
  }
  return pairs;
}

ImageOverlap ComputeImageOverlap(const Reconstruction& model, const ModelImage& a, const ModelImage& b,
                                 const ImageOverlapOptions& options) {
  SG_CHECK(model.cameras.count(a.camera_id) && model.cameras.count(b.camera_id), "image overlap: image ", a.name,
           " or ", b.name, " names a camera the model lacks");
  SG_CHECK(options.visibility_radius > 0 && options.depth_tolerance >= 0,
           "image overlap: the visibility radius must be > 0 and the depth tolerance >= 0");
  return {ShareSeen(model, a, b, options), ShareSeen(model, b, a, options)};
}

}  // namespace sceneglue
