#include "colmap_bridge/colmap_features.h"

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "scene/pixel_convention.h"
#include "util/error.h"

namespace sceneglue {

constexpr uint32_t kSiftDimension = 128;

void DatabaseFeatureOptions::Check() const {
  SG_CHECK(keypoint_score > 0 && keypoint_score <= 1, "keypoint score must be in (0, 1], got ", keypoint_score);
}

void CheckDatabaseIsMatchable(const ColmapDatabase& database) {
  std::set<uint32_t> camera_ids;
  for (const Camera& camera : database.ReadCameras()) camera_ids.insert(camera.camera_id);
  std::map<int, std::vector<std::string>> names_by_type;
  for (const DatabaseImage& image : database.ReadImages()) {
    SG_CHECK(camera_ids.count(image.camera_id), database.Path(), ": image ", image.name, " (id ", image.image_id,
             ") names camera ", image.camera_id, ", which is not in the cameras table");
    if (const auto type = database.ReadDescriptorType(image.image_id)) names_by_type[*type].push_back(image.name);
  }
  if (names_by_type.size() > 1) {
    std::string mix;
    for (const auto& [type, names] : names_by_type) {
      mix += (mix.empty() ? "" : ", ") + DescriptorTypeName(type) + " (" + std::to_string(names.size()) +
             " images, e.g. " + names.front() + ")";
    }
    SG_THROW(database.Path(), ": mixed descriptor types ", mix, "; matching needs one type (SIFT)");
  }
  if (!names_by_type.empty() && names_by_type.begin()->first != kDescriptorTypeSift) {
    const auto& [type, names] = *names_by_type.begin();
    SG_THROW(database.Path(), ": descriptors of type ", DescriptorTypeName(type), " (", names.size(), " images, e.g. ",
             names.front(), "); the SceneGlue SIFT model and nn+ratio here match SIFT descriptors only");
  }
  const std::vector<uint32_t> frameless = database.ImagesWithoutFrames();
  SG_CHECK(frameless.empty(), database.Path(), ": ", frameless.size(), " images (e.g. id ",
           frameless.empty() ? 0 : frameless.front(), ") have no frame_data row; a COLMAP ",
           LayoutName(database.Layout()), " mapper ignores such images (re-run colmap feature_extractor)");
}

void KeypointShape(const KeypointBlob& keypoints, size_t index, float* scale, float* orientation) {
  const float* row = &keypoints.data[index * keypoints.cols];
  if (keypoints.cols == 4) {
    *scale = row[2];
    *orientation = row[3];
  } else if (keypoints.cols == 6) {
    // Affine shape [a11 a12; a21 a22]: scale = mean column norm, orientation of the first column.
    *scale = 0.5f * (std::hypot(row[2], row[4]) + std::hypot(row[3], row[5]));
    *orientation = std::atan2(row[4], row[2]);
  } else {
    *scale = 1.0f;
    *orientation = 0.0f;
  }
}

ImageFeatures FeaturesFromKeypointBlob(const KeypointBlob& keypoints, const Camera& camera, float score) {
  ImageFeatures f;
  f.width = static_cast<int>(camera.width);
  f.height = static_cast<int>(camera.height);
  const size_t n = keypoints.Size();
  f.keypoints.resize(2 * n);
  f.scores.assign(n, score);
  const bool shapes = keypoints.cols > 2;
  if (shapes) {
    f.scales.resize(n);
    f.orientations.resize(n);
  }
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d xy =
        FromColmapPixel(Eigen::Vector2d(keypoints.data[i * keypoints.cols], keypoints.data[i * keypoints.cols + 1]));
    f.keypoints[2 * i] = static_cast<float>(xy.x());
    f.keypoints[2 * i + 1] = static_cast<float>(xy.y());
    if (shapes) KeypointShape(keypoints, i, &f.scales[i], &f.orientations[i]);
  }
  return f;
}

void SetKeypointBlobPositions(const ImageFeatures& features, KeypointBlob& keypoints) {
  SG_CHECK(keypoints.Size() == features.Size(), "keypoint blob of ", keypoints.Size(), " rows for ", features.Size(),
           " keypoints");
  for (size_t k = 0; k < keypoints.Size(); ++k) {
    const Eigen::Vector2d xy = ToColmapPixel({features.keypoints[2 * k], features.keypoints[2 * k + 1]});
    keypoints.data[k * keypoints.cols] = static_cast<float>(xy.x());
    keypoints.data[k * keypoints.cols + 1] = static_cast<float>(xy.y());
  }
}

ImageFeatures ReadDatabaseFeatures(const ColmapDatabase& database, uint32_t image_id, const Camera& camera,
                                   const DatabaseFeatureOptions& options) {
  options.Check();
  const std::string where = database.Path() + ": image " + std::to_string(image_id);
  const auto keypoints = database.ReadKeypoints(image_id);
  SG_CHECK(keypoints, where, " has no keypoints (run colmap feature_extractor first)");
  uint32_t cols = 0;
  const auto descriptors = database.ReadDescriptors(image_id, &cols);
  SG_CHECK(descriptors, where, " has no descriptors (COLMAP's SIFT descriptors are needed to match)");
  const size_t n = keypoints->Size();
  SG_CHECK(cols == kSiftDimension || n == 0, where, " has ", cols, "-d descriptors; COLMAP SIFT has 128");
  SG_CHECK(descriptors->size() == n * kSiftDimension, where, ": ", n, " keypoints but ",
           descriptors->size() / std::max<uint32_t>(cols, 1), " descriptors");
  ImageFeatures f = FeaturesFromKeypointBlob(*keypoints, camera, options.keypoint_score);
  if (f.scales.empty()) {  // x, y only: unit scale, no orientation
    f.scales.assign(n, 1.0f);
    f.orientations.assign(n, 0.0f);
  }
  f.descriptor_dim = kSiftDimension;
  f.descriptors.resize(n * kSiftDimension);
  for (size_t i = 0; i < n; ++i) {
    double norm = 0;
    for (uint32_t j = 0; j < kSiftDimension; ++j) {
      const float v = (*descriptors)[i * kSiftDimension + j] / kColmapDescriptorScale;
      f.descriptors[i * kSiftDimension + j] = v;
      norm += static_cast<double>(v) * v;
    }
    if (norm > 0) {
      const float inverse = static_cast<float>(1.0 / std::sqrt(norm));
      for (uint32_t j = 0; j < kSiftDimension; ++j) f.descriptors[i * kSiftDimension + j] *= inverse;
    }
  }
  f.Check(where);
  return f;
}

}  // namespace sceneglue
