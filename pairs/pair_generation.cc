#include "pairs/pair_generation.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "util/error.h"

namespace sceneglue {

std::vector<ImagePair> ExhaustivePairs(const std::vector<std::string>& names) {
  std::vector<ImagePair> pairs;
  for (size_t i = 0; i < names.size(); ++i)
    for (size_t j = i + 1; j < names.size(); ++j) pairs.emplace_back(names[i], names[j]);
  return CleanPairs(pairs, nullptr);
}

std::vector<ImagePair> ExhaustivePairs(const std::vector<std::string>& queries,
                                       const std::vector<std::string>& references) {
  std::vector<ImagePair> pairs;
  for (const std::string& q : queries)
    for (const std::string& r : references) pairs.emplace_back(q, r);
  return CleanPairs(pairs, nullptr);
}

void SequentialPairsOptions::Check() const {
  SG_CHECK(overlap >= 1, "sequential pairs: overlap must be >= 1, got ", overlap);
  SG_CHECK(!quadratic_overlap || overlap < 31, "sequential pairs: quadratic overlap must be < 31, got ", overlap);
}

std::vector<ImagePair> SequentialPairs(const std::vector<std::string>& names, const SequentialPairsOptions& options) {
  options.Check();
  std::vector<ImagePair> pairs;
  for (size_t i = 0; i < names.size(); ++i) {
    for (int k = 1; k <= options.overlap && i + k < names.size(); ++k) pairs.emplace_back(names[i], names[i + k]);
    if (options.quadratic_overlap) {
      for (int k = 0; k < options.overlap; ++k) {
        const size_t j = i + (size_t{1} << k);
        if (j < names.size()) pairs.emplace_back(names[i], names[j]);
      }
    }
  }
  return CleanPairs(pairs, nullptr);
}

std::vector<ImagePair> CovisibilityPairs(const Reconstruction& model, int num_matched) {
  SG_CHECK(num_matched >= 1, "covisibility pairs: num_matched must be >= 1, got ", num_matched);
  std::vector<ImagePair> pairs;
  for (const auto& [id, image] : model.images) {
    std::map<uint32_t, size_t> shared;
    for (uint64_t point3D_id : image.point3D_ids) {
      if (point3D_id == kInvalidPoint3DId) continue;
      std::vector<uint32_t> seen;  // count each covisible image once per point
      for (const TrackElement& element : model.points3D.at(point3D_id).track) {
        if (element.image_id == id || std::find(seen.begin(), seen.end(), element.image_id) != seen.end()) continue;
        seen.push_back(element.image_id);
        ++shared[element.image_id];
      }
    }
    std::vector<std::pair<size_t, uint32_t>> ranked;
    for (const auto& [other, count] : shared) ranked.emplace_back(count, other);
    std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
      return a.first != b.first ? a.first > b.first : a.second < b.second;
    });
    for (size_t k = 0; k < ranked.size() && k < static_cast<size_t>(num_matched); ++k) {
      pairs.emplace_back(image.name, model.images.at(ranked[k].second).name);
    }
  }
  return CleanPairs(pairs, nullptr);
}

void PosePairsOptions::Check() const {
  SG_CHECK(num_matched >= 1, "pose pairs: num_matched must be >= 1, got ", num_matched);
  SG_CHECK(max_angle_degrees > 0 && max_angle_degrees <= 180, "pose pairs: max_angle_degrees must be in (0, 180]");
}

std::vector<ImagePair> PosePairs(const Reconstruction& model, const PosePairsOptions& options) {
  options.Check();
  struct View {
    std::string name;
    Eigen::Vector3d center, axis;
  };
  std::vector<View> views;
  for (const auto& [id, image] : model.images) {
    const Rigid3d world_from_cam = image.cam_from_world.Inverse();
    views.push_back({image.name, world_from_cam.translation, world_from_cam.rotation * Eigen::Vector3d::UnitZ()});
  }
  const double min_cos = std::cos(options.max_angle_degrees * M_PI / 180.0);
  std::vector<ImagePair> pairs;
  for (size_t i = 0; i < views.size(); ++i) {
    std::vector<std::pair<double, size_t>> candidates;
    for (size_t j = 0; j < views.size(); ++j) {
      if (j == i || views[i].axis.dot(views[j].axis) < min_cos) continue;
      candidates.emplace_back((views[i].center - views[j].center).norm(), j);
    }
    std::sort(candidates.begin(), candidates.end());
    for (size_t k = 0; k < candidates.size() && k < static_cast<size_t>(options.num_matched); ++k) {
      pairs.emplace_back(views[i].name, views[candidates[k].second].name);
    }
  }
  return CleanPairs(pairs, nullptr);
}

std::vector<ImagePair> MergePairs(const std::vector<std::vector<ImagePair>>& lists) {
  std::vector<ImagePair> all;
  for (const auto& list : lists) all.insert(all.end(), list.begin(), list.end());
  return CleanPairs(all, nullptr);
}

}  // namespace sceneglue
