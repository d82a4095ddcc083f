// HLoc pair files: `name0 name1` per line.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace sceneglue {

using ImagePair = std::pair<std::string, std::string>;

// Blank lines and '#' comments are skipped; a missing final newline is fine.
// A malformed line throws Error with the file and line number.
std::vector<ImagePair> ReadPairsFile(const std::string& path);

// The same, streamed: `on_pair(name0, name1)` per pair, nothing kept (lists
// of millions of lines; a cluster worker keeps only its own pairs).
void ForEachPair(const std::string& path, const std::function<void(const std::string&, const std::string&)>& on_pair);

// Writes atomically (temporary file + rename), one pair per line.
void WritePairsFile(const std::string& path, const std::vector<ImagePair>& pairs);

// "min max" of the two names: the same for (a, b) and (b, a) (deduplication, worker ownership).
inline std::string OrderFreePairKey(const std::string& a, const std::string& b) {
  return a < b ? a + " " + b : b + " " + a;
}

struct PairCleanupStats {
  size_t self_pairs = 0;       // (a, a), dropped
  size_t duplicate_pairs = 0;  // (a, b) after (a, b) or (b, a), dropped
};

// Removes self pairs and symmetric duplicates, keeping first occurrences in order.
std::vector<ImagePair> CleanPairs(const std::vector<ImagePair>& pairs, PairCleanupStats* stats);

}  // namespace sceneglue
