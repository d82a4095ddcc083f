// `sceneglue eval model`: a reconstruction against ground-truth cameras
// (a COLMAP model or a folder of Strecha .camera files), after similarity
// alignment; `sceneglue convert strecha` writes such GT as a COLMAP model.
#include <iomanip>
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "colmap_bridge/model_io.h"
#include "eval/model_alignment.h"
#include "eval/strecha_cameras.h"
#include "util/error.h"

namespace sceneglue {
namespace {

struct EvalModelOptions {
  std::string model, gt_model, gt_strecha;
};

void RunEvalModel(const EvalModelOptions& o) {
  SG_CHECK(o.gt_model.empty() != o.gt_strecha.empty(), "eval model: give exactly one of --gt-model or --gt-strecha");
  const Reconstruction gt = o.gt_model.empty() ? StrechaToModel(ReadStrechaCameras(o.gt_strecha)) : ReadModel(o.gt_model);
  std::map<std::string, Rigid3d> poses;
  for (const auto& [id, image] : gt.images) poses[image.name] = image.cam_from_world;
  const Reconstruction model = ReadModel(o.model);
  const ModelAlignment a = AlignModelToGroundTruth(model, poses);
  const ModelStatistics s = ComputeModelStatistics(model);
  std::cout << std::fixed << std::setprecision(4);
  std::cout << "registered " << a.errors.size() << "/" << a.num_gt_images << " GT images, " << s.num_points3D
            << " points, track length " << s.mean_track_length << ", reprojection error " << s.mean_reprojection_error
            << " px\n";
  for (const CameraError& e : a.errors) {
    std::cout << "  " << std::left << std::setw(24) << e.name << std::right << " position " << e.position_error
              << "  rotation " << e.rotation_error_deg << " deg\n";
  }
  std::cout << "position error: median " << a.median_position_error << ", max " << a.max_position_error
            << " (GT units)\nrotation error: median " << a.median_rotation_error_deg << ", max "
            << a.max_rotation_error_deg << " deg\n";
}

}  // namespace

void RegisterEvalModelCommand(CLI::App& eval) {
  auto* cmd = eval.add_subcommand("model", "Camera errors of a reconstruction against GT cameras, after alignment");
  auto o = std::make_shared<EvalModelOptions>();
  cmd->add_option("--model", o->model, "Reconstruction (COLMAP model folder)")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--gt-model", o->gt_model, "GT as a COLMAP model")->check(CLI::ExistingDirectory);
  cmd->add_option("--gt-strecha", o->gt_strecha, "GT as a folder of Strecha <image>.camera files")->check(CLI::ExistingDirectory);
  cmd->callback([o] { RunEvalModel(*o); });
}

}  // namespace sceneglue
