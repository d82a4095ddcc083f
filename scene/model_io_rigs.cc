#include "scene/model_io_rigs.h"

#include <array>
#include <iomanip>

#include "scene/model_io_utils.h"
#include "util/error.h"
#include "util/file_utils.h"

namespace sceneglue::internal {
namespace {

// Bytes of the smallest rig (no sensors) and frame (no data ids) records.
constexpr size_t kMinRigBytes = 8;
constexpr size_t kMinFrameBytes = 8 + 7 * 8 + 4;
constexpr size_t kDataIdBytes = 4 + 4 + 8;
constexpr size_t kSensorBytes = 4 + 4 + 1;
// COLMAP's text writers keep full double precision.
constexpr int kTextPrecision = 17;

Rigid3d ReadPose(ByteReader& in) {
  std::array<double, 4> wxyz;
  for (double& v : wxyz) v = in.Read<double>();
  Eigen::Vector3d t;
  for (int k = 0; k < 3; ++k) t[k] = in.Read<double>();
  return Rigid3d(QuaternionFromWxyz(wxyz), t);
}

void WritePose(ByteWriter& out, const Rigid3d& pose) {
  for (double v : QuaternionToWxyz(pose.rotation)) out.Write<double>(v);
  for (int k = 0; k < 3; ++k) out.Write<double>(pose.translation[k]);
}

std::string SensorTypeName(int type) {
  switch (type) {
    case -1:
      return "INVALID";
    case 0:
      return "CAMERA";
    case 1:
      return "IMU";
  }
  return std::to_string(type);
}

int ParseSensorType(const std::string& token, const std::string& path, size_t line) {
  if (token == "INVALID" || token == "-1") return -1;
  if (token == "CAMERA" || token == "0") return 0;
  if (token == "IMU" || token == "1") return 1;
  SG_THROW(path, ":", line, ": unknown sensor type '", token, "' (CAMERA, IMU or INVALID)");
}

Rigid3d ParsePose(std::istringstream& in, const std::string& path, size_t line, const std::string& what) {
  std::array<double, 4> wxyz;
  Eigen::Vector3d t;
  SG_CHECK(in >> wxyz[0] >> wxyz[1] >> wxyz[2] >> wxyz[3] >> t[0] >> t[1] >> t[2], path, ":", line,
           ": expected the 7 numbers QW QX QY QZ TX TY TZ of ", what);
  try {
    return Rigid3d(QuaternionFromWxyz(wxyz), t);
  } catch (const Error& e) {
    SG_THROW(path, ":", line, ": ", what, ": ", e.what());
  }
}

void AppendPose(std::ostringstream& out, const Rigid3d& pose) {
  for (double v : QuaternionToWxyz(pose.rotation)) out << v << " ";
  for (int k = 0; k < 3; ++k) out << pose.translation[k] << " ";
}

}  // namespace

void ReadRigsBinary(const std::string& path, Reconstruction& model) {
  ByteReader in(ReadFileBytes(path), path);
  const uint64_t count = in.ReadCount(kMinRigBytes);
  for (uint64_t i = 0; i < count; ++i) {
    ModelRig rig;
    rig.rig_id = in.Read<uint32_t>();
    const uint32_t num_sensors = in.Read<uint32_t>();
    if (num_sensors > 0) {
      rig.has_ref_sensor = true;
      rig.ref_sensor.type = in.Read<int32_t>();
      rig.ref_sensor.id = in.Read<uint32_t>();
    }
    for (uint32_t k = 1; k < num_sensors; ++k) {
      SG_CHECK(in.Remaining() >= kSensorBytes, path, ": truncated in the sensors of rig ", rig.rig_id);
      RigSensor sensor;
      sensor.sensor.type = in.Read<int32_t>();
      sensor.sensor.id = in.Read<uint32_t>();
      sensor.has_pose = in.Read<uint8_t>() != 0;
      if (sensor.has_pose) sensor.sensor_from_rig = ReadPose(in);
      rig.sensors.push_back(sensor);
    }
    SG_CHECK(model.rigs.emplace(rig.rig_id, rig).second, path, ": rig ", rig.rig_id, " appears twice");
  }
  SG_CHECK(in.AtEnd(), path, ": trailing bytes after ", count, " rigs");
}

void ReadFramesBinary(const std::string& path, Reconstruction& model) {
  ByteReader in(ReadFileBytes(path), path);
  const uint64_t count = in.ReadCount(kMinFrameBytes);
  for (uint64_t i = 0; i < count; ++i) {
    ModelFrame frame;
    frame.frame_id = in.Read<uint32_t>();
    frame.rig_id = in.Read<uint32_t>();
    frame.rig_from_world = ReadPose(in);
    const uint32_t num_data = in.Read<uint32_t>();
    SG_CHECK(num_data <= in.Remaining() / kDataIdBytes, path, ": frame ", frame.frame_id, " declares ", num_data,
             " data ids, more than the file holds");
    for (uint32_t k = 0; k < num_data; ++k) {
      FrameDataId data;
      data.sensor.type = in.Read<int32_t>();
      data.sensor.id = in.Read<uint32_t>();
      data.data_id = in.Read<uint64_t>();
      frame.data_ids.push_back(data);
    }
    SG_CHECK(model.frames.emplace(frame.frame_id, frame).second, path, ": frame ", frame.frame_id, " appears twice");
  }
  SG_CHECK(in.AtEnd(), path, ": trailing bytes after ", count, " frames");
}

void ReadRigsText(const std::string& path, Reconstruction& model) {
  ForEachTextLine(path, [&](std::istringstream& in, size_t& line, std::ifstream&) {
    ModelRig rig;
    uint64_t num_sensors = 0;
    SG_CHECK(in >> rig.rig_id >> num_sensors, path, ":", line, ": expected 'RIG_ID NUM_SENSORS ...'");
    std::string type;
    if (num_sensors > 0) {
      rig.has_ref_sensor = true;
      SG_CHECK(in >> type >> rig.ref_sensor.id, path, ":", line, ": expected REF_SENSOR_TYPE REF_SENSOR_ID");
      rig.ref_sensor.type = ParseSensorType(type, path, line);
    }
    for (uint64_t k = 1; k < num_sensors; ++k) {
      RigSensor sensor;
      int has_pose = 0;
      SG_CHECK(in >> type >> sensor.sensor.id >> has_pose && (has_pose == 0 || has_pose == 1), path, ":", line,
               ": expected SENSOR_TYPE SENSOR_ID HAS_POSE (0 or 1) for sensor ", k + 1, " of ", num_sensors);
      sensor.sensor.type = ParseSensorType(type, path, line);
      sensor.has_pose = has_pose == 1;
      if (sensor.has_pose) sensor.sensor_from_rig = ParsePose(in, path, line, "sensor_from_rig");
      rig.sensors.push_back(sensor);
    }
    std::string extra;
    SG_CHECK(!(in >> extra), path, ":", line, ": unexpected '", extra, "' after ", num_sensors, " sensors");
    SG_CHECK(model.rigs.emplace(rig.rig_id, rig).second, path, ":", line, ": rig ", rig.rig_id, " appears twice");
  });
}

void ReadFramesText(const std::string& path, Reconstruction& model) {
  ForEachTextLine(path, [&](std::istringstream& in, size_t& line, std::ifstream&) {
    ModelFrame frame;
    SG_CHECK(in >> frame.frame_id >> frame.rig_id, path, ":", line,
             ": expected 'FRAME_ID RIG_ID QW QX QY QZ TX TY TZ "
             "NUM_DATA_IDS ...'");
    frame.rig_from_world = ParsePose(in, path, line, "rig_from_world");
    uint32_t num_data = 0;
    SG_CHECK(in >> num_data, path, ":", line, ": expected NUM_DATA_IDS");
    for (uint32_t k = 0; k < num_data; ++k) {
      FrameDataId data;
      std::string type;
      SG_CHECK(in >> type >> data.sensor.id >> data.data_id, path, ":", line,
               ": expected SENSOR_TYPE SENSOR_ID DATA_ID for data id ", k + 1, " of ", num_data);
      data.sensor.type = ParseSensorType(type, path, line);
      frame.data_ids.push_back(data);
    }
    std::string extra;
    SG_CHECK(!(in >> extra), path, ":", line, ": unexpected '", extra, "' after ", num_data, " data ids");
    SG_CHECK(model.frames.emplace(frame.frame_id, frame).second, path, ":", line, ": frame ", frame.frame_id,
             " appears twice");
  });
}

std::vector<uint8_t> RigsBinary(const Reconstruction& model) {
  ByteWriter out;
  out.Write<uint64_t>(model.rigs.size());
  for (const auto& [id, rig] : model.rigs) {
    out.Write<uint32_t>(id);
    out.Write<uint32_t>(rig.has_ref_sensor ? static_cast<uint32_t>(rig.sensors.size() + 1) : 0u);
    if (!rig.has_ref_sensor) continue;
    out.Write<int32_t>(rig.ref_sensor.type);
    out.Write<uint32_t>(rig.ref_sensor.id);
    for (const RigSensor& sensor : rig.sensors) {
      out.Write<int32_t>(sensor.sensor.type);
      out.Write<uint32_t>(sensor.sensor.id);
      out.Write<uint8_t>(sensor.has_pose ? 1 : 0);
      if (sensor.has_pose) WritePose(out, sensor.sensor_from_rig);
    }
  }
  return out.Bytes();
}

std::vector<uint8_t> FramesBinary(const Reconstruction& model) {
  ByteWriter out;
  out.Write<uint64_t>(model.frames.size());
  for (const auto& [id, frame] : model.frames) {
    out.Write<uint32_t>(id);
    out.Write<uint32_t>(frame.rig_id);
    WritePose(out, frame.rig_from_world);
    out.Write<uint32_t>(static_cast<uint32_t>(frame.data_ids.size()));
    for (const FrameDataId& data : frame.data_ids) {
      out.Write<int32_t>(data.sensor.type);
      out.Write<uint32_t>(data.sensor.id);
      out.Write<uint64_t>(data.data_id);
    }
  }
  return out.Bytes();
}

std::string RigsText(const Reconstruction& model) {
  std::ostringstream out;
  out << std::setprecision(kTextPrecision);
  out << "# Rig calib list with one line of data per calib:\n"
      << "#   RIG_ID, NUM_SENSORS, REF_SENSOR_TYPE, REF_SENSOR_ID, SENSORS[] as (SENSOR_TYPE, SENSOR_ID, HAS_POSE, "
         "[QW, QX, QY, QZ, TX, TY, TZ])\n"
      << "# Number of rigs: " << model.rigs.size() << "\n";
  for (const auto& [id, rig] : model.rigs) {
    std::ostringstream line;
    line << std::setprecision(kTextPrecision);
    line << id << " " << (rig.has_ref_sensor ? rig.sensors.size() + 1 : 0) << " ";
    if (rig.has_ref_sensor) {
      line << SensorTypeName(rig.ref_sensor.type) << " " << rig.ref_sensor.id << " ";
      for (const RigSensor& sensor : rig.sensors) {
        line << SensorTypeName(sensor.sensor.type) << " " << sensor.sensor.id << " " << (sensor.has_pose ? "1 " : "0 ");
        if (sensor.has_pose) AppendPose(line, sensor.sensor_from_rig);
      }
    }
    std::string text = line.str();
    text.pop_back();  // the last field's trailing space
    out << text << "\n";
  }
  return out.str();
}

std::string FramesText(const Reconstruction& model) {
  std::ostringstream out;
  out << std::setprecision(kTextPrecision);
  out << "# Frame list with one line of data per frame:\n"
      << "#   FRAME_ID, RIG_ID, RIG_FROM_WORLD[QW, QX, QY, QZ, TX, TY, TZ], NUM_DATA_IDS, DATA_IDS[] as "
         "(SENSOR_TYPE, SENSOR_ID, DATA_ID)\n"
      << "# Number of frames: " << model.frames.size() << "\n";
  for (const auto& [id, frame] : model.frames) {
    std::ostringstream line;
    line << std::setprecision(kTextPrecision);
    line << id << " " << frame.rig_id << " ";
    AppendPose(line, frame.rig_from_world);
    line << frame.data_ids.size();
    for (const FrameDataId& data : frame.data_ids) {
      line << " " << SensorTypeName(data.sensor.type) << " " << data.sensor.id << " " << data.data_id;
    }
    out << line.str() << "\n";
  }
  return out.str();
}

}  // namespace sceneglue::internal
