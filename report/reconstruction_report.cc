#include "report/reconstruction_report.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "geometry/rigid3d.h"

namespace sceneglue {
namespace {

constexpr size_t kHistogramBins = 20;
constexpr double kMaxTrackLengthBin = 20;         // longer tracks land in the last bin
constexpr double kMaxReprojectionErrorBin = 4.0;  // px

// Coordinates in the page: 5 significant digits are plenty for a view.
double Round5(double v) {
  if (v == 0 || !std::isfinite(v)) return 0;
  const double scale = std::pow(10.0, 4 - static_cast<int>(std::floor(std::log10(std::fabs(v)))));
  return std::round(v * scale) / scale;
}

}  // namespace

std::map<std::string, ImageModelStats> ComputeImageModelStats(const Reconstruction& model) {
  std::map<std::string, ImageModelStats> stats;
  for (const auto& [id, image] : model.images) {
    ImageModelStats& s = stats[image.name];
    const Camera& camera = model.cameras.at(image.camera_id);
    const bool projects = CameraModelSupportsProjection(camera.model_id);
    double sum = 0;
    size_t measured = 0;
    for (size_t k = 0; k < image.point3D_ids.size(); ++k) {
      if (image.point3D_ids[k] == kInvalidPoint3DId) continue;
      ++s.observations;
      if (!projects) continue;
      const auto it = model.points3D.find(image.point3D_ids[k]);
      if (it == model.points3D.end()) continue;
      const Eigen::Vector3d in_camera = image.cam_from_world * it->second.xyz;
      if (in_camera.z() <= 0) continue;
      sum += (ProjectToImage(camera, in_camera) - image.points2D[k]).norm();
      ++measured;
    }
    s.reprojection_error_px = measured == 0 ? 0.0 : sum / measured;
  }
  return stats;
}

nlohmann::json DescribeReconstruction(const Reconstruction& model, const std::map<std::string, ImageModelStats>& stats,
                                      const ReportLimits& limits) {
  nlohmann::json cameras = nlohmann::json::array();
  for (const auto& [id, image] : model.images) {
    const Camera& camera = model.cameras.at(image.camera_id);
    const Eigen::Matrix3d r = image.cam_from_world.rotation.toRotationMatrix();
    std::vector<double> rotation(9);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) rotation[3 * i + j] = Round5(r(i, j));
    const Eigen::Vector3d c = CameraCenterInWorld(image.cam_from_world);
    const ImageModelStats& s = stats.at(image.name);
    cameras.push_back({{"name", image.name},
                       {"center", {Round5(c.x()), Round5(c.y()), Round5(c.z())}},
                       {"cam_from_world_rotation", rotation},
                       {"width", camera.width},
                       {"height", camera.height},
                       {"focal", MeanFocalLength(camera)},
                       {"observations", s.observations},
                       {"reprojection_error_px", s.reprojection_error_px}});
  }
  // A uniform subsample (every k-th point in id order) keeps the shape.
  const size_t total = model.points3D.size();
  const size_t stride =
      total <= limits.max_points || limits.max_points == 0 ? 1 : (total + limits.max_points - 1) / limits.max_points;
  std::vector<double> xyz;
  std::vector<int> rgb;
  std::vector<double> track_lengths, errors;
  track_lengths.reserve(total);
  errors.reserve(total);
  size_t k = 0;
  for (const auto& [id, point] : model.points3D) {
    track_lengths.push_back(static_cast<double>(point.track.size()));
    if (point.error >= 0) errors.push_back(point.error);
    if (limits.max_points == 0 || k++ % stride != 0) continue;
    for (int i = 0; i < 3; ++i) xyz.push_back(Round5(point.xyz[i])), rgb.push_back(point.color[i]);
  }
  nlohmann::json histograms = nlohmann::json::array();
  histograms.push_back(MakeHistogram("track_length", "track length (images per 3D point)", track_lengths,
                                     kHistogramBins, 0, kMaxTrackLengthBin));
  histograms.push_back(MakeHistogram("point_reprojection_error", "3D point reprojection error (px)", errors,
                                     kHistogramBins, 0, kMaxReprojectionErrorBin));
  return {{"cameras", cameras},
          {"points", {{"total", total}, {"shown", xyz.size() / 3}, {"xyz", xyz}, {"rgb", rgb}}},
          {"histograms", histograms}};
}

}  // namespace sceneglue
