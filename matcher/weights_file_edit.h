// Edits of a SceneGlue weights file that leave the tensors untouched (torch-free),
// e.g. the match threshold chosen on a validation split after training.
#pragma once

#include <string>

namespace sceneglue {

// Writes `output` (atomically; may equal `input`) with the same tensors and
// metadata except config.match_threshold = `threshold`. Throws Error naming
// the file when it has no SceneGlue config or the threshold is out of [0, 1].
void SetMatchThreshold(const std::string& input, const std::string& output, double threshold);

}  // namespace sceneglue
