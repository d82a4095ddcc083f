#include "colmap_bridge/database_layout.h"

#include <algorithm>
#include <vector>

#include "util/error.h"

namespace sceneglue {
namespace {

// Shared pieces of the CREATE statements.
#define SG_CAMERAS_TABLE                                                                                     \
  "CREATE TABLE IF NOT EXISTS cameras (camera_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, model INTEGER " \
  "NOT NULL, width INTEGER NOT NULL, height INTEGER NOT NULL, params BLOB, prior_focal_length INTEGER NOT NULL);\n"
#define SG_IMAGE_ID_CHECK "CONSTRAINT image_id_check CHECK(image_id >= 0 and image_id < 2147483647), "
#define SG_IMAGES_TABLE_NO_PRIORS                                                                               \
  "CREATE TABLE IF NOT EXISTS images (image_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, name TEXT NOT NULL " \
  "UNIQUE, camera_id INTEGER NOT NULL, " SG_IMAGE_ID_CHECK                                                      \
  "FOREIGN KEY(camera_id) REFERENCES cameras(camera_id));\n"                                                    \
  "CREATE UNIQUE INDEX IF NOT EXISTS index_name ON images(name);\n"
#define SG_KEYPOINTS_TABLE                                                                                    \
  "CREATE TABLE IF NOT EXISTS keypoints (image_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, cols " \
  "INTEGER NOT NULL, data BLOB, FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);\n"
#define SG_DESCRIPTORS_TABLE                                                                                    \
  "CREATE TABLE IF NOT EXISTS descriptors (image_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, cols " \
  "INTEGER NOT NULL, data BLOB, FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);\n"
#define SG_MATCH_TABLES                                                                                           \
  "CREATE TABLE IF NOT EXISTS matches (pair_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, cols "        \
  "INTEGER NOT NULL, data BLOB);\n"                                                                               \
  "CREATE TABLE IF NOT EXISTS two_view_geometries (pair_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, " \
  "cols INTEGER NOT NULL, data BLOB, config INTEGER NOT NULL, F BLOB, E BLOB, H BLOB, qvec BLOB, tvec BLOB);\n"
#define SG_POSE_PRIORS_BY_IMAGE                                                                    \
  "CREATE TABLE IF NOT EXISTS pose_priors (image_id INTEGER PRIMARY KEY NOT NULL, position BLOB, " \
  "coordinate_system INTEGER NOT NULL, position_covariance BLOB);\n"
#define SG_RIG_AND_FRAME_TABLES                                                                                  \
  "CREATE TABLE IF NOT EXISTS rigs (rig_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, ref_sensor_id INTEGER "   \
  "NOT NULL, ref_sensor_type INTEGER NOT NULL);\n"                                                               \
  "CREATE UNIQUE INDEX IF NOT EXISTS rig_ref_sensor_assignment ON rigs(ref_sensor_id, ref_sensor_type);\n"       \
  "CREATE TABLE IF NOT EXISTS rig_sensors (rig_id INTEGER NOT NULL, sensor_id INTEGER NOT NULL, sensor_type "    \
  "INTEGER NOT NULL, sensor_from_rig BLOB, FOREIGN KEY(rig_id) REFERENCES rigs(rig_id) ON DELETE CASCADE);\n"    \
  "CREATE UNIQUE INDEX IF NOT EXISTS rig_sensor_assignment ON rig_sensors(sensor_id, sensor_type);\n"            \
  "CREATE TABLE IF NOT EXISTS frames (frame_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, rig_id INTEGER NOT "  \
  "NULL, FOREIGN KEY(rig_id) REFERENCES rigs(rig_id) ON DELETE CASCADE);\n"                                      \
  "CREATE TABLE IF NOT EXISTS frame_data (frame_id INTEGER NOT NULL, data_id INTEGER NOT NULL, sensor_id "       \
  "INTEGER NOT NULL, sensor_type INTEGER NOT NULL, FOREIGN KEY(frame_id) REFERENCES frames(frame_id) ON DELETE " \
  "CASCADE);\n"                                                                                                  \
  "CREATE UNIQUE INDEX IF NOT EXISTS frame_sensor_assignment ON frame_data(data_id, sensor_type);\n"

constexpr const char* kSchema38 = SG_CAMERAS_TABLE
    "CREATE TABLE IF NOT EXISTS images (image_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, name TEXT NOT NULL "
    "UNIQUE, camera_id INTEGER NOT NULL, prior_qw REAL, prior_qx REAL, prior_qy REAL, prior_qz REAL, prior_tx REAL, "
    "prior_ty REAL, prior_tz REAL, " SG_IMAGE_ID_CHECK
    "FOREIGN KEY(camera_id) REFERENCES cameras(camera_id));\n"
    "CREATE UNIQUE INDEX IF NOT EXISTS index_name ON images(name);\n" SG_KEYPOINTS_TABLE SG_DESCRIPTORS_TABLE
        SG_MATCH_TABLES;

constexpr const char* kSchema310 = SG_CAMERAS_TABLE SG_IMAGES_TABLE_NO_PRIORS SG_POSE_PRIORS_BY_IMAGE SG_KEYPOINTS_TABLE
    SG_DESCRIPTORS_TABLE SG_MATCH_TABLES;

constexpr const char* kSchema312 = SG_RIG_AND_FRAME_TABLES SG_CAMERAS_TABLE SG_IMAGES_TABLE_NO_PRIORS
    SG_POSE_PRIORS_BY_IMAGE SG_KEYPOINTS_TABLE SG_DESCRIPTORS_TABLE SG_MATCH_TABLES;

constexpr const char* kSchema4 = SG_RIG_AND_FRAME_TABLES SG_CAMERAS_TABLE SG_IMAGES_TABLE_NO_PRIORS
    "CREATE TABLE IF NOT EXISTS pose_priors (pose_prior_id INTEGER PRIMARY KEY NOT NULL, corr_data_id INTEGER NOT "
    "NULL, corr_sensor_id INTEGER NOT NULL, corr_sensor_type INTEGER NOT NULL, position BLOB, position_covariance "
    "BLOB, gravity BLOB, coordinate_system INTEGER NOT NULL);\n"
    "CREATE UNIQUE INDEX IF NOT EXISTS pose_prior_data_assignment ON pose_priors(corr_data_id, corr_sensor_id, "
    "corr_sensor_type);\n" SG_KEYPOINTS_TABLE
    "CREATE TABLE IF NOT EXISTS descriptors (image_id INTEGER PRIMARY KEY NOT NULL, type INTEGER NOT NULL, rows "
    "INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB, FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE "
    "CASCADE);\n" SG_MATCH_TABLES;

const std::vector<std::string> kCoreTables = {"cameras",     "images",  "keypoints",
                                              "descriptors", "matches", "two_view_geometries"};
const std::vector<std::string> kFrameTables = {"rigs", "rig_sensors", "frames", "frame_data"};

}  // namespace

std::string LayoutName(DatabaseLayout layout) {
  switch (layout) {
    case DatabaseLayout::kColmap38:
      return "3.8";
    case DatabaseLayout::kColmap310:
      return "3.10-3.11";
    case DatabaseLayout::kColmap312:
      return "3.12-3.13";
    case DatabaseLayout::kColmap4:
      return "4.x";
  }
  return "unknown";
}

DatabaseFormat DatabaseFormatForColmapVersion(const std::string& version) {
  if (version == "3.8") return {DatabaseLayout::kColmap38, 3800};
  if (version == "3.9") return {DatabaseLayout::kColmap38, 3900};
  if (version == "3.10" || version == "3.11") return {DatabaseLayout::kColmap310, 3900};
  if (version == "3.12" || version == "3.13") return {DatabaseLayout::kColmap312, 3900};
  if (version == "4" || version == "4.1") return {DatabaseLayout::kColmap4, 4010000};
  if (version == "4.0") return {DatabaseLayout::kColmap4, 4000000};
  SG_THROW("unknown COLMAP version '", version, "' (known: 3.8, 3.9, 3.10, 3.11, 3.12, 3.13, 4, 4.0, 4.1)");
}

const char* LayoutSchema(DatabaseLayout layout) {
  switch (layout) {
    case DatabaseLayout::kColmap38:
      return kSchema38;
    case DatabaseLayout::kColmap310:
      return kSchema310;
    case DatabaseLayout::kColmap312:
      return kSchema312;
    case DatabaseLayout::kColmap4:
      return kSchema4;
  }
  return kSchema38;
}

DatabaseLayout DetectDatabaseLayout(const TableColumns& tables, const std::string& path) {
  const std::string context = "COLMAP database " + path;
  for (const auto& [table, columns] : tables) {
    const bool known = table == "sqlite_sequence" || table == "pose_priors" ||
                       std::find(kCoreTables.begin(), kCoreTables.end(), table) != kCoreTables.end() ||
                       std::find(kFrameTables.begin(), kFrameTables.end(), table) != kFrameTables.end();
    SG_CHECK(known, context, ": unknown table '", table,
             "' (no COLMAP release from 3.8 to 4.1 has it); its meaning is unknown, so nothing is written");
  }
  for (const std::string& table : kCoreTables) {
    SG_CHECK(tables.count(table), context, ": not a COLMAP database (no table '", table, "')");
  }
  auto has_column = [&](const std::string& table, const std::string& column) {
    const auto it = tables.find(table);
    return it != tables.end() && it->second.count(column) > 0;
  };
  size_t frame_tables = 0;
  for (const std::string& table : kFrameTables) frame_tables += tables.count(table);
  if (frame_tables > 0) {
    for (const std::string& table : kFrameTables) {
      SG_CHECK(tables.count(table), context, ": has rig/frame tables but no '", table,
               "' (an incomplete COLMAP >= 3.12 layout)");
    }
    SG_CHECK(!has_column("images", "prior_qw"), context,
             ": has rigs and frames but images.prior_qw (a mix of the 3.8 and 3.12+ layouts)");
    const bool typed = has_column("descriptors", "type");
    const bool new_priors = has_column("pose_priors", "pose_prior_id");
    return typed || new_priors ? DatabaseLayout::kColmap4 : DatabaseLayout::kColmap312;
  }
  SG_CHECK(!has_column("descriptors", "type"), context,
           ": descriptors.type (COLMAP 4.x) without the rig/frame tables 4.x always has");
  if (!has_column("images", "prior_qw")) return DatabaseLayout::kColmap310;
  SG_CHECK(!tables.count("pose_priors"), context,
           ": has pose_priors and images.prior_qw (a mix of the 3.8 and 3.10+ layouts)");
  return DatabaseLayout::kColmap38;
}

std::string DescriptorTypeName(int type) {
  switch (type) {
    case kDescriptorTypeUndefined:
      return "UNDEFINED";
    case kDescriptorTypeSift:
      return "SIFT";
    case 1:
      return "ALIKED_N16ROT";
    case 2:
      return "ALIKED_N32";
  }
  return "type " + std::to_string(type);
}

}  // namespace sceneglue
