// `sceneglue pairs`: write an HLoc pair file.
#include "pipelines/pairs.h"
#include "pipelines/option_vocabulary.h"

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
namespace {

std::vector<std::string> Names(const PairsOptions& o, const std::string& list) {
  if (!list.empty()) return ReadImageList(list);
  SG_CHECK(!o.images.empty(), "pairs ", NameOf(o.method), ": give --images DIR or --image-list FILE");
  return ListImages(o.images);
}

}  // namespace

void PairsOptions::Check() const {
  SG_CHECK(!out.empty(), "pairs: --out is required");
  SG_CHECK(num_matched >= 1 && loop_closure >= 0 && clusters >= 2,
           "pairs: --num-matched must be >= 1, --loop-closure >= 0 and --clusters >= 2");
  SG_CHECK(max_angle >= 0 && max_angle <= 180, "pairs: --max-angle must be in [0, 180], got ", max_angle);
}

std::vector<ImagePair> RunPairs(const PairsOptions& o) {
  o.Check();
  std::vector<ImagePair> pairs;
  if (o.method == PairMethod::kExhaustive) {
    const std::vector<std::string> names = Names(o, o.image_list);
    pairs = o.ref_list.empty() ? ExhaustivePairs(names) : ExhaustivePairs(names, ReadImageList(o.ref_list));
  } else if (o.method == PairMethod::kSequential) {
    SequentialPairsOptions s;
    s.overlap = o.num_matched;
    s.quadratic_overlap = o.quadratic;
    const std::vector<std::string> names = Names(o, o.image_list);
    pairs = SequentialPairs(names, s);
    if (o.loop_closure > 0) {
      SG_CHECK(!o.features.empty(), "pairs sequential --loop-closure: --features is required (VLAD retrieval)");
      const FeatureFileReader features(o.features);
      VladOptions vlad;
      vlad.num_clusters = o.clusters;
      RetrievalOptions retrieval;
      retrieval.num_matched = o.loop_closure;
      pairs = MergePairs({pairs, RetrievalPairs(BuildVladIndex(features, names, vlad), names, names, retrieval)});
    }
  } else if (o.method == PairMethod::kRetrieval) {
    SG_CHECK(!o.features.empty(), "pairs retrieval: --features is required");
    const FeatureFileReader features(o.features);
    const std::vector<std::string> queries = o.image_list.empty() ? features.ImageNames() : ReadImageList(o.image_list);
    const std::vector<std::string> database = o.ref_list.empty() ? features.ImageNames() : ReadImageList(o.ref_list);
    std::vector<std::string> all = queries;
    all.insert(all.end(), database.begin(), database.end());
    std::sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    VladOptions vlad;
    vlad.num_clusters = o.clusters;
    RetrievalOptions retrieval;
    retrieval.num_matched = o.num_matched;
    pairs = RetrievalPairs(BuildVladIndex(features, all, vlad), queries, database, retrieval);
  } else {
    SG_CHECK(!o.model.empty(), "pairs ", NameOf(o.method), ": --reference (the COLMAP model) is required");
    const Reconstruction model = ReadModel(o.model);
    if (o.method == PairMethod::kCovisibility) {
      pairs = CovisibilityPairs(model, o.num_matched);
    } else {
      PosePairsOptions p;
      p.num_matched = o.num_matched;
      p.max_angle_degrees = o.max_angle;
      pairs = PosePairs(model, p);
    }
  }
  WritePairsFile(o.out, pairs);
  std::cout << "wrote " << pairs.size() << " " << NameOf(o.method) << " pairs to " << o.out << "\n";
  return pairs;
}

}  // namespace sceneglue
