// rigs.bin / frames.bin and rigs.txt / frames.txt of COLMAP >= 3.12 models
// (layouts from COLMAP's reconstruction_io_binary.cc / _text.cc; little-endian):
//   rigs.bin   u64 count; per rig: u32 rig_id, u32 num_sensors, [i32 ref type, u32 ref id],
//              per other sensor: i32 type, u32 id, u8 has_pose, [qw qx qy qz tx ty tz as f64]
//   frames.bin u64 count; per frame: u32 frame_id, u32 rig_id, rig_from_world qw..tz as f64,
//              u32 num_data_ids, per data id: i32 sensor type, u32 sensor id, u64 data id
// Text: one line per rig / frame with the same fields, sensor types by name
// (CAMERA, IMU), 17 significant digits.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scene/reconstruction.h"

namespace sceneglue::internal {

void ReadRigsBinary(const std::string& path, Reconstruction& model);
void ReadFramesBinary(const std::string& path, Reconstruction& model);
void ReadRigsText(const std::string& path, Reconstruction& model);
void ReadFramesText(const std::string& path, Reconstruction& model);

std::vector<uint8_t> RigsBinary(const Reconstruction& model);
std::vector<uint8_t> FramesBinary(const Reconstruction& model);
std::string RigsText(const Reconstruction& model);
std::string FramesText(const Reconstruction& model);

}  // namespace sceneglue::internal
