#include "pipelines/verify.h"

#include <algorithm>
#include <map>
#include <optional>
#include <string>

#include "colmap_bridge/database.h"
#include "colmap_bridge/geometric_verification.h"
#include "pipelines/option_vocabulary.h"
#include "util/error.h"
#include "util/option_table.h"

namespace sceneglue {
namespace {

const std::vector<VerificationMethod> kVerifyMethods = {VerificationMethod::kColmap, VerificationMethod::kOurs,
                                                        VerificationMethod::kNone};

}  // namespace

void VerifyOptions::Check() const {
  SG_CHECK(!database.empty() && !pairs_file.empty(), "verify: a database and a pair file are required");
  SG_CHECK(keep_previous_below_share >= 0 && keep_previous_below_share <= 1,
           "verify: the share below which a pair keeps its previous geometry must lie in [0, 1], got ",
           keep_previous_below_share);
  SG_CHECK(std::count(kVerifyMethods.begin(), kVerifyMethods.end(), method), "verify: method ", NameOf(method),
           " is not one of ", JoinChoices(VerificationMethodNames(kVerifyMethods), " | "));
  thresholds.Check();
}

VerifySummary RunVerify(const VerifyOptions& o, const ColmapRunner* colmap) {
  o.Check();
  const VerificationMethod method = o.method;
  const std::vector<ImagePair> pairs = ReadPairsFile(o.pairs_file);
  // The geometries replaced, by image ids, while a pair may still fall back to its own.
  std::map<std::pair<uint32_t, uint32_t>, TwoViewGeometry> previous;
  if (o.replace_existing) {
    ColmapDatabase database(o.database);
    std::map<std::string, uint32_t> ids;
    for (const DatabaseImage& image : database.ReadImages()) ids[image.name] = image.image_id;
    ColmapDatabase::Transaction transaction(database);
    for (const auto& [a, b] : pairs) {
      const auto ia = ids.find(a), ib = ids.find(b);
      SG_CHECK(ia != ids.end() && ib != ids.end(), o.pairs_file, ": pair ", a, " ", b, " names an image not in ",
               o.database);
      if (o.keep_previous_below_share > 0) {
        std::optional<TwoViewGeometry> geometry = database.ReadTwoViewGeometry(ia->second, ib->second);
        if (geometry && !geometry->inlier_matches.empty()) previous[{ia->second, ib->second}] = std::move(*geometry);
      }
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
  if (!previous.empty()) {
    ColmapDatabase::Transaction transaction(database);
    for (const auto& [ids, geometry] : previous) {
      const std::optional<TwoViewGeometry> now = database.ReadTwoViewGeometry(ids.first, ids.second);
      const size_t kept = now ? now->inlier_matches.size() : 0;
      if (kept >= o.keep_previous_below_share * geometry.inlier_matches.size()) continue;
      database.WriteTwoViewGeometry(ids.first, ids.second, geometry, /*overwrite=*/true);
      ++summary.kept_previous;
    }
    transaction.Commit();
  }
  for (ImagePairId id : database.ReadTwoViewGeometryPairIds()) {
    const auto [a, b] = ImageIdsFromPairId(id);
    const size_t n = database.ReadTwoViewGeometry(a, b)->inlier_matches.size();
    summary.verified += n >= static_cast<size_t>(o.thresholds.min_num_inliers);
    summary.inliers += n;
  }
  return summary;
}

}  // namespace sceneglue
