// `sceneglue triangulate`: 3D points for a reference model whose poses and
// intrinsics are known (HLoc's triangulation): a database with the model's
// camera and image ids, our keypoints and matches, verification against the
// known poses, then `colmap point_triangulator` with everything fixed.
#include "pipelines/triangulate.h"
#include "pipelines/option_vocabulary.h"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include "colmap_bridge/colmap_runner.h"
#include "colmap_bridge/database.h"
#include "colmap_bridge/database_import.h"
#include "colmap_bridge/geometric_verification.h"
#include "features/feature_file.h"
#include "pairs/pair_file.h"
#include "scene/model_io.h"
#include "util/error.h"
#include "util/stage_runner.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

}  // namespace

void TriangulateOptions::Check() const {
  SG_CHECK(
      !reference.empty() && !images.empty() && !pairs.empty() && !features.empty() && !matches.empty() && !out.empty(),
      "triangulate: --reference, --images, --pairs, --features, --matches and --out are required");
  SG_CHECK(verification == VerificationMethod::kPoses || verification == VerificationMethod::kColmap ||
               verification == VerificationMethod::kNone,
           "triangulate: --verification must be poses, colmap or none, got ", NameOf(verification));
  SG_CHECK(max_error > 0, "triangulate: --max-error must be > 0, got ", max_error);
}

TriangulateSummary RunTriangulate(const TriangulateOptions& o) {
  o.Check();
  const fs::path out = o.out;
  fs::create_directories(out);
  const std::string database_path = (out / "database.db").string();
  ColmapRunnerOptions runner_options;
  runner_options.binary = o.colmap;
  runner_options.log_path = (out / "colmap.log").string();
  const ColmapRunner colmap(runner_options);
  const Reconstruction reference = ReadModel(o.reference);
  const std::vector<ImagePair> pairs = CleanPairs(ReadPairsFile(o.pairs), nullptr);
  for (const auto& [a, b] : pairs) {
    for (const std::string* name : {&a, &b}) {
      SG_CHECK(reference.FindImageByName(*name), o.pairs, ": pair ", a, " ", b, " names ", *name,
               ", which is not in the reference model ", o.reference);
    }
  }
  StageRunner stages("triangulate", 3);
  stages.RunMarked("database", (out / ".database.done").string(), [&] {
    ColmapDatabase database(database_path);
    {
      ColmapDatabase::Transaction transaction(database);
      for (const auto& [id, camera] : reference.cameras) database.AddCamera(camera);
      for (const auto& [id, image] : reference.images) database.AddImage(image.name, image.camera_id, id);
      transaction.Commit();
    }
    std::vector<std::string> names;
    for (const auto& [id, image] : reference.images) names.push_back(image.name);
    const FeatureFileReader features(o.features);
    ImportOptions import;
    import.matches_as_inliers = o.verification == VerificationMethod::kNone;
    ImportImages(database, features, names, import);
    const ImportStats stats = ImportMatches(database, o.matches, pairs, import);
    return std::to_string(names.size()) + " images, " + std::to_string(stats.matches_written) + " matches";
  });
  stages.RunMarked("verification", (out / ".verification.done").string(), [&] {
    std::string result = "none (matches used as inliers)";
    if (o.verification == VerificationMethod::kPoses) {
      ColmapDatabase database(database_path);
      PoseVerificationOptions options;
      options.max_error = o.max_error;
      const VerificationStats stats = VerifyMatchesFromPoses(database, pairs, reference, options);
      result = std::to_string(stats.verified_pairs) + "/" + std::to_string(stats.pairs) + " pairs, " +
               std::to_string(stats.inliers) + " inliers (epipolar check against the known poses)";
    } else if (o.verification == VerificationMethod::kColmap) {
      colmap.VerifyMatches(database_path, o.pairs, ColmapVerificationOptions{});
      result = "colmap matches_importer";
    }
    return result;
  });
  stages.Run(
      "triangulation", [&] { return IsModelDir((out / "model").string()); },
      [&] {
        // The reference without points: COLMAP fills points2D from the database.
        // In the 3.8 layout (no rigs/frames) for the installed point_triangulator.
        Reconstruction empty = WithoutRigsAndFrames(reference);
        empty.points3D.clear();
        for (auto& [id, image] : empty.images) {
          image.points2D.clear();
          image.point3D_ids.clear();
        }
        const fs::path input = out / "empty_model", partial = out / "model.partial";
        WriteModel(empty, input.string(), ModelFormat::kBinary);
        fs::remove_all(partial);
        fs::create_directories(partial);
        colmap.TriangulatePoints(database_path, o.images, input.string(), partial.string(),
                                 {{"Mapper.ba_refine_focal_length", "0"},
                                  {"Mapper.ba_refine_principal_point", "0"},
                                  {"Mapper.ba_refine_extra_params", "0"}});
        if (reference.HasRigsAndFrames()) {
          // Back into the reference's 3.12+ layout: its rigs and frames (poses were kept fixed).
          Reconstruction result = ReadModel(partial.string());
          result.rigs = reference.rigs;
          result.frames = reference.frames;
          WriteModel(result, partial.string(), ModelFormat::kBinary);
        }
        fs::rename(partial, out / "model");
        const ModelStatistics s = ComputeModelStatistics(ReadModel((out / "model").string()));
        std::ostringstream text;
        text << s.num_points3D << " points, track length " << std::fixed << std::setprecision(2) << s.mean_track_length
             << ", reprojection error " << std::setprecision(3) << s.mean_reprojection_error << " px";
        return text.str();
      });
  stages.PrintSummary();
  const std::string model_dir = (out / "model").string();
  return {model_dir, ComputeModelStatistics(ReadModel(model_dir))};
}

}  // namespace sceneglue
