// Small summary statistics shared by the evaluators.
#pragma once

#include <algorithm>
#include <vector>

namespace sceneglue {

// Median (mean of the two middle values for an even count); 0 when empty.
inline double Median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// The harmonic mean of precision and recall; 0 when both are 0.
inline double F1Score(double precision, double recall) {
  return precision + recall > 0 ? 2 * precision * recall / (precision + recall) : 0.0;
}

}  // namespace sceneglue
