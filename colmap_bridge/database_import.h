// Filling a COLMAP database from HLoc-layout features.h5 / matches.h5:
// cameras, images and keypoints (with the +0.5 pixel shift), then matches.
//
// Deterministic and idempotent: images are added in the given order in one
// transaction (so ids equal those of a clean run after a crash), keypoints
// and matches in batches of `batch_size`, and re-importing equal data adds
// nothing. Different data for an existing row is an error naming the image
// or pair.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "colmap_bridge/database.h"
#include "features/feature_file.h"
#include "pairs/pair_file.h"
#include "scene/camera_models.h"

namespace sceneglue {

enum class CameraMode { kSingle, kPerFolder, kPerImage };
// "single" | "per-folder" | "per-image"; throws Error otherwise.
CameraMode ParseCameraMode(const std::string& text);

struct ImportOptions {
  CameraMode camera_mode = CameraMode::kPerImage;
  std::map<std::string, Camera> intrinsics;  // by image name; others: EXIF focal prior, else DefaultCamera()
  std::string image_dir;                     // where to read EXIF (empty: no EXIF priors)
  size_t batch_size = 256;                   // rows per transaction
  double min_match_score = 0.0;              // drop matches scoring below this
  bool matches_as_inliers = false;           // also write them as two-view geometries (no verification)
  bool overwrite_matches = false;
  // Images that have keypoints and pairs that have matches in the database are
  // skipped without being read or compared (fast reruns of big lists); off:
  // every row is compared and a difference is an error.
  bool only_new = false;
  // Called after each committed batch with the rows committed so far (progress, tests).
  std::function<void(size_t)> on_batch_committed;

  void Check() const;
};

struct ImportStats {
  size_t cameras_added = 0;
  size_t images_added = 0;
  size_t images_existing = 0;
  size_t cameras_from_exif = 0;
  size_t keypoints_written = 0;  // images whose keypoints row was written or already equal
  size_t pairs_written = 0;
  size_t matches_written = 0;
};

// Adds (or finds) the images and writes their keypoints.
ImportStats ImportImages(ColmapDatabase& database, const FeatureFileReader& features,
                         const std::vector<std::string>& image_names, const ImportOptions& options);

// Writes the matches of `pairs` from `matches_path`; both images must be in
// the database with keypoints. A pair absent from the file is an error.
ImportStats ImportMatches(ColmapDatabase& database, const std::string& matches_path,
                          const std::vector<ImagePair>& pairs, const ImportOptions& options);

// Image name -> id of every image in the database.
std::map<std::string, uint32_t> ImageIdsByName(const ColmapDatabase& database);

}  // namespace sceneglue
