#include "colmap_bridge/database_import.h"

#include <set>

#include <filesystem>

#include "features/exif.h"
#include "features/match_file.h"
#include "scene/pixel_convention.h"
#include "util/error.h"

namespace sceneglue {
namespace {

std::string FolderOf(const std::string& name) {
  const size_t slash = name.rfind('/');
  return slash == std::string::npos ? "" : name.substr(0, slash);
}

KeypointBlob ToColmapKeypoints(const ImageFeatures& features) {
  KeypointBlob blob;
  blob.cols = 2;
  blob.data.resize(2 * features.Size());
  for (size_t i = 0; i < features.Size(); ++i) {
    const Eigen::Vector2d xy = ToColmapPixel(Eigen::Vector2d(features.keypoints[2 * i], features.keypoints[2 * i + 1]));
    blob.data[2 * i] = static_cast<float>(xy.x());
    blob.data[2 * i + 1] = static_cast<float>(xy.y());
  }
  return blob;
}

}  // namespace

CameraMode ParseCameraMode(const std::string& text) {
  if (text == "single") return CameraMode::kSingle;
  if (text == "per-folder") return CameraMode::kPerFolder;
  if (text == "per-image") return CameraMode::kPerImage;
  SG_THROW("unknown camera mode '", text, "' (single | per-folder | per-image)");
}

void ImportOptions::Check() const {
  SG_CHECK(batch_size > 0, "import: batch_size must be > 0");
  SG_CHECK(min_match_score >= 0 && min_match_score <= 1, "import: min_match_score must be in [0, 1], got ",
           min_match_score);
  for (const auto& [name, camera] : intrinsics) camera.Check("intrinsics of " + name);
}

std::map<std::string, uint32_t> ImageIdsByName(const ColmapDatabase& database) {
  std::map<std::string, uint32_t> ids;
  for (const DatabaseImage& image : database.ReadImages()) ids[image.name] = image.image_id;
  return ids;
}

ImportStats ImportImages(ColmapDatabase& database, const FeatureFileReader& features,
                         const std::vector<std::string>& image_names, const ImportOptions& options) {
  options.Check();
  // An existing image whose camera row is missing would be kept and break COLMAP's mapper later.
  std::set<uint32_t> camera_ids;
  for (const Camera& camera : database.ReadCameras()) camera_ids.insert(camera.camera_id);
  for (const DatabaseImage& image : database.ReadImages()) {
    SG_CHECK(camera_ids.count(image.camera_id), database.Path(), ": image ", image.name, " (id ", image.image_id,
             ") names camera ", image.camera_id, ", which is not in the cameras table");
  }
  ImportStats stats;
  std::map<std::string, uint32_t> ids = ImageIdsByName(database);
  // Cameras and images in one transaction: all or nothing, ids deterministic.
  {
    ColmapDatabase::Transaction transaction(database);
    std::map<std::string, uint32_t> shared_cameras;  // folder ("" in single mode) -> camera id
    std::map<uint32_t, Camera> shared_camera_sizes;  // camera id -> the camera added for it
    for (const std::string& name : image_names) {
      if (ids.count(name)) {
        ++stats.images_existing;
        continue;
      }
      SG_CHECK(features.Has(name), features.Path(), ": no features for image ", name);
      const ImageFeatures f = features.Read(name);
      const auto given = options.intrinsics.find(name);
      Camera camera = DefaultCamera(f.width, f.height);
      if (given != options.intrinsics.end()) {
        camera = given->second;
      } else if (!options.image_dir.empty()) {
        const auto exif =
            ReadExifFocalLength((std::filesystem::path(options.image_dir) / name).string(), f.width, f.height);
        if (exif) {
          camera = CameraWithFocalLength(f.width, f.height, exif->focal_length_px);
          ++stats.cameras_from_exif;
        }
      }
      SG_CHECK(camera.width == static_cast<uint64_t>(f.width) && camera.height == static_cast<uint64_t>(f.height),
               "intrinsics of ", name, " are for ", camera.width, "x", camera.height, " but the image is ", f.width,
               "x", f.height);
      camera.camera_id = 0;
      uint32_t camera_id = 0;
      if (options.camera_mode == CameraMode::kPerImage) {
        camera_id = database.AddCamera(camera);
        ++stats.cameras_added;
      } else {
        const std::string key = options.camera_mode == CameraMode::kSingle ? "" : FolderOf(name);
        const auto found = shared_cameras.find(key);
        if (found == shared_cameras.end()) {
          camera_id = database.AddCamera(camera);
          shared_cameras[key] = camera_id;
          shared_camera_sizes[camera_id] = camera;
          ++stats.cameras_added;
        } else {
          camera_id = found->second;
          const Camera& shared = shared_camera_sizes.at(camera_id);
          SG_CHECK(shared.width == camera.width && shared.height == camera.height, "image ", name, " is ", camera.width,
                   "x", camera.height, " but shares camera ", camera_id, " of size ", shared.width, "x", shared.height,
                   " (use --camera-mode per-image)");
        }
      }
      ids[name] = database.AddImage(name, camera_id);
      ++stats.images_added;
    }
    transaction.Commit();
  }
  std::set<uint32_t> with_keypoints;
  if (options.only_new) {
    for (uint32_t id : database.ImageIdsWithKeypoints()) with_keypoints.insert(id);
  }
  for (size_t begin = 0; begin < image_names.size(); begin += options.batch_size) {
    ColmapDatabase::Transaction transaction(database);
    const size_t end = std::min(image_names.size(), begin + options.batch_size);
    for (size_t i = begin; i < end; ++i) {
      const std::string& name = image_names[i];
      if (with_keypoints.count(ids.at(name))) {
        ++stats.keypoints_written;
        continue;
      }
      try {
        database.WriteKeypoints(ids.at(name), ToColmapKeypoints(features.Read(name)));
      } catch (const Error& e) {
        SG_THROW("image ", name, ": ", e.what());
      }
      ++stats.keypoints_written;
    }
    transaction.Commit();
    if (options.on_batch_committed) options.on_batch_committed(end);
  }
  return stats;
}

ImportStats ImportMatches(ColmapDatabase& database, const std::string& matches_path,
                          const std::vector<ImagePair>& pairs, const ImportOptions& options) {
  options.Check();
  ImportStats stats;
  const std::map<std::string, uint32_t> ids = ImageIdsByName(database);
  std::map<uint32_t, size_t> num_keypoints;
  auto keypoint_count = [&](const std::string& name, uint32_t id) {
    auto found = num_keypoints.find(id);
    if (found != num_keypoints.end()) return found->second;
    const auto keypoints = database.ReadKeypoints(id);
    SG_CHECK(keypoints, database.Path(), ": image ", name, " has no keypoints (import the features first)");
    return num_keypoints[id] = keypoints->Size();
  };
  auto image_id = [&](const std::string& name, const ImagePair& pair) {
    const auto found = ids.find(name);
    SG_CHECK(found != ids.end(), "pair ", pair.first, " ", pair.second, ": image ", name, " is not in ",
             database.Path());
    return found->second;
  };
  const H5File file(matches_path, H5Mode::kReadOnly);
  std::set<ImagePairId> matched;
  if (options.only_new) {
    for (ImagePairId id : database.ReadMatchPairIds()) matched.insert(id);
  }
  for (size_t begin = 0; begin < pairs.size(); begin += options.batch_size) {
    ColmapDatabase::Transaction transaction(database);
    const size_t end = std::min(pairs.size(), begin + options.batch_size);
    for (size_t p = begin; p < end; ++p) {
      const ImagePair& pair = pairs[p];
      const uint32_t id0 = image_id(pair.first, pair), id1 = image_id(pair.second, pair);
      if (matched.count(PairIdFromImageIds(id0, id1))) continue;
      const auto stored = ReadPairMatches(file, pair.first, pair.second, keypoint_count(pair.first, id0),
                                          keypoint_count(pair.second, id1));
      SG_CHECK(stored, matches_path, ": no matches for pair ", pair.first, " ", pair.second);
      const size_t n1 = keypoint_count(pair.second, id1);
      std::vector<FeatureMatch> matches;
      for (size_t i = 0; i < stored->matches0.size(); ++i) {
        const int32_t j = stored->matches0[i];
        if (j < 0) continue;
        SG_CHECK(static_cast<size_t>(j) < n1, matches_path, ": pair ", pair.first, " ", pair.second, ": match ", i,
                 " -> ", j, " but ", pair.second, " has ", n1, " keypoints");
        if (!stored->scores0.empty() && stored->scores0[i] < options.min_match_score) continue;
        matches.emplace_back(static_cast<uint32_t>(i), static_cast<uint32_t>(j));
      }
      try {
        database.WriteMatches(id0, id1, matches, options.overwrite_matches);
        if (options.matches_as_inliers) {
          TwoViewGeometry geometry;
          geometry.config = TwoViewConfig::kUncalibrated;
          geometry.inlier_matches = matches;
          database.WriteTwoViewGeometry(id0, id1, geometry, options.overwrite_matches);
        }
      } catch (const Error& e) {
        SG_THROW("pair ", pair.first, " ", pair.second, ": ", e.what());
      }
      ++stats.pairs_written;
      stats.matches_written += matches.size();
    }
    transaction.Commit();
    if (options.on_batch_committed) options.on_batch_committed(end);
  }
  return stats;
}

}  // namespace sceneglue
