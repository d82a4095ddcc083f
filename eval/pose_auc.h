// Area under the cumulative error curve up to a threshold (the "AUC @ t" of
// SuperGlue / SceneGlue tables), computed exactly (trapezoids over the sorted
// errors), not as the mean of accuracies at steps.
#pragma once

#include <vector>

namespace sceneglue {

// Errors may be infinite (failed estimates count as misses). Result in [0, 1].
double ErrorAuc(std::vector<double> errors, double threshold);

}  // namespace sceneglue
