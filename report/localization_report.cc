#include "report/localization_report.h"

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "eval/model_alignment.h"
#include "features/feature_file.h"
#include "features/match_file.h"
#include "localization/localization_eval.h"
#include "pairs/pair_file.h"
#include "report/match_picture.h"
#include "scene/intrinsics_list.h"
#include "scene/model_io.h"
#include "scene/pixel_convention.h"
#include "util/error.h"

namespace sceneglue {
namespace {

const cv::Scalar kInlierColor(60, 190, 60);   // BGR green
const cv::Scalar kOutlierColor(60, 60, 220);  // BGR red

// The query image with its keypoints matched to 3D points: green where the
// estimated pose reprojects the point within the threshold, red elsewhere.
std::string InlierPicture(const LocalizationReportInput& in, const std::string& name, const Rigid3d& cam_from_world,
                          const Camera& camera, const std::vector<std::string>& retrieved,
                          const FeatureFileReader& features, const H5File& matches_file, const ReportLimits& limits) {
  cv::Mat image = cv::imread(in.query_images + "/" + name, cv::IMREAD_COLOR);
  if (image.empty()) return "";
  const ImageFeatures query = features.Read(name);
  std::vector<int> state(query.Size(), 0);  // 0 none, 1 outlier, 2 inlier
  for (const std::string& db_name : retrieved) {
    const ModelImage* db = in.reference->FindImageByName(db_name);
    if (!db) continue;
    const auto m = ReadPairMatches(matches_file, name, db_name, query.Size(), db->points2D.size());
    if (!m) continue;
    for (size_t i = 0; i < m->matches0.size(); ++i) {
      const int j = m->matches0[i];
      if (j < 0 || db->point3D_ids[j] == kInvalidPoint3DId) continue;
      const auto point = in.reference->points3D.find(db->point3D_ids[j]);
      if (point == in.reference->points3D.end()) continue;
      const Eigen::Vector3d in_camera = cam_from_world * point->second.xyz;
      const Eigen::Vector2d keypoint = ToColmapPixel({query.keypoints[2 * i], query.keypoints[2 * i + 1]});
      const bool inlier = in_camera.z() > 0 && (ProjectToImage(camera, in_camera) - keypoint).norm() <= in.threshold_px;
      state[i] = std::max(state[i], inlier ? 2 : 1);
    }
  }
  const int radius = std::max(2, std::max(image.cols, image.rows) / 300);
  for (size_t i = 0; i < state.size(); ++i) {
    if (state[i] == 0) continue;
    cv::circle(image, cv::Point2d(query.keypoints[2 * i], query.keypoints[2 * i + 1]), radius,
               state[i] == 2 ? kInlierColor : kOutlierColor, cv::FILLED, cv::LINE_AA);
  }
  return JpegDataUri(image, limits.picture_long_side / 2, limits.jpeg_quality);
}

}  // namespace

nlohmann::json DescribeLocalization(const LocalizationReportInput& in, const ReportLimits& limits,
                                    std::vector<std::string>& notes) {
  SG_CHECK(in.reference, "report: localization needs the reference model");
  const std::string logs_path = in.logs.empty() ? in.poses + "_logs.json" : in.logs;
  const nlohmann::json logs = ReadJsonFile(logs_path);
  SG_CHECK(logs.is_array(), logs_path, ": expected a JSON array of queries");
  const std::map<std::string, Rigid3d> poses =
      in.poses.empty() ? std::map<std::string, Rigid3d>{} : ReadPosesFile(in.poses);

  std::map<std::string, Rigid3d> gt;
  std::optional<Sim3d> gt_from_model;
  if (!in.gt.empty()) {
    gt = ReadPosesFile(in.gt);
    if (!in.gt_model.empty()) {
      std::map<std::string, Rigid3d> gt_cameras;
      for (const auto& [id, image] : ReadModel(in.gt_model).images) gt_cameras[image.name] = image.cam_from_world;
      gt_from_model = AlignModelToGroundTruth(*in.reference, gt_cameras).gt_from_model;
    }
  }
  const bool pictures = !in.queries.empty() && !in.pairs.empty() && !in.features.empty() && !in.matches.empty() &&
                        !in.query_images.empty();
  std::map<std::string, Camera> cameras;
  std::map<std::string, std::vector<std::string>> retrieval;
  std::optional<FeatureFileReader> features;
  std::optional<H5File> matches_file;
  if (pictures) {
    cameras = ReadIntrinsicsList(in.queries);
    for (const auto& [q, db] : ReadPairsFile(in.pairs)) retrieval[q].push_back(db);
    features.emplace(in.features);
    matches_file.emplace(in.matches, H5Mode::kReadOnly);
  }
  nlohmann::json rows = nlohmann::json::array();
  size_t drawn = 0, localized = 0, with_gt = 0;
  for (const nlohmann::json& log : logs) {
    SG_CHECK(log.is_object() && log.contains("name"), logs_path, ": every entry needs a \"name\"");
    const std::string name = log.at("name").get<std::string>();
    nlohmann::json row = log;
    const bool success = log.value("success", false);
    localized += success;
    // The poses file may use basenames (localize --names basename).
    auto pose = poses.find(name);
    if (pose == poses.end()) pose = poses.find(std::filesystem::path(name).filename().string());
    if (pose != poses.end()) {
      const auto wxyz = QuaternionToWxyz(pose->second.rotation);
      const Eigen::Vector3d& t = pose->second.translation;
      row["pose"] = {wxyz[0], wxyz[1], wxyz[2], wxyz[3], t.x(), t.y(), t.z()};
      const auto g = gt.find(name);
      if (success && g != gt.end()) {
        const Rigid3d estimated = gt_from_model ? gt_from_model->TransformPose(pose->second) : pose->second;
        row["position_error_m"] = (CameraCenterInWorld(estimated) - CameraCenterInWorld(g->second)).norm();
        row["rotation_error_deg"] = RotationDifferenceDegrees(estimated.rotation, g->second.rotation);
        ++with_gt;
      }
      const auto camera = cameras.find(name);
      if (pictures && success && drawn < limits.max_query_pictures && camera != cameras.end()) {
        const std::string uri =
            InlierPicture(in, name, pose->second, camera->second, retrieval[name], *features, *matches_file, limits);
        if (!uri.empty()) row["picture"] = uri, ++drawn;
      }
    }
    rows.push_back(row);
  }
  if (pictures && drawn < localized && drawn == limits.max_query_pictures) {
    notes.push_back("inlier pictures of the first " + std::to_string(drawn) + " localized queries only");
  }
  nlohmann::json summary = nlohmann::json::array();
  summary.push_back({{"key", "queries"}, {"label", "queries"}, {"value", rows.size()}});
  summary.push_back({{"key", "localized"}, {"label", "localized"}, {"value", localized}});
  if (with_gt > 0)
    summary.push_back({{"key", "queries_with_gt"}, {"label", "localized queries with GT"}, {"value", with_gt}});
  return {{"queries", rows}, {"summary", summary}};
}

}  // namespace sceneglue
