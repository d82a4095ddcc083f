#include "eval/pose_auc.h"

#include <algorithm>

#include "util/error.h"

namespace sceneglue {

double ErrorAuc(std::vector<double> errors, double threshold) {
  SG_CHECK(threshold > 0, "AUC: threshold must be > 0");
  if (errors.empty()) return 0.0;
  std::sort(errors.begin(), errors.end());
  const double n = static_cast<double>(errors.size());
  // Recall curve: after the i-th smallest error, recall is (i + 1) / n.
  double area = 0.0, previous_error = 0.0, previous_recall = 0.0;
  for (size_t i = 0; i < errors.size() && errors[i] < threshold; ++i) {
    area += (errors[i] - previous_error) * previous_recall;  // flat until the next error
    previous_error = errors[i];
    previous_recall = (i + 1) / n;
  }
  area += (threshold - previous_error) * previous_recall;
  return area / threshold;
}

}  // namespace sceneglue
