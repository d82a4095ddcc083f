// `sceneglue triangulate`: 3D points for a reference model whose poses and
// intrinsics are known (HLoc's triangulation): a database with the model's
// camera and image ids, our keypoints and matches, verification against the
// known poses, then `colmap point_triangulator` with everything fixed.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/triangulate.h"

namespace sceneglue {

void RegisterTriangulateCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("triangulate", "Triangulate 3D points for a reference model with known poses");
  auto o = std::make_shared<TriangulateOptions>();
  AddReferenceModelOption(cmd, o->reference, "Reference COLMAP model (poses and intrinsics kept)")->required();
  AddImagesDirOption(cmd, o->images, "Image root")->required();
  AddPairsFileOption(cmd, o->pairs, "Pairs to match (e.g. from `sceneglue pairs poses`)")->required();
  AddFeaturesFileOption(cmd, o->features, "features.h5")->required();
  AddMatchesFileOption(cmd, o->matches, "matches.h5")->required();
  cmd->add_option("--out", o->out, "Output folder: database.db, model/")->required();
  AddVerificationOption(cmd, o->verification,
                        {VerificationMethod::kPoses, VerificationMethod::kColmap, VerificationMethod::kNone},
                        "poses (epipolar check) | colmap | none");
  cmd->add_option("--max-error", o->max_error, "poses: epipolar threshold in pixels")->check(CLI::Range(0.01, 100.0))->capture_default_str();
  AddColmapBinaryOption(cmd, o->colmap);
  cmd->callback([o] { RunTriangulate(*o); });
}

}  // namespace sceneglue
