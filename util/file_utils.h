// Small file helpers: whole-file reads and crash-safe writes.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace sceneglue {

// Reads the whole file; throws Error naming the path on failure.
std::vector<uint8_t> ReadFileBytes(const std::string& path);

// Writes `bytes` to `path` through a temporary file in the same folder and a
// rename, so a crash never leaves a half-written file under `path`.
void WriteFileAtomically(const std::string& path, const std::vector<uint8_t>& bytes);
// The same for text.
void WriteTextFileAtomically(const std::string& path, const std::string& text);

// Throws Error when `output` is (or resolves to) one of `inputs`, so a
// command never overwrites what it reads (e.g. `--out features.h5`).
// `inputs` are (option, path) pairs; empty paths are ignored.
void CheckOutputIsNotAnInput(const std::string& output_option, const std::string& output,
                             const std::vector<std::pair<std::string, std::string>>& inputs);

}  // namespace sceneglue
