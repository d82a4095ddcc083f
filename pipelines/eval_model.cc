// `sceneglue eval model`: a reconstruction against ground-truth cameras
// (a COLMAP model or a folder of Strecha .camera files), after similarity
// alignment; `sceneglue convert strecha` writes such GT as a COLMAP model.
#include "pipelines/eval_model.h"
#include "pipelines/option_vocabulary.h"

#include <iomanip>
#include <iostream>
#include <memory>
#include "eval/model_alignment.h"
#include "scene/model_io.h"
#include "scene/strecha_cameras.h"
#include "util/error.h"

namespace sceneglue {
void EvalModelOptions::Check() const {
  SG_CHECK(!model.empty(), "eval model: --model is required");
  SG_CHECK(gt_model.empty() != gt_strecha.empty(), "eval model: give exactly one of --gt-model or --gt-strecha");
}

void RunEvalModel(const EvalModelOptions& o) {
  o.Check();
  const Reconstruction gt =
      o.gt_model.empty() ? StrechaToModel(ReadStrechaCameras(o.gt_strecha)) : ReadModel(o.gt_model);
  std::map<std::string, Rigid3d> poses;
  for (const auto& [id, image] : gt.images) poses[image.name] = image.cam_from_world;
  const Reconstruction model = ReadModel(o.model);
  const ModelAlignment a = AlignModelToGroundTruth(model, poses);
  const ModelStatistics s = ComputeModelStatistics(model);
  std::cout << std::fixed << std::setprecision(4);
  std::cout << "registered " << a.errors.size() << "/" << a.num_gt_images << " GT images, " << s.num_points3D
            << " points, track length " << s.mean_track_length << ", reprojection error " << s.mean_reprojection_error
            << " px\n";
  // Positions to 1e-6 GT units (micrometres on Strecha's metres: the refinement's gains are tenths of a millimetre).
  constexpr int kPositionDigits = 6, kRotationDigits = 4;
  for (const CameraError& e : a.errors) {
    std::cout << "  " << std::left << std::setw(24) << e.name << std::right << std::setprecision(kPositionDigits)
              << " position " << e.position_error << std::setprecision(kRotationDigits) << "  rotation "
              << e.rotation_error_deg << " deg\n";
  }
  std::cout << std::setprecision(kPositionDigits) << "position error: median " << a.median_position_error << ", max "
            << a.max_position_error << std::setprecision(kRotationDigits) << " (GT units)\nrotation error: median "
            << a.median_rotation_error_deg << ", max " << a.max_rotation_error_deg << " deg\n";
}

}  // namespace sceneglue
