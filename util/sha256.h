// SHA-256 (FIPS 180-4) of a byte string or a file, as lowercase hex: the
// digest the weight manifests in models/*.json record, printed by the
// commands that load weights so a user can tell which file ran.
#pragma once

#include <string>

namespace sceneglue {

std::string Sha256Hex(const std::string& bytes);
// Reads the file in blocks; Error naming the file when it cannot be read.
std::string Sha256FileHex(const std::string& path);

}  // namespace sceneglue
