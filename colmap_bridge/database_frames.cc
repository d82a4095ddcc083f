// ColmapDatabase: the rig and frame rows of the 3.12+ layouts. A plain image
// collection is one trivial rig per camera (the camera as reference sensor)
// and one frame per image holding that image.
#include <sqlite3.h>

#include "colmap_bridge/database.h"
#include "colmap_bridge/sqlite_statement.h"
#include "util/error.h"

namespace sceneglue {

void ColmapDatabase::AddTrivialFrame(uint32_t image_id, uint32_t camera_id) {
  {
    // A camera that is a non-reference sensor of a rig shares frames with
    // other cameras: which frame an image belongs to cannot be known here.
    SG_STATEMENT(sensor, "SELECT rig_id FROM rig_sensors WHERE sensor_id = ? AND sensor_type = ?;");
    sensor.Bind(1, static_cast<int64_t>(camera_id)).Bind(2, static_cast<int64_t>(kSensorCamera));
    SG_CHECK(!sensor.Step(), Context(), ": camera ", camera_id, " is a non-reference sensor of rig ", sensor.Int(0),
             "; sceneglue adds images only to trivial (one-camera) rigs");
  }
  int64_t rig_id = 0;
  {
    SG_STATEMENT(find, "SELECT rig_id FROM rigs WHERE ref_sensor_id = ? AND ref_sensor_type = ?;");
    find.Bind(1, static_cast<int64_t>(camera_id)).Bind(2, static_cast<int64_t>(kSensorCamera));
    if (find.Step()) rig_id = find.Int(0);
  }
  if (rig_id == 0) {
    SG_STATEMENT(insert, "INSERT INTO rigs(ref_sensor_id, ref_sensor_type) VALUES(?, ?);");
    insert.Bind(1, static_cast<int64_t>(camera_id)).Bind(2, static_cast<int64_t>(kSensorCamera));
    insert.Step();
    rig_id = sqlite3_last_insert_rowid(db_);
  }
  SG_STATEMENT(frame, "INSERT INTO frames(rig_id) VALUES(?);");
  frame.Bind(1, rig_id);
  frame.Step();
  const int64_t frame_id = sqlite3_last_insert_rowid(db_);
  SG_STATEMENT(data, "INSERT INTO frame_data(frame_id, data_id, sensor_id, sensor_type) VALUES(?, ?, ?, ?);");
  data.Bind(1, frame_id)
      .Bind(2, static_cast<int64_t>(image_id))
      .Bind(3, static_cast<int64_t>(camera_id))
      .Bind(4, static_cast<int64_t>(kSensorCamera));
  data.Step();
}

std::vector<uint32_t> ColmapDatabase::ImagesWithoutFrames() const {
  if (!LayoutHasFrames(layout_)) return {};
  SG_STATEMENT(
      stmt,
      "SELECT image_id FROM images WHERE image_id NOT IN (SELECT data_id FROM frame_data WHERE sensor_type = 0) "
      "ORDER BY image_id;");
  std::vector<uint32_t> ids;
  while (stmt.Step()) ids.push_back(static_cast<uint32_t>(stmt.Int(0)));
  return ids;
}

}  // namespace sceneglue
