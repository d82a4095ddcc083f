#include "pairs/pair_file.h"

#include <fstream>
#include <set>
#include <sstream>

#include "util/error.h"
#include "util/file_utils.h"
#include "util/text_lines.h"

namespace sceneglue {

std::vector<ImagePair> ReadPairsFile(const std::string& path) {
  std::vector<ImagePair> pairs;
  ForEachPair(path, [&](const std::string& a, const std::string& b) { pairs.emplace_back(a, b); });
  return pairs;
}

void ForEachPair(const std::string& path, const std::function<void(const std::string&, const std::string&)>& on_pair) {
  std::ifstream in(path);
  SG_CHECK(in.is_open(), path, ": cannot open the pairs file");
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (number == 1) StripByteOrderMark(line);
    const size_t begin = line.find_first_not_of(" \t\r");
    if (begin == std::string::npos || line[begin] == '#') continue;
    std::istringstream fields(line);
    std::string a, b, extra;
    fields >> a >> b;
    SG_CHECK(!b.empty(), path, ":", number, ": expected 'name0 name1', got '", line, "'");
    SG_CHECK(!(fields >> extra), path, ":", number, ": expected two names, got more ('", line,
             "'; names cannot contain spaces)");
    on_pair(a, b);
  }
}

void WritePairsFile(const std::string& path, const std::vector<ImagePair>& pairs) {
  std::string text;
  for (const auto& [a, b] : pairs) {
    SG_CHECK(a.find(' ') == std::string::npos && b.find(' ') == std::string::npos, path,
             ": image names cannot contain spaces ('", a, "', '", b, "')");
    text += a + " " + b + "\n";
  }
  WriteTextFileAtomically(path, text);
}

std::vector<ImagePair> CleanPairs(const std::vector<ImagePair>& pairs, PairCleanupStats* stats) {
  PairCleanupStats local;
  std::set<ImagePair> seen;
  std::vector<ImagePair> out;
  for (const auto& [a, b] : pairs) {
    if (a == b) {
      ++local.self_pairs;
      continue;
    }
    const ImagePair canonical = a < b ? ImagePair(a, b) : ImagePair(b, a);
    if (!seen.insert(canonical).second) {
      ++local.duplicate_pairs;
      continue;
    }
    out.emplace_back(a, b);
  }
  if (stats) *stats = local;
  return out;
}

}  // namespace sceneglue
