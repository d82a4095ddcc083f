// matches.h5 in HLoc's layout (torch-free): the key of a pair is
// name0.replace('/', '-') + '/' + name1.replace('/', '-') (nested groups) with
// `matches0` [N0] (int32 here; HLoc's int16 breaks above 32,767 keypoints) and
// `matching_scores0` [N0]; SceneGlue adds `visibility0` [N0], `visibility1` [N1].
// Readers accept either pair order (flipping) and HLoc's old '_' separator.
#pragma once

#include <optional>
#include <string>

#include "features/image_features.h"
#include "storage/h5_file.h"

namespace sceneglue {

constexpr const char* kMatchMarker = "matches0";

std::string PairKey(const std::string& name0, const std::string& name1);

void WritePairMatches(H5File& file, const std::string& name0, const std::string& name1, const PairMatches& matches);

// Matches from image 0 (with `num_keypoints0` keypoints) to image 1 (with
// `num_keypoints1`), from whichever order the file holds; nullopt when the
// pair is absent. Every index is checked (-1 or a keypoint of the other
// image) and `matches0` must be an integer dataset: anything else is an Error
// naming the file, the pair and the offending entry, never a wrong value.
std::optional<PairMatches> ReadPairMatches(const H5File& file, const std::string& name0, const std::string& name1,
                                           size_t num_keypoints0, size_t num_keypoints1);

// Reverses matches of (0 -> 1) into (1 -> 0) given the size of image 1.
PairMatches FlipMatches(const PairMatches& matches, size_t num_keypoints1);

}  // namespace sceneglue
