// The layouts of COLMAP's SQLite database across releases, detected from the
// tables and columns a file has (never from PRAGMA user_version alone: 3.9 to
// 3.13 all write 3900, and a newer minor release keeps its layout).
//
//   3.8        cameras, images (with prior_q*/prior_t*), keypoints, descriptors, matches, two_view_geometries
//   3.10-3.11  as 3.8, images without priors, + pose_priors(image_id, position, coordinate_system[, covariance])
//   3.12-3.13  + rigs, rig_sensors, frames, frame_data (one trivial rig per camera, one frame per image)
//   4.x        descriptors.type (SIFT 0, ALIKED_N16ROT 1, ALIKED_N32 2), pose_priors keyed by pose_prior_id,
//              NULL for unset two-view matrices (the development line adds two_view_geometries.camera1/2)
// 3.9 files have the 3.8 tables (user_version 3900). Facts from
// ../shared/reference/COLMAP_SCHEMAS.md.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>

namespace sceneglue {

enum class DatabaseLayout { kColmap38, kColmap310, kColmap312, kColmap4 };

// "3.8", "3.10-3.11", "3.12-3.13", "4.x".
std::string LayoutName(DatabaseLayout layout);

// Rigs and frames (3.12 and later).
inline bool LayoutHasFrames(DatabaseLayout layout) { return layout >= DatabaseLayout::kColmap312; }
// What COLMAP 3.8's own binaries read and write unchanged.
inline bool LayoutIsColmap38(DatabaseLayout layout) { return layout == DatabaseLayout::kColmap38; }

// The layout and user_version a new database is created with.
struct DatabaseFormat {
  DatabaseLayout layout = DatabaseLayout::kColmap38;
  int64_t user_version = 3800;
};
// "3.8", "3.9", "3.10", "3.11", "3.12", "3.13", "4", "4.0", "4.1" (a later 4.x
// minor keeps the 4.x layout). Throws Error listing the known versions.
DatabaseFormat DatabaseFormatForColmapVersion(const std::string& version);

// The CREATE statements of a layout (COLMAP's column order and constraints).
const char* LayoutSchema(DatabaseLayout layout);

// Columns of each table of an existing file (table -> column names).
using TableColumns = std::map<std::string, std::set<std::string>>;

// The layout of an existing non-empty database. Throws Error naming `path`
// for a missing core table, an incomplete rig/frame set, or a table no known
// release has (its meaning would be unknown, so nothing may be written).
DatabaseLayout DetectDatabaseLayout(const TableColumns& tables, const std::string& path);

// COLMAP's descriptor types (4.x `descriptors.type`); older layouts are SIFT.
constexpr int kDescriptorTypeUndefined = -1;
constexpr int kDescriptorTypeSift = 0;
std::string DescriptorTypeName(int type);

}  // namespace sceneglue
