// pipelines/option_vocabulary.h and the options' Check(): every known name
// parses, unknown names are errors that list the known ones, and each step's
// Check() rejects bad values before any work.
#include <gtest/gtest.h>

#include <string>

#include "pipelines/colmap_match.h"
#include "pipelines/extract.h"
#include "pipelines/match.h"
#include "pipelines/option_tables.h"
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

// Names are parsed once, at the boundary (the option tables): an unknown one
// never reaches a struct. Each step's Check() refuses the values of the
// vocabulary that are not its own, and bad numbers.
TEST(OptionVocabulary, NamesAreParsedAtTheBoundaryAndEveryStepChecksItsOptions) {
  MatchOptions match;
  match.pairs = "p.txt";
  match.features = "f.h5";
  match.out = "m.h5";
  EXPECT_NO_THROW(match.Check());
  EXPECT_EQ(ErrorOf([&] { MatchOptionTable().FindKeyword("matcher")->Set(match, std::string("lightglue")); }),
            "--matcher (matcher): expected one of sceneglue | nn, got lightglue");
  MatchOptionTable().FindKeyword("matcher")->Set(match, std::string("nn"));
  EXPECT_EQ(match.matcher, MatcherKind::kNearestNeighbor);
  match.ratio = 1.5;
  EXPECT_NE(ErrorOf([&] { match.Check(); }).find("--ratio must be in [0, 1]"), std::string::npos);

  ExtractOptions extract;
  extract.images = "images";
  extract.out = "f.h5";
  EXPECT_NO_THROW(extract.Check());
  EXPECT_NE(ErrorOf([&] { ExtractOptionTable().FindKeyword("conf")->Set(extract, std::string("orb")); }).find("orb"),
            std::string::npos);
  extract.max_keypoints = 0;
  EXPECT_NE(ErrorOf([&] { extract.Check(); }).find("--max-keypoints"), std::string::npos);

  PairsOptions pairs;
  EXPECT_NE(ErrorOf([&] {
              PairsOptionTable().FindKeyword("method")->Set(pairs, std::string("random"));
            }).find("expected one of exhaustive | sequential | retrieval | covisibility | poses"),
            std::string::npos);

  SfmOptions sfm;
  sfm.images = ".";
  sfm.out = "ws";
  EXPECT_NO_THROW(sfm.Check());
  EXPECT_NE(ErrorOf([&] { SfmOptionTable().FindKeyword("mapper")->Set(sfm, std::string("global")); }).find("global"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              SfmOptionTable().FindKeyword("verification")->Set(sfm, std::string("poses"));
            }).find("expected one of colmap | ours | none"),
            std::string::npos);
  sfm.verification = VerificationMethod::kPoses;  // triangulate's, not sfm's: refused by Check() too
  EXPECT_NE(ErrorOf([&] { sfm.Check(); }).find("--verification must be colmap, ours or none, got poses"),
            std::string::npos);

  TriangulateOptions triangulate;
  triangulate.reference = triangulate.images = triangulate.pairs = "x";
  triangulate.features = triangulate.matches = triangulate.out = "x";
  EXPECT_NO_THROW(triangulate.Check());
  triangulate.verification = VerificationMethod::kOurs;
  EXPECT_NE(ErrorOf([&] { triangulate.Check(); }).find("poses, colmap or none, got ours"), std::string::npos);

  ColmapMatchOptions colmap_match;
  colmap_match.database_path = "db";
  EXPECT_NE(ErrorOf([&] { colmap_match.Check(); }).find("exactly one of --exhaustive"), std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ColmapMatchOptionTable().FindKeyword("precision")->Set(colmap_match, std::string("int8"));
            }).find("expected one of auto | fp32 | bf16, got int8"),
            std::string::npos);
}

TEST(OptionVocabulary, EveryValueHasTheNameItParsesFrom) {
  for (const auto& [value, name] : MatcherKinds()) EXPECT_EQ(ParseMatcherKind(NameOf(value)), value) << name;
  for (const auto& [value, name] : MapperKinds()) EXPECT_EQ(NameOf(value), name);
  for (const auto& [value, name] : PairMethods({})) EXPECT_EQ(ParsePairMethod(NameOf(value), {}), value);
  for (const auto& [value, name] : CameraModes()) EXPECT_EQ(ParseCameraMode(name), value);
  EXPECT_EQ(NameOf(KeypointSelection::kCandidates), "candidates");
  EXPECT_EQ(NameOf(PoseNameFormat::kCamera), "camera");
  EXPECT_EQ(VerificationMethods({VerificationMethod::kNone, VerificationMethod::kColmap}).front().second, "none");
}

}  // namespace
}  // namespace sceneglue
