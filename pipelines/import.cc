// `sceneglue import`: features.h5 / matches.h5 into a COLMAP database.
#include "pipelines/import.h"

#include <algorithm>
#include <iostream>
#include <memory>
#include <set>
#include "colmap_bridge/colmap_runner.h"
#include "colmap_bridge/database.h"
#include "colmap_bridge/database_import.h"
#include "features/feature_file.h"
#include "features/image_list.h"
#include "features/match_file.h"
#include "pairs/pair_file.h"
#include "pairs/pair_generation.h"
#include "pairs/vlad_retrieval.h"
#include "pipelines/sfm.h"
#include "scene/intrinsics_list.h"
#include "scene/model_io.h"
#include "util/error.h"
#include "util/file_utils.h"

namespace sceneglue {
void ImportStepOptions::Check() const {
  SG_CHECK(!database.empty() && !features.empty() && !matches.empty(),
           "import: --database, --features and --matches are required");
  SG_CHECK(min_match_score >= 0 && min_match_score <= 1, "import: --min-match-score must be in [0, 1], got ",
           min_match_score);
}

ImportSummary RunImport(const ImportStepOptions& o) {
  o.Check();
  CheckOutputIsNotAnInput(
      "--database", o.database,
      {{"--features", o.features}, {"--matches", o.matches}, {"--pairs", o.pairs}, {"--intrinsics", o.intrinsics}});
  // A new database gets the layout asked for, else the installed COLMAP's;
  // an existing one keeps its own.
  const DatabaseFormat format = o.colmap_version.empty() ? DatabaseFormatOfInstalledColmap(o.colmap)
                                                         : DatabaseFormatForColmapVersion(o.colmap_version);
  ColmapDatabase database(o.database, format);
  std::cout << "database " << o.database << ": COLMAP " << LayoutName(database.Layout()) << " layout\n";
  const FeatureFileReader features(o.features);
  ImportOptions import;
  import.camera_mode = o.camera_mode;
  if (!o.intrinsics.empty()) import.intrinsics = ReadIntrinsicsList(o.intrinsics);
  import.min_match_score = o.min_match_score;
  import.matches_as_inliers = o.skip_verification;
  import.overwrite_matches = o.overwrite;
  import.only_new = o.only_new;
  std::vector<ImagePair> pairs;
  if (!o.pairs.empty()) {
    pairs = CleanPairs(ReadPairsFile(o.pairs), nullptr);
  } else {
    // Every pair of the features' images that the matches file holds.
    const H5File file(o.matches, H5Mode::kReadOnly);
    const std::vector<std::string> names = features.ImageNames();
    for (const ImagePair& pair : ExhaustivePairs(names)) {
      if (ReadPairMatches(file, pair.first, pair.second, features.Read(pair.first).Size(),
                          features.Read(pair.second).Size())) {
        pairs.push_back(pair);
      }
    }
  }
  std::vector<std::string> names;
  {
    std::set<std::string> seen;
    for (const auto& [a, b] : pairs) {
      for (const std::string* n : {&a, &b}) {
        if (seen.insert(*n).second) names.push_back(*n);
      }
    }
    if (o.pairs.empty()) names = features.ImageNames();
  }
  std::cout << "[1/2] images and keypoints into " << o.database << "\n";
  const ImportStats a = ImportImages(database, features, names, import);
  std::cout << "    " << a.images_added << " images added (" << a.images_existing << " already there), "
            << a.cameras_added << " cameras\n";
  std::cout << "[2/2] matches of " << pairs.size() << " pairs\n";
  const ImportStats b = ImportMatches(database, o.matches, pairs, import);
  std::cout << "    " << b.pairs_written << " pairs, " << b.matches_written << " matches"
            << (o.skip_verification ? " (also written as verified inliers)" : "") << "\n";
  std::cout << "done: run `colmap matches_importer --database_path " << o.database
            << " --match_list_path PAIRS --match_type pairs"
            << (LayoutIsColmap38(database.Layout()) ? " --SiftMatching.use_gpu 0" : "") << "` (COLMAP "
            << LayoutName(database.Layout()) << ") to verify, then `colmap mapper`\n";
  return {a.images_added, a.cameras_added, b.pairs_written, b.matches_written};
}

}  // namespace sceneglue
