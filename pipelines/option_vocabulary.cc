#include "pipelines/option_vocabulary.h"

#include <algorithm>
#include <utility>

#include "util/error.h"

namespace sceneglue {
namespace {

template <typename E>
using NameTable = std::vector<std::pair<E, const char*>>;

// In the order of `allowed` (a command's own order), else the table's.
template <typename E>
std::vector<std::string> Names(const NameTable<E>& table, const std::vector<E>& allowed) {
  std::vector<std::string> names;
  if (allowed.empty()) {
    for (const auto& [value, name] : table) names.emplace_back(name);
    return names;
  }
  for (const E wanted : allowed) {
    for (const auto& [value, name] : table) {
      if (value == wanted) names.emplace_back(name);
    }
  }
  return names;
}

template <typename E>
E Parse(const NameTable<E>& table, const std::vector<E>& allowed, const char* what, const std::string& text) {
  for (const auto& [value, name] : table) {
    if (text == name && (allowed.empty() || std::count(allowed.begin(), allowed.end(), value))) return value;
  }
  std::string known;
  for (const std::string& name : Names(table, allowed)) known += (known.empty() ? "" : " | ") + name;
  SG_THROW("unknown ", what, " '", text, "' (", known, ")");
}

const NameTable<MatcherKind> kMatchers = {{MatcherKind::kSceneGlue, "sceneglue"},
                                          {MatcherKind::kNearestNeighbor, "nn"}};
const NameTable<PrecisionChoice> kPrecisions = {
    {PrecisionChoice::kAuto, "auto"}, {PrecisionChoice::kFloat32, "fp32"}, {PrecisionChoice::kBFloat16, "bf16"}};
const NameTable<VerificationMethod> kVerifications = {{VerificationMethod::kAuto, "auto"},
                                                      {VerificationMethod::kColmap, "colmap"},
                                                      {VerificationMethod::kOurs, "ours"},
                                                      {VerificationMethod::kPoses, "poses"},
                                                      {VerificationMethod::kNone, "none"}};
const NameTable<MapperKind> kMappers = {{MapperKind::kIncremental, "incremental"},
                                        {MapperKind::kHierarchical, "hierarchical"}};
const NameTable<PairMethod> kPairMethods = {{PairMethod::kExhaustive, "exhaustive"},
                                            {PairMethod::kSequential, "sequential"},
                                            {PairMethod::kRetrieval, "retrieval"},
                                            {PairMethod::kCovisibility, "covisibility"},
                                            {PairMethod::kPoses, "poses"}};
const NameTable<ExtractorConf> kExtractors = {{ExtractorConf::kSift, "sift"},
                                              {ExtractorConf::kSuperPointMs, "superpoint_ms"}};
const NameTable<KeypointSelection> kKeypointSelections = {{KeypointSelection::kStrongest, "strongest"},
                                                          {KeypointSelection::kCandidates, "candidates"}};
const NameTable<PoseNameFormat> kPoseNameFormats = {
    {PoseNameFormat::kBasename, "basename"}, {PoseNameFormat::kCamera, "camera"}, {PoseNameFormat::kFull, "full"}};
const NameTable<CameraMode> kCameraModes = {
    {CameraMode::kSingle, "single"}, {CameraMode::kPerFolder, "per-folder"}, {CameraMode::kPerImage, "per-image"}};

template <typename E>
Vocabulary<E> VocabularyOf(const NameTable<E>& table, const std::vector<E>& allowed) {
  Vocabulary<E> vocabulary;
  const std::vector<std::string> names = Names(table, allowed);
  for (const std::string& name : names) {
    for (const auto& [value, table_name] : table) {
      if (name == table_name) vocabulary.emplace_back(value, name);
    }
  }
  return vocabulary;
}

template <typename E>
std::string NameIn(const NameTable<E>& table, E value) {
  for (const auto& [v, name] : table) {
    if (v == value) return name;
  }
  SG_THROW("option vocabulary: a value without a name (", static_cast<int>(value), ")");
}

}  // namespace

MatcherKind ParseMatcherKind(const std::string& name) { return Parse(kMatchers, {}, "matcher", name); }
std::vector<std::string> MatcherKindNames() { return Names(kMatchers, {}); }

PrecisionChoice ParsePrecisionChoice(const std::string& name) { return Parse(kPrecisions, {}, "precision", name); }
std::vector<std::string> PrecisionChoiceNames() { return Names(kPrecisions, {}); }

VerificationMethod ParseVerificationMethod(const std::string& name, const std::vector<VerificationMethod>& allowed) {
  return Parse(kVerifications, allowed, "verification", name);
}
std::vector<std::string> VerificationMethodNames(const std::vector<VerificationMethod>& allowed) {
  return Names(kVerifications, allowed);
}

MapperKind ParseMapperKind(const std::string& name) { return Parse(kMappers, {}, "mapper", name); }
std::vector<std::string> MapperKindNames() { return Names(kMappers, {}); }

PairMethod ParsePairMethod(const std::string& name, const std::vector<PairMethod>& allowed) {
  return Parse(kPairMethods, allowed, "pair method", name);
}
std::vector<std::string> PairMethodNames(const std::vector<PairMethod>& allowed) {
  return Names(kPairMethods, allowed);
}
const std::vector<PairMethod>& ImagePairMethods() {
  static const std::vector<PairMethod> methods = {PairMethod::kExhaustive, PairMethod::kSequential,
                                                  PairMethod::kRetrieval};
  return methods;
}

ExtractorConf ParseExtractorConf(const std::string& name) { return Parse(kExtractors, {}, "extractor", name); }
std::vector<std::string> ExtractorConfNames() { return Names(kExtractors, {}); }

std::vector<std::string> CameraModeNames() { return Names(kCameraModes, {}); }

const Vocabulary<MatcherKind>& MatcherKinds() {
  static const Vocabulary<MatcherKind> v = VocabularyOf(kMatchers, {});
  return v;
}
const Vocabulary<PrecisionChoice>& PrecisionChoices() {
  static const Vocabulary<PrecisionChoice> v = VocabularyOf(kPrecisions, {});
  return v;
}
Vocabulary<VerificationMethod> VerificationMethods(const std::vector<VerificationMethod>& allowed) {
  return VocabularyOf(kVerifications, allowed);
}
const Vocabulary<MapperKind>& MapperKinds() {
  static const Vocabulary<MapperKind> v = VocabularyOf(kMappers, {});
  return v;
}
Vocabulary<PairMethod> PairMethods(const std::vector<PairMethod>& allowed) {
  return VocabularyOf(kPairMethods, allowed);
}
Vocabulary<ExtractorConf> ExtractorConfs(const std::vector<ExtractorConf>& allowed) {
  return VocabularyOf(kExtractors, allowed);
}
const Vocabulary<KeypointSelection>& KeypointSelections() {
  static const Vocabulary<KeypointSelection> v = VocabularyOf(kKeypointSelections, {});
  return v;
}
const Vocabulary<PoseNameFormat>& PoseNameFormats() {
  static const Vocabulary<PoseNameFormat> v = VocabularyOf(kPoseNameFormats, {});
  return v;
}
const Vocabulary<CameraMode>& CameraModes() {
  static const Vocabulary<CameraMode> v = VocabularyOf(kCameraModes, {});
  return v;
}

std::string NameOf(MatcherKind matcher) { return NameIn(kMatchers, matcher); }
std::string NameOf(PrecisionChoice precision) { return NameIn(kPrecisions, precision); }
std::string NameOf(VerificationMethod method) { return NameIn(kVerifications, method); }
std::string NameOf(MapperKind mapper) { return NameIn(kMappers, mapper); }
std::string NameOf(PairMethod method) { return NameIn(kPairMethods, method); }
std::string NameOf(ExtractorConf conf) { return NameIn(kExtractors, conf); }
std::string NameOf(KeypointSelection selection) { return NameIn(kKeypointSelections, selection); }
std::string NameOf(PoseNameFormat format) { return NameIn(kPoseNameFormats, format); }
std::string NameOf(CameraMode mode) { return NameIn(kCameraModes, mode); }

}  // namespace sceneglue
