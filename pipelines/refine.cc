#include "pipelines/refine.h"

#include <chrono>
#include <filesystem>
#include <map>

#include "features/feature_file.h"
#include "features/match_file.h"
#include "features/sift_extractor.h"
#include "pairs/pair_file.h"
#include "storage/h5_file.h"
#include "util/error.h"
#include "util/file_utils.h"
#include "util/progress.h"

namespace sceneglue {

void RefineOptions::Check() const {
  SG_CHECK(!features.empty() && !matches.empty() && !images.empty() && !out.empty(),
           "refine: --features, --matches, --images and --out are required");
  SG_CHECK(min_match_score >= 0 && min_match_score <= 1, "refine: --min-match-score must lie in [0, 1], got ",
           min_match_score);
  refinement.Check();
  CheckOutputIsNotAnInput("--out", out, {{"--features", features}, {"--matches", matches}});
}

RefineSummary RunRefine(const RefineOptions& o) {
  o.Check();
  const auto start = std::chrono::steady_clock::now();
  const FeatureFileReader features(o.features);
  std::vector<ImagePair> pairs;
  if (!o.pairs.empty()) {
    pairs = CleanPairs(ReadPairsFile(o.pairs), nullptr);
  } else {
    const std::vector<std::string> names = features.ImageNames();
    for (size_t a = 0; a < names.size(); ++a) {
      for (size_t b = a + 1; b < names.size(); ++b) pairs.emplace_back(names[a], names[b]);
    }
  }
  // The images of the pairs, in first-seen order.
  std::map<std::string, int> index;
  std::vector<std::string> names;
  for (const ImagePair& p : pairs) {
    for (const std::string* name : {&p.first, &p.second}) {
      if (index.emplace(*name, static_cast<int>(names.size())).second) names.push_back(*name);
    }
  }
  std::vector<ImageFeatures> image_features;
  std::vector<size_t> counts;
  for (const std::string& name : names) {
    SG_CHECK(features.Has(name), o.features, ": image '", name, "' of the pairs has no features");
    image_features.push_back(features.Read(name));
    counts.push_back(image_features.back().Size());
  }
  const H5File matches_file(o.matches, H5Mode::kReadOnly);
  TrackGraph graph(counts);
  RefineSummary summary;
  for (const ImagePair& p : pairs) {
    const int i0 = index.at(p.first), i1 = index.at(p.second);
    const auto m = ReadPairMatches(matches_file, p.first, p.second, counts[i0], counts[i1]);
    if (!m) {
      SG_CHECK(o.pairs.empty(), o.matches, ": pair ", p.first, " ", p.second, " of ", o.pairs, " has no matches");
      continue;
    }
    ++summary.num_pairs;
    for (size_t k = 0; k < m->matches0.size(); ++k) {
      if (m->matches0[k] < 0) continue;
      if (!m->scores0.empty() && m->scores0[k] < o.min_match_score) continue;
      graph.AddMatch(i0, static_cast<int>(k), i1, m->matches0[k]);
    }
  }
  const std::vector<Track> tracks = graph.Tracks(o.refinement.max_track_size, &summary.tracks);
  // The images are read one at a time as the refiner asks for them (it keeps windows, not images).
  const auto load_image = [&](size_t i) {
    cv::Mat image = ReadGrayImage(o.images + "/" + names[i]);
    SG_CHECK(image_features[i].width <= 0 ||
                 (image.cols == image_features[i].width && image.rows == image_features[i].height),
             o.images, "/", names[i], " is ", image.cols, "x", image.rows, " but ", o.features, " says ",
             image_features[i].width, "x", image_features[i].height);
    return image;
  };
  summary.num_images = names.size();
  summary.refinement = RefineKeypoints(names.size(), load_image, image_features, tracks, o.refinement);

  // Every image of the input file goes out; the refined ones with their new keypoints.
  const std::string tmp = o.out + ".tmp";
  {
    H5File out(tmp, H5Mode::kCreate);
    H5File in(o.features, H5Mode::kReadOnly);
    for (const std::string& name : features.ImageNames()) {
      const auto it = index.find(name);
      std::map<std::string, std::string> attributes;
      for (const char* key : {"extractor", "options"}) {
        const std::string value = in.ReadStringAttribute(name, key);
        if (!value.empty()) attributes[key] = value;
      }
      if (it == index.end()) {
        out.CopyFrom(in, name);
        continue;
      }
      attributes["refined"] = "sceneglue refine: max shift " + std::to_string(o.refinement.max_shift_px) + " px";
      WriteImageFeatures(out, name, image_features[it->second], attributes);
    }
    out.Flush();
  }
  std::filesystem::rename(tmp, o.out);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace sceneglue
