// A sidecar list of the items (image or pair keys) of an HDF5 output,
// `<file>.items`: reading 100k keys from it takes milliseconds, while listing
// them from HDF5's link tables takes seconds, and reruns of big lists must cost
// only what is new. The first line records the size of the file it describes;
// a manifest that does not match (the file was rewritten after it, or a crash
// came between the two renames) is ignored and the file is listed instead.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace sceneglue {

// Writes `<h5_path>.items` atomically for the file as it is now.
void WriteItemManifest(const std::string& h5_path, const std::vector<std::string>& items);

// The items, when a manifest matching the file exists.
std::optional<std::vector<std::string>> ReadItemManifest(const std::string& h5_path);

// The manifest's items, else the groups holding `marker` (and linked items).
std::vector<std::string> ListItems(const std::string& h5_path, const std::string& marker);

}  // namespace sceneglue
