#include "util/option_table.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace sceneglue {

std::string OptionValueText(const OptionValue& value) {
  if (const bool* b = std::get_if<bool>(&value)) return *b ? "on" : "off";
  if (const int64_t* i = std::get_if<int64_t>(&value)) return std::to_string(*i);
  if (const double* d = std::get_if<double>(&value)) {
    if (std::isinf(*d)) return *d > 0 ? "inf" : "-inf";
    if (*d == std::floor(*d) && std::fabs(*d) < 1e15) return std::to_string(static_cast<int64_t>(*d));
    char text[32];
    for (int digits = 1; digits <= 17; ++digits) {  // the shortest form that reads back
      std::snprintf(text, sizeof(text), "%.*g", digits, *d);
      if (std::strtod(text, nullptr) == *d) break;
    }
    return text;
  }
  return std::get<std::string>(value);
}

std::string JoinChoices(const std::vector<std::string>& names, const char* separator) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : separator) + name;
  return text;
}

}  // namespace sceneglue
