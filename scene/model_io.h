// COLMAP 3.8 model files: cameras/images/points3D in .bin and .txt layouts.
#pragma once

#include <string>

#include "scene/reconstruction.h"

namespace sceneglue {

enum class ModelFormat { kBinary, kText };

// Reads `dir`: the .bin files when present, else the .txt files (COLMAP's
// rule). Throws Error naming the file (and line for text) on any problem.
Reconstruction ReadModel(const std::string& dir);
bool IsModelDir(const std::string& dir);

// Writes the three files into `dir` (created); each file atomically.
void WriteModel(const Reconstruction& reconstruction, const std::string& dir, ModelFormat format);

}  // namespace sceneglue
