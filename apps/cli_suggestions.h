// "Did you mean": for a command line the parser rejected, the first unknown
// subcommand or flag of the innermost command named, with the closest known
// names (edit distance, `_` read as `-`, so COLMAP-style `--image_path` finds
// `--images`'s neighbours).
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace sceneglue {

// Levenshtein distance between a and b.
size_t EditDistance(const std::string& a, const std::string& b);

// The known names closest to `unknown` (at most 3, nearest first; none when
// nothing is within max(2, |unknown| / 3) edits after `_` -> `-`).
std::vector<std::string> ClosestNames(const std::string& unknown, const std::vector<std::string>& known);

// One line naming what `args` (argv without the program) gets wrong under
// `app`: "unknown subcommand 'extrct' of `sceneglue`; did you mean extract?" or
// "unknown flag --max_keypoint of `sceneglue extract`; did you mean
// --max-keypoints?". Empty when every token is known.
std::string SuggestForCommandLine(CLI::App& app, const std::vector<std::string>& args);

}  // namespace sceneglue
