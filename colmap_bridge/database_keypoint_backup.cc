// The saved copy of the keypoints table (ColmapDatabase::SaveKeypointsOnce).
#include <string>

#include "colmap_bridge/database.h"
#include "colmap_bridge/sqlite_statement.h"

namespace sceneglue {

bool ColmapDatabase::HasSavedKeypoints() const {
  SG_STATEMENT(exists, "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name = ?;");
  exists.Bind(1, std::string(kUnrefinedKeypointsTable));
  exists.Step();
  return exists.Int(0) == 1;
}

void ColmapDatabase::SaveKeypointsOnce() {
  if (HasSavedKeypoints()) return;
  Execute(std::string("CREATE TABLE ") + kUnrefinedKeypointsTable + " AS SELECT * FROM keypoints;");
}

size_t ColmapDatabase::RestoreSavedKeypoints() {
  if (!HasSavedKeypoints()) return 0;
  const size_t rows = NumRows(kUnrefinedKeypointsTable);
  Transaction transaction(*this);
  const std::string table = kUnrefinedKeypointsTable;
  Execute("DELETE FROM keypoints WHERE image_id IN (SELECT image_id FROM " + table + ");");
  Execute("INSERT INTO keypoints SELECT * FROM " + table + ";");
  Execute("DROP TABLE " + table + ";");
  transaction.Commit();
  return rows;
}

}  // namespace sceneglue
