// pipelines/option_vocabulary.h and the options' Check(): every known name
// parses, unknown names are errors that list the known ones, and each step's
// Check() rejects bad values before any work.
#include <gtest/gtest.h>

#include <string>

#include "pipelines/colmap_match.h"
#include "pipelines/extract.h"
#include "pipelines/match.h"
#include "pipelines/option_vocabulary.h"
#include "pipelines/pairs.h"
#include "pipelines/sfm.h"
#include "pipelines/triangulate.h"
#include "util/error.h"

namespace sceneglue {
namespace {

template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(OptionVocabulary, EveryNameRoundTripsAndUnknownNamesListTheKnownOnes) {
  for (const std::string& name : MatcherKindNames()) EXPECT_NO_THROW(ParseMatcherKind(name));
  EXPECT_EQ(ParseMatcherKind("nn"), MatcherKind::kNearestNeighbor);
  EXPECT_EQ(ErrorOf([] { ParseMatcherKind("superglue"); }), "unknown matcher 'superglue' (sceneglue | nn)");
  EXPECT_EQ(ParsePrecisionChoice("bf16"), PrecisionChoice::kBFloat16);
  EXPECT_EQ(ErrorOf([] { ParsePrecisionChoice("fp16"); }), "unknown precision 'fp16' (auto | fp32 | bf16)");
  EXPECT_EQ(ParseMapperKind("hierarchical"), MapperKind::kHierarchical);
  EXPECT_EQ(ParseExtractorConf("superpoint_ms"), ExtractorConf::kSuperPointMs);
  EXPECT_EQ(PairMethodNames({}).size(), 5u);
  EXPECT_EQ(PairMethodNames(ImagePairMethods()), (std::vector<std::string>{"exhaustive", "sequential", "retrieval"}));
  EXPECT_EQ(ErrorOf([] { ParsePairMethod("poses", ImagePairMethods()); }),
            "unknown pair method 'poses' (exhaustive | sequential | retrieval)");
  const std::vector<VerificationMethod> sfm = {VerificationMethod::kColmap, VerificationMethod::kOurs,
                                               VerificationMethod::kNone};
  EXPECT_EQ(ParseVerificationMethod("ours", sfm), VerificationMethod::kOurs);
  EXPECT_EQ(ErrorOf([] { ParseVerificationMethod("poses", {VerificationMethod::kAuto}); }),
            "unknown verification 'poses' (auto)");
  EXPECT_EQ(CameraModeNames(), (std::vector<std::string>{"single", "per-folder", "per-image"}));
}

TEST(OptionVocabulary, EveryStepChecksItsOptions) {
  MatchOptions match;
  match.pairs = "p.txt";
  match.features = "f.h5";
  match.out = "m.h5";
  EXPECT_NO_THROW(match.Check());
  match.matcher = "lightglue";
  EXPECT_NE(ErrorOf([&] { match.Check(); }).find("unknown matcher 'lightglue'"), std::string::npos);
  match.matcher = "nn";
  match.ratio = 1.5;
  EXPECT_NE(ErrorOf([&] { match.Check(); }).find("--ratio must be in [0, 1]"), std::string::npos);

  ExtractOptions extract;
  extract.images = "images";
  extract.out = "f.h5";
  EXPECT_NO_THROW(extract.Check());
  extract.conf = "orb";
  EXPECT_NE(ErrorOf([&] { extract.Check(); }).find("unknown extractor 'orb'"), std::string::npos);
  extract.conf = "sift";
  extract.max_keypoints = 0;
  EXPECT_NE(ErrorOf([&] { extract.Check(); }).find("--max-keypoints"), std::string::npos);

  PairsOptions pairs;
  pairs.method = "random";
  pairs.out = "p.txt";
  EXPECT_NE(ErrorOf([&] { pairs.Check(); }).find("unknown pair method 'random'"), std::string::npos);

  SfmOptions sfm;
  sfm.images = ".";
  sfm.out = "ws";
  EXPECT_NO_THROW(sfm.Check());
  sfm.mapper = "global";
  EXPECT_NE(ErrorOf([&] { sfm.Check(); }).find("unknown mapper 'global'"), std::string::npos);
  sfm.mapper = "incremental";
  sfm.verification = "poses";  // triangulate's, not sfm's
  EXPECT_NE(ErrorOf([&] { sfm.Check(); }).find("unknown verification 'poses' (colmap | ours | none)"),
            std::string::npos);

  TriangulateOptions triangulate;
  triangulate.reference = triangulate.images = triangulate.pairs = "x";
  triangulate.features = triangulate.matches = triangulate.out = "x";
  EXPECT_NO_THROW(triangulate.Check());
  triangulate.verification = "ours";
  EXPECT_NE(ErrorOf([&] { triangulate.Check(); }).find("(poses | colmap | none)"), std::string::npos);

  ColmapMatchOptions colmap_match;
  colmap_match.database_path = "db";
  EXPECT_NE(ErrorOf([&] { colmap_match.Check(); }).find("exactly one of --exhaustive"), std::string::npos);
  colmap_match.exhaustive = true;
  colmap_match.match.precision = "int8";
  EXPECT_NE(ErrorOf([&] { colmap_match.Check(); }).find("unknown precision 'int8'"), std::string::npos);
}

}  // namespace
}  // namespace sceneglue
