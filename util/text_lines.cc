#include "util/text_lines.h"

#include <cmath>
#include <fstream>

#include "util/error.h"

namespace sceneglue {

void ForEachDataLine(const std::string& path, const std::string& what,
                     const std::function<void(const std::string& line, size_t number)>& on_line) {
  std::ifstream file(path);
  SG_CHECK(file, path, ": cannot open the ", what);
  std::string line;
  size_t number = 0;
  while (std::getline(file, line)) {
    ++number;
    if (number == 1) StripByteOrderMark(line);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    on_line(line, number);
  }
}

void StripByteOrderMark(std::string& first_line) {
  if (first_line.rfind("\xEF\xBB\xBF", 0) == 0) first_line.erase(0, 3);
}

std::optional<double> ParseFiniteDouble(const std::string& token) {
  size_t used = 0;
  double value = 0;
  try {
    value = std::stod(token, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != token.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

}  // namespace sceneglue
