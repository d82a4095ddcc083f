#include "pipelines/verify.h"

#include <map>
#include <string>

#include "colmap_bridge/database.h"
#include "colmap_bridge/geometric_verification.h"
#include "pipelines/option_vocabulary.h"
#include "util/error.h"

namespace sceneglue {
namespace {

const std::vector<VerificationMethod> kVerifyMethods = {VerificationMethod::kColmap, VerificationMethod::kOurs,
                                                        VerificationMethod::kNone};

}  // namespace

void VerifyOptions::Check() const {
  SG_CHECK(!database.empty() && !pairs_file.empty(), "verify: a database and a pair file are required");
  ParseVerificationMethod(method, kVerifyMethods);
  thresholds.Check();
}

VerifySummary RunVerify(const VerifyOptions& o, const ColmapRunner* colmap) {
  o.Check();
  const VerificationMethod method = ParseVerificationMethod(o.method, kVerifyMethods);
  const std::vector<ImagePair> pairs = ReadPairsFile(o.pairs_file);
  if (o.replace_existing) {
    ColmapDatabase database(o.database);
    std::map<std::string, uint32_t> ids;
    for (const DatabaseImage& image : database.ReadImages()) ids[image.name] = image.image_id;
    ColmapDatabase::Transaction transaction(database);
    for (const auto& [a, b] : pairs) {
      const auto ia = ids.find(a), ib = ids.find(b);
      SG_CHECK(ia != ids.end() && ib != ids.end(), o.pairs_file, ": pair ", a, " ", b, " names an image not in ",
               o.database);
      database.DeleteTwoViewGeometry(ia->second, ib->second);
    }
    transaction.Commit();
  }
  if (method == VerificationMethod::kColmap) {
    SG_CHECK(colmap != nullptr, "verify: method colmap needs the colmap binary");
    colmap->VerifyMatches(o.database, o.pairs_file, o.thresholds);
  }
  ColmapDatabase database(o.database);
  if (method == VerificationMethod::kOurs) {
    RobustVerificationOptions r;
    r.max_error = o.thresholds.max_error;
    r.max_num_trials = o.thresholds.max_num_trials;
    r.min_num_inliers = o.thresholds.min_num_inliers;
    r.use_essential = o.use_essential;
    VerifyMatchesRobust(database, pairs, r);
  }
  VerifySummary summary;
  summary.pairs = pairs.size();
  for (ImagePairId id : database.ReadTwoViewGeometryPairIds()) {
    const auto [a, b] = ImageIdsFromPairId(id);
    const size_t n = database.ReadTwoViewGeometry(a, b)->inlier_matches.size();
    summary.verified += n >= static_cast<size_t>(o.thresholds.min_num_inliers);
    summary.inliers += n;
  }
  return summary;
}

}  // namespace sceneglue
