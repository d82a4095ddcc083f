#include "pipelines/colmap_refine.h"

#include <chrono>
#include <filesystem>
#include <map>
#include <vector>

#include "colmap_bridge/colmap_features.h"
#include "colmap_bridge/database.h"
#include "features/image_features.h"
#include "features/sift_extractor.h"
#include "scene/camera_models.h"
#include "util/error.h"
#include "util/file_utils.h"

namespace sceneglue {
namespace fs = std::filesystem;

void ColmapRefineOptions::Check() const {
  SG_CHECK(!database_path.empty() && !image_path.empty(), "refine: the database and --image_path are required");
  SG_CHECK(!(in_place && !output_path.empty()), "refine: give an output database or in-place refinement, not both");
  SG_CHECK(fs::exists(database_path), database_path, ": no such database");
  SG_CHECK(fs::is_directory(image_path), image_path, ": no such image folder");
  if (!in_place)
    CheckOutputIsNotAnInput("the refined database", ResolvedOutputPath(), {{"the database", database_path}});
  refinement.Check();
}

std::string ColmapRefineOptions::ResolvedOutputPath() const {
  if (in_place) return database_path;
  if (!output_path.empty()) return output_path;
  fs::path path(database_path);
  const std::string stem = path.extension() == ".db" ? path.stem().string() : path.filename().string();
  return (path.parent_path() / (stem + ".refined.db")).string();
}

namespace {

// COLMAP keeps no detection score: every keypoint scores the same, so a track's anchor is its
// observation with the most matches.
constexpr float kDatabaseKeypointScore = 1.0f;

}  // namespace

ColmapRefineSummary RefineDatabaseKeypoints(const ColmapRefineOptions& o) {
  o.Check();
  const auto start = std::chrono::steady_clock::now();
  ColmapRefineSummary summary;
  summary.database_path = o.ResolvedOutputPath();
  // The copy is made under a temporary name and renamed at the end: a failure leaves no half-refined file.
  const std::string work_path = o.in_place ? o.database_path : summary.database_path + ".tmp";
  if (!o.in_place) fs::copy_file(o.database_path, work_path, fs::copy_options::overwrite_existing);
  try {
    ColmapDatabase database(work_path);
    std::map<uint32_t, Camera> cameras;
    for (const Camera& camera : database.ReadCameras()) cameras[camera.camera_id] = camera;
    std::vector<DatabaseImage> images;
    std::map<uint32_t, int> index;  // image_id -> position
    std::vector<KeypointBlob> blobs;
    std::vector<ImageFeatures> features;
    std::vector<size_t> counts;
    for (const DatabaseImage& image : database.ReadImages()) {
      std::optional<KeypointBlob> blob = database.ReadKeypoints(image.image_id);
      if (!blob || blob->Size() == 0) continue;
      index[image.image_id] = static_cast<int>(images.size());
      images.push_back(image);
      features.push_back(FeaturesFromKeypointBlob(*blob, cameras.at(image.camera_id), kDatabaseKeypointScore));
      counts.push_back(blob->Size());
      blobs.push_back(std::move(*blob));
    }
    SG_CHECK(!images.empty(), o.database_path, ": no keypoints to refine");
    TrackGraph graph(counts);
    for (const ImagePairId pair_id : database.ReadTwoViewGeometryPairIds()) {
      const auto [id1, id2] = ImageIdsFromPairId(pair_id);
      if (!index.count(id1) || !index.count(id2)) continue;
      const std::optional<TwoViewGeometry> geometry = database.ReadTwoViewGeometry(id1, id2);
      if (!geometry || geometry->inlier_matches.empty()) continue;
      ++summary.num_pairs;
      for (const auto& [k1, k2] : geometry->inlier_matches) {
        SG_CHECK(k1 < counts[index[id1]] && k2 < counts[index[id2]], o.database_path, ": pair ", id1, " ", id2,
                 " has an inlier match (", k1, ", ", k2, ") beyond the images' keypoints");
        graph.AddMatch(index[id1], static_cast<int>(k1), index[id2], static_cast<int>(k2));
      }
    }
    SG_CHECK(summary.num_pairs > 0, o.database_path, ": no verified pairs (run the geometric verification first)");
    const std::vector<Track> tracks =
        graph.Tracks(o.refinement.max_track_size, &summary.tracks, o.refinement.split_inconsistent_tracks);
    // One image in memory at a time (the refiner keeps windows around the observations).
    const auto load_image = [&](size_t i) {
      cv::Mat gray = ReadGrayImage(o.image_path + "/" + images[i].name);
      SG_CHECK(gray.cols == features[i].width && gray.rows == features[i].height, o.image_path, "/", images[i].name,
               " is ", gray.cols, "x", gray.rows, " but its camera in ", o.database_path, " is ", features[i].width,
               "x", features[i].height);
      return gray;
    };
    summary.num_images = images.size();
    summary.refinement = RefineKeypoints(images.size(), load_image, features, tracks, o.refinement);

    ColmapDatabase::Transaction transaction(database);
    if (o.in_place) database.SaveKeypointsOnce();
    for (size_t i = 0; i < images.size(); ++i) {
      SetKeypointBlobPositions(features[i], blobs[i]);  // only x, y move; COLMAP's shape columns stay
      database.WriteKeypoints(images[i].image_id, blobs[i], /*overwrite=*/true);
    }
    transaction.Commit();
  } catch (...) {
    if (!o.in_place) fs::remove(work_path);
    throw;
  }
  if (!o.in_place) fs::rename(work_path, summary.database_path);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

size_t RestoreDatabaseKeypoints(const std::string& database_path) {
  SG_CHECK(fs::exists(database_path), database_path, ": no such database");
  ColmapDatabase database(database_path);
  return database.RestoreSavedKeypoints();
}

}  // namespace sceneglue
