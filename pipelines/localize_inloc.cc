// `sceneglue localize-inloc` (HLoc's localize_inloc): no SfM model; the 3D
// point of each matched database keypoint comes from the cutout's XYZcut
// scan, moved to the global frame with the scan's P_after_GICP; all
// retrieved cutouts with enough matches are pooled into one P3P LO-RANSAC.
#include "pipelines/localize_inloc.h"

#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include "features/feature_file.h"
#include "features/match_file.h"
#include "localization/absolute_pose.h"
#include "localization/inloc_dataset.h"
#include "localization/localization_eval.h"
#include "pairs/pair_file.h"
#include "scene/pixel_convention.h"
#include "util/error.h"
#include "util/file_utils.h"
#include "util/progress.h"

namespace sceneglue {
namespace {

namespace fs = std::filesystem;

}  // namespace

void LocalizeInlocOptions::Check() const {
  SG_CHECK(!dataset.empty() && !pairs.empty() && !features.empty() && !matches.empty() && !out.empty(),
           "localize-inloc: --dataset, --pairs, --features, --matches and --out are required");
  SG_CHECK(threshold > 0 && query_focal > 0, "localize-inloc: --threshold and --query-focal must be > 0");
  SG_CHECK(skip_matches >= 0, "localize-inloc: --skip-matches must be >= 0");
}

LocalizeInlocSummary RunLocalizeInloc(const LocalizeInlocOptions& o) {
  o.Check();
  std::vector<std::pair<std::string, std::vector<std::string>>> retrieval;  // query order of the pairs file
  for (const auto& [q, db] : ReadPairsFile(o.pairs)) {
    if (retrieval.empty() || retrieval.back().first != q) retrieval.push_back({q, {}});
    retrieval.back().second.push_back(db);
  }
  const FeatureFileReader features(o.features);
  const H5File matches_file(o.matches, H5Mode::kReadOnly);
  std::map<std::string, Eigen::Matrix4d> scan_transforms;
  AbsolutePoseOptions pose_options;
  pose_options.max_error_px = o.threshold;
  std::vector<std::pair<std::string, Rigid3d>> poses;
  nlohmann::json logs = nlohmann::json::array();
  ProgressReporter progress("localize-inloc", retrieval.size(), "queries");
  size_t localized = 0;
  for (const auto& [query, cutouts] : retrieval) {
    const ImageFeatures q = features.Read(query);
    Camera camera;
    camera.model_id = CameraModelByName("SIMPLE_PINHOLE").id;
    camera.width = q.width;
    camera.height = q.height;
    camera.params = {o.query_focal, q.width / 2.0, q.height / 2.0};
    std::vector<Eigen::Vector2d> points2D;
    std::vector<Eigen::Vector3d> points3D;
    size_t used_cutouts = 0;
    for (const std::string& db : cutouts) {
      const ImageFeatures d = features.Read(db);
      const auto m = ReadPairMatches(matches_file, query, db, q.Size(), d.Size());
      SG_CHECK(m, o.matches, ": no matches for pair ", query, " ", db);
      if (m->NumMatches() < static_cast<size_t>(o.skip_matches)) continue;
      const CutoutXYZ xyz = ReadCutoutXYZ((fs::path(o.dataset) / (db + ".mat")).string());
      const std::string alignment = ScanAlignmentPath(db);
      if (!scan_transforms.count(alignment)) {
        scan_transforms[alignment] = ReadScanTransform((fs::path(o.dataset) / alignment).string());
      }
      const Eigen::Matrix4d& P = scan_transforms.at(alignment);
      // XYZcut may be at another resolution than the features' image: scale the keypoints.
      const double sx = static_cast<double>(xyz.width) / d.width, sy = static_cast<double>(xyz.height) / d.height;
      ++used_cutouts;
      for (size_t i = 0; i < m->matches0.size(); ++i) {
        const int32_t j = m->matches0[i];
        if (j < 0) continue;
        const auto point = xyz.Sample((d.keypoints[2 * j] + 0.5) * sx - 0.5, (d.keypoints[2 * j + 1] + 0.5) * sy - 0.5);
        if (!point) continue;
        points2D.push_back(ToColmapPixel(Eigen::Vector2d(q.keypoints[2 * i], q.keypoints[2 * i + 1])));
        points3D.push_back(P.topLeftCorner<3, 3>() * *point + P.topRightCorner<3, 1>());
      }
    }
    Rigid3d pose;
    const AbsolutePoseStats stats = EstimateAbsolutePose(camera, points2D, points3D, pose_options, &pose);
    const std::string name = o.names == PoseNameFormat::kFull ? query : fs::path(query).filename().string();
    if (stats.success) {
      poses.emplace_back(name, pose);
      ++localized;
    } else {
      std::cerr << "warning: " << query << " not localized (" << points2D.size() << " 2D-3D matches); omitted\n";
    }
    logs.push_back({{"name", query},
                    {"cutouts_used", used_cutouts},
                    {"correspondences_2d3d", points2D.size()},
                    {"inliers", stats.num_inliers},
                    {"ransac_iterations", stats.iterations},
                    {"success", stats.success}});
    progress.Advance();
  }
  progress.Finish();
  WritePosesFile(o.out, poses);
  const std::string text = logs.dump(1) + "\n";
  WriteTextFileAtomically(o.out + "_logs.json", text);
  std::cout << "localized " << localized << " / " << retrieval.size() << " queries; poses in " << o.out << "\n";
  return {retrieval.size(), localized};
}

}  // namespace sceneglue
