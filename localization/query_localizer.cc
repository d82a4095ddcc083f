#include "localization/query_localizer.h"

#include <algorithm>
#include <map>
#include <set>

#include "scene/pixel_convention.h"
#include "util/error.h"

namespace sceneglue {

QueryLocalizer::QueryLocalizer(const Reconstruction& reference, const LocalizerOptions& options)
    : reference_(reference), options_(options) {
  options_.Check();
  for (const auto& [id, image] : reference.images) ids_by_name_[image.name] = id;
}

const ModelImage* QueryLocalizer::FindImage(const std::string& name) const {
  const auto it = ids_by_name_.find(name);
  return it == ids_by_name_.end() ? nullptr : &reference_.images.at(it->second);
}

QueryCorrespondences QueryLocalizer::Correspondences(const ImageFeatures& query,
                                                     const std::vector<RetrievedMatches>& retrieved,
                                                     const std::vector<uint32_t>& only_images) const {
  QueryCorrespondences out;
  std::map<size_t, std::set<uint64_t>> points_of_keypoint;  // distinct 3D points per query keypoint
  for (const RetrievedMatches& r : retrieved) {
    const ModelImage* image = FindImage(r.reference_name);
    if (!image) continue;
    if (!only_images.empty() &&
        std::find(only_images.begin(), only_images.end(), image->image_id) == only_images.end()) {
      continue;
    }
    SG_CHECK(r.matches.matches0.size() == query.Size(), "matches of ", r.reference_name, " have ",
             r.matches.matches0.size(), " entries for a query with ", query.Size(), " keypoints");
    for (size_t i = 0; i < r.matches.matches0.size(); ++i) {
      const int32_t j = r.matches.matches0[i];
      if (j < 0) continue;
      ++out.num_matches;
      SG_CHECK(static_cast<size_t>(j) < image->point3D_ids.size(), "reference image ", r.reference_name, " has ",
               image->point3D_ids.size(), " points2D but a match names keypoint ", j, " (features and model disagree)");
      const uint64_t point3D_id = image->point3D_ids[j];
      if (point3D_id != kInvalidPoint3DId) points_of_keypoint[i].insert(point3D_id);
    }
  }
  for (const auto& [i, ids] : points_of_keypoint) {
    const Eigen::Vector2d xy = ToColmapPixel(Eigen::Vector2d(query.keypoints[2 * i], query.keypoints[2 * i + 1]));
    for (uint64_t id : ids) {
      out.points2D.push_back(xy);
      out.points3D.push_back(reference_.points3D.at(id).xyz);
      out.keypoint_ids.push_back(i);
      out.point3D_ids.push_back(id);
    }
  }
  return out;
}

std::vector<std::vector<uint32_t>> QueryLocalizer::CovisibilityClusters(const std::vector<uint32_t>& image_ids) const {
  const std::set<uint32_t> wanted(image_ids.begin(), image_ids.end());
  std::set<uint32_t> visited;
  std::vector<std::vector<uint32_t>> clusters;
  for (uint32_t start : image_ids) {
    if (visited.count(start)) continue;
    std::vector<uint32_t> cluster, queue = {start};
    visited.insert(start);
    while (!queue.empty()) {
      const uint32_t id = queue.back();
      queue.pop_back();
      cluster.push_back(id);
      for (uint64_t point3D_id : reference_.images.at(id).point3D_ids) {
        if (point3D_id == kInvalidPoint3DId) continue;
        for (const TrackElement& e : reference_.points3D.at(point3D_id).track) {
          if (wanted.count(e.image_id) && visited.insert(e.image_id).second) queue.push_back(e.image_id);
        }
      }
    }
    clusters.push_back(cluster);
  }
  std::stable_sort(clusters.begin(), clusters.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return clusters;
}

QueryLocalization QueryLocalizer::Localize(const Camera& camera, const ImageFeatures& query,
                                           const std::vector<RetrievedMatches>& retrieved) const {
  QueryLocalization result;
  std::vector<uint32_t> ids;
  for (const RetrievedMatches& r : retrieved) {
    if (const ModelImage* image = FindImage(r.reference_name)) ids.push_back(image->image_id);
  }
  result.num_retrieved = ids.size();
  std::vector<std::vector<uint32_t>> groups = {{}};  // {} = all retrieved images
  if (options_.covisibility_clustering) groups = CovisibilityClusters(ids);
  result.num_clusters = options_.covisibility_clustering ? groups.size() : 0;
  for (size_t g = 0; g < groups.size(); ++g) {
    const QueryCorrespondences c = Correspondences(query, retrieved, groups[g]);
    Rigid3d pose;
    const AbsolutePoseStats stats = EstimateAbsolutePose(camera, c.points2D, c.points3D, options_.pose, &pose);
    if (g == 0 || stats.num_inliers > result.stats.num_inliers) {
      result.stats = stats;
      result.success = stats.success;
      result.num_matches = c.num_matches;
      result.num_correspondences = c.points2D.size();
      if (stats.success) result.cam_from_world = pose;
      result.cluster = options_.covisibility_clustering ? static_cast<int>(g) : -1;
    }
  }
  return result;
}

}  // namespace sceneglue
