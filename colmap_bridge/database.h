// A COLMAP SQLite database, written and read without COLMAP's headers.
//
// Opens a database of any layout from 3.8 to 4.x (database_layout.h) and
// reads and writes it in that layout, or creates a new one in the layout
// asked for (3.8 by default: what the installed COLMAP reads). Existing files
// keep their schema and user_version; in 3.12+ layouts every image added gets
// its trivial rig (one per camera) and frame rows, and 4.x two-view
// geometries store NULL for unset matrices. Writes are idempotent: writing a
// row that already holds the same data is a no-op; different data is an error
// naming the image or pair (unless overwriting is asked for). A database
// locked by another process is waited for, then reported as locked.
//
// Keypoints are stored in COLMAP's pixel convention: callers pass COLMAP
// coordinates (see pixel_convention.h; the importer converts).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "colmap_bridge/database_layout.h"
#include "scene/camera_models.h"

struct sqlite3;
struct sqlite3_stmt;

namespace sceneglue {

constexpr uint64_t kMaxNumImages = 2147483647;  // COLMAP's kMaxNumImages (INT32_MAX)
constexpr const char* kUnrefinedKeypointsTable = "sceneglue_unrefined_keypoints";

using ImagePairId = uint64_t;
// pair_id = min * kMaxNumImages + max.
ImagePairId PairIdFromImageIds(uint32_t image_id1, uint32_t image_id2);
std::pair<uint32_t, uint32_t> ImageIdsFromPairId(ImagePairId pair_id);
// True when COLMAP stores (id1, id2) as (id2, id1), i.e. the match columns swap.
inline bool PairIdSwapsImages(uint32_t image_id1, uint32_t image_id2) { return image_id1 > image_id2; }

struct DatabaseImage {
  uint32_t image_id = 0;
  std::string name;
  uint32_t camera_id = 0;
};

using FeatureMatch = std::pair<uint32_t, uint32_t>;  // (index in image 1, index in image 2)

// COLMAP's TwoViewGeometry::ConfigurationType values.
enum class TwoViewConfig : int {
  kUndefined = 0,
  kDegenerate = 1,
  kCalibrated = 2,
  kUncalibrated = 3,
  kPlanar = 4,
  kPanoramic = 5,
  kPlanarOrPanoramic = 6,
  kWatermark = 7,
  kMultiple = 8,
};

struct TwoViewGeometry {
  TwoViewConfig config = TwoViewConfig::kUndefined;
  std::vector<FeatureMatch> inlier_matches;
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero(), E = Eigen::Matrix3d::Zero(), H = Eigen::Matrix3d::Zero();
  Eigen::Vector4d qvec = Eigen::Vector4d(1, 0, 0, 0);  // (w, x, y, z) of cam2_from_cam1
  Eigen::Vector3d tvec = Eigen::Vector3d::Zero();
};

// A row of the keypoints table: float32 [rows x cols], cols in {2, 4, 6}.
struct KeypointBlob {
  uint32_t cols = 2;
  std::vector<float> data;
  size_t Size() const { return cols == 0 ? 0 : data.size() / cols; }
};

class ColmapDatabase {
 public:
  // Opens `path`, creating the file with `create_format`'s schema when it is
  // new or empty. Throws Error naming the path when it is not a SQLite file,
  // not a COLMAP database, or of a layout no known release has.
  explicit ColmapDatabase(const std::string& path, const DatabaseFormat& create_format = {});
  ~ColmapDatabase();
  ColmapDatabase(const ColmapDatabase&) = delete;
  ColmapDatabase& operator=(const ColmapDatabase&) = delete;

  const std::string& Path() const { return path_; }
  DatabaseLayout Layout() const { return layout_; }
  int64_t UserVersion() const { return user_version_; }

  // RAII transaction: commits in Commit(), rolls back when destroyed first.
  class Transaction {
   public:
    explicit Transaction(ColmapDatabase& database);
    ~Transaction();
    void Commit();

