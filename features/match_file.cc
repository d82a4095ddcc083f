#include "features/match_file.h"

#include <algorithm>

#include "util/error.h"

namespace sceneglue {
namespace {

std::string Flatten(std::string name) {
  std::replace(name.begin(), name.end(), '/', '-');
  return name;
}

// `num_other`: keypoints of the image the indices point into.
PairMatches ReadStored(const H5File& file, const std::string& key, size_t num_other) {
  PairMatches m;
  std::vector<hsize_t> shape;
  SG_CHECK(file.IsIntegerDataset(key + "/matches0"), file.Path(), ": pair '", key,
           "': matches0 is not an integer dataset (float or other indices are refused, not converted)");
  const std::vector<int64_t> indices = file.ReadInt64(key + "/matches0", &shape);
  SG_CHECK(shape.size() == 1, file.Path(), ": pair '", key, "': matches0 must be 1-D, has ", shape.size(),
           " dimensions");
  for (size_t i = 0; i < indices.size(); ++i) {
    SG_CHECK(indices[i] >= -1 && indices[i] < static_cast<int64_t>(num_other), file.Path(), ": pair '", key,
             "': matches0[", i, "] = ", indices[i], " is neither -1 nor a keypoint of the other image (it has ",
             num_other, ")");
  }
  m.matches0.assign(indices.begin(), indices.end());
  if (file.Exists(key + "/matching_scores0")) {
    m.scores0 = file.ReadFloat(key + "/matching_scores0", &shape);
    SG_CHECK(m.scores0.size() == m.matches0.size(), file.Path(), ": pair '", key, "': ", m.scores0.size(),
             " scores for ", m.matches0.size(), " matches");
  } else {
    m.scores0.assign(m.matches0.size(), 1.f);
  }
  if (file.Exists(key + "/visibility0")) m.visibility0 = file.ReadFloat(key + "/visibility0", &shape);
  if (file.Exists(key + "/visibility1")) m.visibility1 = file.ReadFloat(key + "/visibility1", &shape);
  return m;
}

}  // namespace

std::string PairKey(const std::string& name0, const std::string& name1) {
  return Flatten(name0) + "/" + Flatten(name1);
}

void WritePairMatches(H5File& file, const std::string& name0, const std::string& name1, const PairMatches& matches) {
  SG_CHECK(matches.scores0.size() == matches.matches0.size(), "pair ", name0, " ", name1, ": ", matches.scores0.size(),
           " scores for ", matches.matches0.size(), " matches");
  const std::string key = PairKey(name0, name1);
  const hsize_t n0 = matches.matches0.size();
  // Scores and visibility first: `matches0` is the completeness marker.
  file.WriteFloat(key, "matching_scores0", {n0}, matches.scores0.data());
  if (!matches.visibility0.empty())
    file.WriteFloat(key, "visibility0", {matches.visibility0.size()}, matches.visibility0.data());
  if (!matches.visibility1.empty())
    file.WriteFloat(key, "visibility1", {matches.visibility1.size()}, matches.visibility1.data());
  file.WriteInt32(key, "matches0", {n0}, matches.matches0.data());
}

PairMatches FlipMatches(const PairMatches& matches, size_t num_keypoints1) {
  PairMatches flipped;
  flipped.matches0.assign(num_keypoints1, -1);
  flipped.scores0.assign(num_keypoints1, 0.f);
  for (size_t i = 0; i < matches.matches0.size(); ++i) {
    const int32_t j = matches.matches0[i];
    if (j < 0) continue;
    SG_CHECK(static_cast<size_t>(j) < num_keypoints1, "match ", i, " -> ", j, " exceeds the ", num_keypoints1,
             " keypoints of the other image");
    flipped.matches0[j] = static_cast<int32_t>(i);
    flipped.scores0[j] = matches.scores0[i];
  }
  flipped.visibility0 = matches.visibility1;
  flipped.visibility1 = matches.visibility0;
  return flipped;
}

std::optional<PairMatches> ReadPairMatches(const H5File& file, const std::string& name0, const std::string& name1,
                                           size_t num_keypoints0, size_t num_keypoints1) {
  for (const char* separator : {"/", "_"}) {
    const std::string forward = Flatten(name0) + separator + Flatten(name1);
    if (file.Exists(forward + "/matches0")) {
      PairMatches m = ReadStored(file, forward, num_keypoints1);
      SG_CHECK(m.matches0.size() == num_keypoints0, file.Path(), ": pair '", forward, "' has ", m.matches0.size(),
               " entries but image ", name0, " has ", num_keypoints0, " keypoints");
      return m;
    }
    const std::string backward = Flatten(name1) + separator + Flatten(name0);
    if (file.Exists(backward + "/matches0")) {
      const PairMatches stored = ReadStored(file, backward, num_keypoints0);
      SG_CHECK(stored.matches0.size() == num_keypoints1, file.Path(), ": pair '", backward, "' has ",
               stored.matches0.size(), " entries but image ", name1, " has ", num_keypoints1, " keypoints");
      return FlipMatches(stored, num_keypoints0);
    }
  }
  return std::nullopt;
}

}  // namespace sceneglue
