// The names users type for the choices every command shares (matcher,
// precision, verification, mapper, camera mode, pair method, extractor), as
// enums with one parser each: an unknown name is an Error that lists the
// known ones. The CLI registrars (apps/option_registrars.h) offer exactly
// these names, and every options struct's Check() parses them.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "colmap_bridge/database_import.h"

namespace sceneglue {

// A choice's values with their names, in the order help texts list them
// (util/option_table.h's AddChoice takes one).
template <typename E>
using Vocabulary = std::vector<std::pair<E, std::string>>;

enum class MatcherKind { kSceneGlue, kNearestNeighbor };
MatcherKind ParseMatcherKind(const std::string& name);
std::vector<std::string> MatcherKindNames();
const Vocabulary<MatcherKind>& MatcherKinds();
std::string NameOf(MatcherKind matcher);

// Validated here without libtorch; matcher/precision.h resolves "auto".
enum class PrecisionChoice { kAuto, kFloat32, kBFloat16 };
PrecisionChoice ParsePrecisionChoice(const std::string& name);
std::vector<std::string> PrecisionChoiceNames();
const Vocabulary<PrecisionChoice>& PrecisionChoices();
std::string NameOf(PrecisionChoice precision);

// Each command accepts a subset (sfm: colmap | ours | none; colmap-match:
// auto | colmap | ours; triangulate: poses | colmap | none).
enum class VerificationMethod { kAuto, kColmap, kOurs, kPoses, kNone };
VerificationMethod ParseVerificationMethod(const std::string& name, const std::vector<VerificationMethod>& allowed);
std::vector<std::string> VerificationMethodNames(const std::vector<VerificationMethod>& allowed);
Vocabulary<VerificationMethod> VerificationMethods(const std::vector<VerificationMethod>& allowed);
std::string NameOf(VerificationMethod method);

enum class MapperKind { kIncremental, kHierarchical };
MapperKind ParseMapperKind(const std::string& name);
std::vector<std::string> MapperKindNames();
const Vocabulary<MapperKind>& MapperKinds();
std::string NameOf(MapperKind mapper);

// `pairs` offers all five; `sfm --pairs-from` the first three.
enum class PairMethod { kExhaustive, kSequential, kRetrieval, kCovisibility, kPoses };
PairMethod ParsePairMethod(const std::string& name, const std::vector<PairMethod>& allowed);
std::vector<std::string> PairMethodNames(const std::vector<PairMethod>& allowed);
const std::vector<PairMethod>& ImagePairMethods();  // exhaustive, sequential, retrieval
Vocabulary<PairMethod> PairMethods(const std::vector<PairMethod>& allowed);
std::string NameOf(PairMethod method);

enum class ExtractorConf { kSift, kSuperPointMs };
ExtractorConf ParseExtractorConf(const std::string& name);
std::vector<std::string> ExtractorConfNames();
Vocabulary<ExtractorConf> ExtractorConfs(const std::vector<ExtractorConf>& allowed);
std::string NameOf(ExtractorConf conf);

// Which keypoints a keypoint budget keeps (pipelines/match.h).
enum class KeypointSelection { kStrongest, kCandidates };
const Vocabulary<KeypointSelection>& KeypointSelections();
std::string NameOf(KeypointSelection selection);

// How localize writes query names: basename, camera (parent/basename), full.
enum class PoseNameFormat { kBasename, kCamera, kFull };
const Vocabulary<PoseNameFormat>& PoseNameFormats();
std::string NameOf(PoseNameFormat format);

// colmap_bridge/database_import.h's CameraMode, by name.
std::vector<std::string> CameraModeNames();
const Vocabulary<CameraMode>& CameraModes();
std::string NameOf(CameraMode mode);

}  // namespace sceneglue