   private:
    ColmapDatabase& database_;
    bool open_ = true;
  };

  // Cameras. `camera.camera_id` 0 lets SQLite choose; returns the id.
  uint32_t AddCamera(const Camera& camera);
  std::vector<Camera> ReadCameras() const;

  // Images. `image_id` 0 lets SQLite choose. Adding a name that exists with
  // the same camera returns its id; with another camera (or id) it throws.
  uint32_t AddImage(const std::string& name, uint32_t camera_id, uint32_t image_id = 0);
  std::vector<DatabaseImage> ReadImages() const;
  std::optional<DatabaseImage> FindImage(const std::string& name) const;

  void WriteKeypoints(uint32_t image_id, const KeypointBlob& keypoints, bool overwrite = false);
  std::vector<uint32_t> ImageIdsWithKeypoints() const;
  std::optional<KeypointBlob> ReadKeypoints(uint32_t image_id) const;
  // uint8 [N x 128] descriptors, row-major (COLMAP's SIFT layout).
  std::optional<std::vector<uint8_t>> ReadDescriptors(uint32_t image_id, uint32_t* cols = nullptr) const;
  // The descriptor type of an image's row (4.x `descriptors.type`; SIFT in
  // older layouts); nullopt without descriptors.
  std::optional<int> ReadDescriptorType(uint32_t image_id) const;

  // 3.12+ layouts: images that no frame_data row names (the 4.x mapper
  // ignores them); empty for older layouts.
  std::vector<uint32_t> ImagesWithoutFrames() const;

  // Matches from image_id1's keypoints to image_id2's; stored swapped when
  // image_id1 > image_id2, and read back in the caller's order.
  void WriteMatches(uint32_t image_id1, uint32_t image_id2, const std::vector<FeatureMatch>& matches,
                    bool overwrite = false);
  std::optional<std::vector<FeatureMatch>> ReadMatches(uint32_t image_id1, uint32_t image_id2) const;
  std::vector<ImagePairId> ReadMatchPairIds() const;
  // pair_id -> the `rows` column of matches / two_view_geometries: counts without reading the blobs.
  std::map<ImagePairId, size_t> ReadMatchCounts() const;
  std::map<ImagePairId, size_t> ReadInlierCounts() const;

  void WriteTwoViewGeometry(uint32_t image_id1, uint32_t image_id2, const TwoViewGeometry& geometry,
                            bool overwrite = false);
  std::optional<TwoViewGeometry> ReadTwoViewGeometry(uint32_t image_id1, uint32_t image_id2) const;
  std::vector<ImagePairId> ReadTwoViewGeometryPairIds() const;
  void DeleteTwoViewGeometry(uint32_t image_id1, uint32_t image_id2);

  size_t NumRows(const std::string& table) const;

  // The keypoints before an in-place change (sceneglue refine), kept in the
  // table kUnrefinedKeypointsTable (COLMAP ignores tables it does not know).
  // Saving again keeps the first copy, so a second refinement is still
  // restorable to the extracted keypoints. Restoring puts them back and drops
  // the table; returns the images restored (0 when there is no copy).
  bool HasSavedKeypoints() const;
  void SaveKeypointsOnce();
  size_t RestoreSavedKeypoints();

 private:
  void Execute(const std::string& sql) const;
  void CheckOrCreateSchema(const DatabaseFormat& create_format);
  // 3.12+: the trivial rig of `camera_id` (created when missing) and a frame for the image.
  void AddTrivialFrame(uint32_t image_id, uint32_t camera_id);
  sqlite3_stmt* Prepare(const std::string& sql) const;
  std::string Context() const { return "COLMAP database " + path_; }

  std::string path_;
  sqlite3* db_ = nullptr;
  DatabaseLayout layout_ = DatabaseLayout::kColmap38;
  int64_t user_version_ = 0;
  bool two_view_extra_columns_ = false;  // two_view_geometries.camera1/camera2 (after 4.1)
};

}  // namespace sceneglue
