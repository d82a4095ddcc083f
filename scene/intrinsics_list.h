// HLoc's intrinsics lists (query lists): one image per line,
// `name MODEL WIDTH HEIGHT params...`, '#' comments and blank lines skipped.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "scene/camera_models.h"

namespace sceneglue {

// Throws Error naming the file and line for an unknown model, a wrong
// parameter count, a non-numeric value or a repeated name.
std::map<std::string, Camera> ReadIntrinsicsList(const std::string& path);

// Several lists (e.g. day and night queries) merged; a name in two lists is an error.
std::map<std::string, Camera> ReadIntrinsicsLists(const std::vector<std::string>& paths);

// The inverse, atomically (names in map order).
void WriteIntrinsicsList(const std::string& path, const std::map<std::string, Camera>& cameras);

}  // namespace sceneglue
