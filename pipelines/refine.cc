#include "pipelines/refine.h"

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>

#include "colmap_bridge/colmap_features.h"
#include "colmap_bridge/database.h"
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
  SG_CHECK(!features.empty() && (!matches.empty() || !database.empty()) && !images.empty() && !out.empty(),
           "refine: --features, --matches (or a database), --images and --out are required");
  SG_CHECK(matches.empty() || database.empty(),
           "refine: --matches and --database exclude each other (the tracks "
           "come from one of them)");
  SG_CHECK(database.empty() || std::filesystem::exists(database), database, ": no such database");
  SG_CHECK(min_match_score >= 0 && min_match_score <= 1, "refine: --min-match-score must lie in [0, 1], got ",
           min_match_score);
  refinement.Check();
  CheckOutputIsNotAnInput("--out", out, {{"--features", features}, {"--matches", matches}, {"the database", database}});
}

namespace {

// The database's verified pairs as (name, name, inlier matches).
struct VerifiedPair {
  std::string first, second;
  std::vector<FeatureMatch> inliers;
};

std::vector<VerifiedPair> ReadVerifiedPairs(const ColmapDatabase& database) {
  std::map<uint32_t, std::string> names;
  for (const DatabaseImage& image : database.ReadImages()) names[image.image_id] = image.name;
  std::vector<VerifiedPair> pairs;
  for (const ImagePairId pair_id : database.ReadTwoViewGeometryPairIds()) {
    const auto [id1, id2] = ImageIdsFromPairId(pair_id);
    std::optional<TwoViewGeometry> geometry = database.ReadTwoViewGeometry(id1, id2);
    if (!geometry || geometry->inlier_matches.empty()) continue;
    pairs.push_back({names.at(id1), names.at(id2), std::move(geometry->inlier_matches)});
  }
  return pairs;
}

// The refined keypoints into the database (COLMAP's pixel convention; its shape columns stay).
void WriteKeypointsToDatabase(ColmapDatabase& database, const std::vector<std::string>& names,
                              const std::vector<ImageFeatures>& features, const std::string& path) {
  std::map<std::string, uint32_t> ids;
  for (const DatabaseImage& image : database.ReadImages()) ids[image.name] = image.image_id;
  ColmapDatabase::Transaction transaction(database);
  database.SaveKeypointsOnce();
  for (size_t i = 0; i < names.size(); ++i) {
    const uint32_t id = ids.at(names[i]);
    std::optional<KeypointBlob> blob = database.ReadKeypoints(id);
    SG_CHECK(blob && blob->Size() == features[i].Size(), path, ": image '", names[i], "' has ", blob ? blob->Size() : 0,
             " keypoints in the database but ", features[i].Size(), " in the features");
    SetKeypointBlobPositions(features[i], *blob);
    database.WriteKeypoints(id, *blob, /*overwrite=*/true);
  }
  transaction.Commit();
}

}  // namespace

RefineSummary RunRefine(const RefineOptions& o) {
  o.Check();
  const auto start = std::chrono::steady_clock::now();
  const FeatureFileReader features(o.features);
  std::unique_ptr<ColmapDatabase> database;
  std::vector<VerifiedPair> verified;
  std::vector<ImagePair> pairs;
  if (!o.database.empty()) {
    database = std::make_unique<ColmapDatabase>(o.database);
    verified = ReadVerifiedPairs(*database);
    SG_CHECK(!verified.empty(), o.database, ": no verified pairs (run the geometric verification first)");
    for (const VerifiedPair& p : verified) pairs.emplace_back(p.first, p.second);
  } else if (!o.pairs.empty()) {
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
    // The refiner needs no descriptors: drop them (read again per image when writing), so memory
    // holds keypoints only, not the descriptors of every image.
    std::vector<float>().swap(image_features.back().descriptors);
    counts.push_back(image_features.back().Size());
  }
  TrackGraph graph(counts);
  RefineSummary summary;
  for (const VerifiedPair& p : verified) {
    const int i0 = index.at(p.first), i1 = index.at(p.second);
    ++summary.num_pairs;
    for (const auto& [k0, k1] : p.inliers) {
      SG_CHECK(k0 < counts[i0] && k1 < counts[i1], o.database, ": pair ", p.first, " ", p.second,
               " has an inlier match (", k0, ", ", k1, ") beyond the images' keypoints");
      graph.AddMatch(i0, static_cast<int>(k0), i1, static_cast<int>(k1));
    }
  }
  if (!database) {  // the tracks from the matches file
    const H5File matches_file(o.matches, H5Mode::kReadOnly);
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
  }
  const std::vector<Track> tracks =
      graph.Tracks(o.refinement.max_track_size, &summary.tracks, o.refinement.split_inconsistent_tracks);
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

  // The database first: the features file, renamed last, marks the refinement complete.
  if (database) WriteKeypointsToDatabase(*database, names, image_features, o.database);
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
      ImageFeatures refined = features.Read(name);  // with its descriptors
      refined.keypoints = std::move(image_features[it->second].keypoints);
      WriteImageFeatures(out, name, refined, attributes);
    }
    out.Flush();
  }
  std::filesystem::rename(tmp, o.out);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace sceneglue
