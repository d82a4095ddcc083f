// The names users type for the choices every command shares (matcher,
// precision, verification, mapper, camera mode, pair method, extractor), as
// enums with one parser each: an unknown name is an Error that lists the
// known ones. The CLI registrars (apps/option_registrars.h) offer exactly
// these names, and every options struct's Check() parses them.
#pragma once

#include <string>
#include <vector>

namespace sceneglue {

enum class MatcherKind { kSceneGlue, kNearestNeighbor };
MatcherKind ParseMatcherKind(const std::string& name);
std::vector<std::string> MatcherKindNames();

// Validated here without libtorch; matcher/precision.h resolves "auto".
enum class PrecisionChoice { kAuto, kFloat32, kBFloat16 };
PrecisionChoice ParsePrecisionChoice(const std::string& name);
std::vector<std::string> PrecisionChoiceNames();

// Each command accepts a subset (sfm: colmap | ours | none; colmap-match:
// auto | colmap | ours; triangulate: poses | colmap | none).
enum class VerificationMethod { kAuto, kColmap, kOurs, kPoses, kNone };
VerificationMethod ParseVerificationMethod(const std::string& name, const std::vector<VerificationMethod>& allowed);
std::vector<std::string> VerificationMethodNames(const std::vector<VerificationMethod>& allowed);

enum class MapperKind { kIncremental, kHierarchical };
MapperKind ParseMapperKind(const std::string& name);
std::vector<std::string> MapperKindNames();

// `pairs` offers all five; `sfm --pairs-from` the first three.
enum class PairMethod { kExhaustive, kSequential, kRetrieval, kCovisibility, kPoses };
PairMethod ParsePairMethod(const std::string& name, const std::vector<PairMethod>& allowed);
std::vector<std::string> PairMethodNames(const std::vector<PairMethod>& allowed);
const std::vector<PairMethod>& ImagePairMethods();  // exhaustive, sequential, retrieval

enum class ExtractorConf { kSift, kSuperPointMs };
ExtractorConf ParseExtractorConf(const std::string& name);
std::vector<std::string> ExtractorConfNames();

// colmap_bridge/database_import.h's CameraMode, by name.
std::vector<std::string> CameraModeNames();

}  // namespace sceneglue
