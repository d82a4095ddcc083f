#include "colmap_bridge/geometric_verification.h"

#include <map>

#include <opencv2/calib3d.hpp>

#include "colmap_bridge/database_import.h"
#include "util/error.h"

namespace sceneglue {
namespace {

struct PairData {
  uint32_t id0 = 0, id1 = 0;
  std::vector<FeatureMatch> matches;
  std::vector<cv::Point2f> points0, points1;  // COLMAP pixels
};

class KeypointStore {
 public:
  explicit KeypointStore(const ColmapDatabase& database) : database_(database) {}
  const KeypointBlob& Get(uint32_t id) {
    auto found = cache_.find(id);
    if (found != cache_.end()) return found->second;
    const auto blob = database_.ReadKeypoints(id);
    SG_CHECK(blob, database_.Path(), ": image ", id, " has no keypoints");
    return cache_[id] = *blob;
  }

 private:
  const ColmapDatabase& database_;
  std::map<uint32_t, KeypointBlob> cache_;
};

std::optional<PairData> LoadPair(const ColmapDatabase& database, const std::map<std::string, uint32_t>& ids,
                                 KeypointStore& keypoints, const ImagePair& pair) {
  PairData data;
  for (const std::string* name : {&pair.first, &pair.second}) {
    SG_CHECK(ids.count(*name), "pair ", pair.first, " ", pair.second, ": image ", *name, " is not in ",
             database.Path());
  }
  data.id0 = ids.at(pair.first);
  data.id1 = ids.at(pair.second);
  auto matches = database.ReadMatches(data.id0, data.id1);
  if (!matches) return std::nullopt;
  data.matches = std::move(*matches);
  const KeypointBlob& k0 = keypoints.Get(data.id0);
  const KeypointBlob& k1 = keypoints.Get(data.id1);
  for (const auto& [i, j] : data.matches) {
    SG_CHECK(i < k0.Size() && j < k1.Size(), "pair ", pair.first, " ", pair.second, ": match (", i, ", ", j,
             ") out of range");
    data.points0.emplace_back(k0.data[i * k0.cols], k0.data[i * k0.cols + 1]);
    data.points1.emplace_back(k1.data[j * k1.cols], k1.data[j * k1.cols + 1]);
  }
  return data;
}

Eigen::Matrix3d ToEigen(const cv::Mat& m) {
  Eigen::Matrix3d out = Eigen::Matrix3d::Zero();
  if (m.rows != 3 || m.cols != 3) return out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m.at<double>(r, c);
  return out;
}

std::vector<FeatureMatch> Select(const std::vector<FeatureMatch>& matches, const cv::Mat& mask) {
  std::vector<FeatureMatch> out;
  if (mask.empty()) return out;
  for (size_t k = 0; k < matches.size(); ++k) {
    if (mask.at<uint8_t>(static_cast<int>(k))) out.push_back(matches[k]);
  }
  return out;
}

}  // namespace

void RobustVerificationOptions::Check() const {
  SG_CHECK(max_error > 0, "verification: max_error must be > 0 pixels");
  SG_CHECK(confidence > 0 && confidence < 1, "verification: confidence must be in (0, 1)");
  SG_CHECK(max_num_trials > 0, "verification: max_num_trials must be > 0");
  SG_CHECK(min_num_inliers >= 8, "verification: min_num_inliers must be >= 8 (the F solver's minimum)");
  SG_CHECK(max_h_inlier_ratio > 0 && max_h_inlier_ratio <= 1, "verification: max_h_inlier_ratio must be in (0, 1]");
  SG_CHECK(min_e_f_inlier_ratio > 0 && min_e_f_inlier_ratio <= 1,
           "verification: min_e_f_inlier_ratio must be in (0, 1]");
}

void PoseVerificationOptions::Check() const {
  SG_CHECK(max_error > 0, "pose verification: max_error must be > 0 pixels");
  SG_CHECK(min_num_inliers >= 1, "pose verification: min_num_inliers must be >= 1");
}

TwoViewGeometry EstimateTwoViewGeometry(const Camera& camera0, const Camera& camera1,
                                        const std::vector<Eigen::Vector2d>& image_points0,
                                        const std::vector<Eigen::Vector2d>& image_points1,
                                        const std::vector<FeatureMatch>& matches,
                                        const RobustVerificationOptions& options) {
  options.Check();
  SG_CHECK(image_points0.size() == matches.size() && image_points1.size() == matches.size(),
           "two-view geometry: ", matches.size(), " matches but ", image_points0.size(), " / ", image_points1.size(),
           " points");
  std::vector<cv::Point2f> points0, points1;
  for (size_t k = 0; k < matches.size(); ++k) {
    points0.emplace_back(image_points0[k].x(), image_points0[k].y());
    points1.emplace_back(image_points1[k].x(), image_points1[k].y());
  }
  TwoViewGeometry geometry;
  geometry.config = TwoViewConfig::kDegenerate;
  if (matches.size() >= static_cast<size_t>(options.min_num_inliers)) {
    cv::Mat f_mask, h_mask;
    const cv::Mat F = cv::findFundamentalMat(points0, points1, cv::USAC_MAGSAC, options.max_error, options.confidence,
                                             options.max_num_trials, f_mask);
    const cv::Mat H = cv::findHomography(points0, points1, cv::USAC_MAGSAC, options.max_error, h_mask,
                                         options.max_num_trials, options.confidence);
    const std::vector<FeatureMatch> f_inliers = F.empty() ? std::vector<FeatureMatch>{} : Select(matches, f_mask);
    const std::vector<FeatureMatch> h_inliers = H.empty() ? std::vector<FeatureMatch>{} : Select(matches, h_mask);
    geometry.F = ToEigen(F);
    geometry.H = ToEigen(H);
    std::vector<FeatureMatch> e_inliers;
    if (options.use_essential && camera0.prior_focal_length && camera1.prior_focal_length &&
        CameraModelSupportsProjection(camera0.model_id) && CameraModelSupportsProjection(camera1.model_id)) {
      std::vector<cv::Point2f> n0, n1;
      for (size_t k = 0; k < points0.size(); ++k) {
        const Eigen::Vector2d a = ImageToNormalized(camera0, {points0[k].x, points0[k].y});
        const Eigen::Vector2d b = ImageToNormalized(camera1, {points1[k].x, points1[k].y});
        n0.emplace_back(a.x(), a.y());
        n1.emplace_back(b.x(), b.y());
      }
      cv::Mat e_mask;
      const double threshold = options.max_error / (0.5 * (MeanFocalLength(camera0) + MeanFocalLength(camera1)));
      const cv::Mat E = cv::findEssentialMat(n0, n1, cv::Mat::eye(3, 3, CV_64F), cv::USAC_MAGSAC, options.confidence,
                                             threshold, options.max_num_trials, e_mask);
      if (!E.empty() && E.rows == 3) {
        e_inliers = Select(matches, e_mask);
        geometry.E = ToEigen(E);
      }
    }
    const size_t num_f = f_inliers.size(), num_h = h_inliers.size();
    if (std::max({num_f, num_h, e_inliers.size()}) >= static_cast<size_t>(options.min_num_inliers)) {
      if (num_f > 0 && static_cast<double>(num_h) / num_f > options.max_h_inlier_ratio) {
        geometry.config = TwoViewConfig::kPlanarOrPanoramic;
        geometry.inlier_matches = h_inliers;
      } else if (!e_inliers.empty() && static_cast<double>(e_inliers.size()) >= options.min_e_f_inlier_ratio * num_f) {
        geometry.config = TwoViewConfig::kCalibrated;
        geometry.inlier_matches = e_inliers;
      } else {
        geometry.config = TwoViewConfig::kUncalibrated;
        geometry.inlier_matches = f_inliers;
      }
    }
  }
  if (geometry.inlier_matches.size() < static_cast<size_t>(options.min_num_inliers)) {
    geometry = TwoViewGeometry{};
    geometry.config = TwoViewConfig::kDegenerate;
  }
  return geometry;
}

VerificationStats VerifyMatchesRobust(ColmapDatabase& database, const std::vector<ImagePair>& pairs,
                                      const RobustVerificationOptions& options) {
  options.Check();
  VerificationStats stats;
  const std::map<std::string, uint32_t> ids = ImageIdsByName(database);
  std::map<uint32_t, Camera> cameras;
  for (const Camera& c : database.ReadCameras()) cameras[c.camera_id] = c;
  std::map<uint32_t, uint32_t> camera_of;
  for (const DatabaseImage& image : database.ReadImages()) camera_of[image.image_id] = image.camera_id;
  KeypointStore keypoints(database);
  ColmapDatabase::Transaction transaction(database);
  for (const ImagePair& pair : pairs) {
    ++stats.pairs;
    const auto data = LoadPair(database, ids, keypoints, pair);
    if (!data) {
      ++stats.skipped_pairs;
      continue;
    }
    const Camera& c0 = cameras.at(camera_of.at(data->id0));
    const Camera& c1 = cameras.at(camera_of.at(data->id1));
    std::vector<Eigen::Vector2d> p0, p1;
    for (size_t k = 0; k < data->points0.size(); ++k) {
      p0.emplace_back(data->points0[k].x, data->points0[k].y);
      p1.emplace_back(data->points1[k].x, data->points1[k].y);
    }
    const TwoViewGeometry geometry = EstimateTwoViewGeometry(c0, c1, p0, p1, data->matches, options);
    if (!geometry.inlier_matches.empty()) {
      ++stats.verified_pairs;
      stats.inliers += geometry.inlier_matches.size();
    }
    database.WriteTwoViewGeometry(data->id0, data->id1, geometry, /*overwrite=*/true);
  }
  transaction.Commit();
  return stats;
}

VerificationStats VerifyMatchesFromPoses(ColmapDatabase& database, const std::vector<ImagePair>& pairs,
                                         const Reconstruction& reference, const PoseVerificationOptions& options) {
  options.Check();
  VerificationStats stats;
  const std::map<std::string, uint32_t> ids = ImageIdsByName(database);
  KeypointStore keypoints(database);
  ColmapDatabase::Transaction transaction(database);
  for (const ImagePair& pair : pairs) {
    ++stats.pairs;
    const ModelImage* image0 = reference.FindImageByName(pair.first);
    const ModelImage* image1 = reference.FindImageByName(pair.second);
    SG_CHECK(image0 && image1, "pair ", pair.first, " ", pair.second, ": image ", image0 ? pair.second : pair.first,
             " is not in the reference model");
    const auto data = LoadPair(database, ids, keypoints, pair);
    if (!data) {
      ++stats.skipped_pairs;
      continue;
    }
    const Camera& c0 = reference.cameras.at(image0->camera_id);
    const Camera& c1 = reference.cameras.at(image1->camera_id);
    const Rigid3d cam1_from_cam0 = image1->cam_from_world * image0->cam_from_world.Inverse();
    const Eigen::Vector3d t = cam1_from_cam0.translation;
    const Eigen::Matrix3d E = CrossProductMatrix(t.normalized()) * cam1_from_cam0.rotation.toRotationMatrix();
    // Distances in normalised units: convert the pixel threshold with the mean focal length.
    const double threshold = options.max_error / (0.5 * (MeanFocalLength(c0) + MeanFocalLength(c1)));
    TwoViewGeometry geometry;
    for (size_t k = 0; k < data->matches.size(); ++k) {
      const Eigen::Vector3d x0 = ImageToNormalized(c0, {data->points0[k].x, data->points0[k].y}).homogeneous();
      const Eigen::Vector3d x1 = ImageToNormalized(c1, {data->points1[k].x, data->points1[k].y}).homogeneous();
      const Eigen::Vector3d line1 = E * x0, line0 = E.transpose() * x1;
      const double residual = std::abs(x1.dot(line1));
      const double d1 = residual / line1.head<2>().norm(), d0 = residual / line0.head<2>().norm();
      if (std::max(d0, d1) <= threshold) geometry.inlier_matches.push_back(data->matches[k]);
    }
    if (geometry.inlier_matches.size() >= static_cast<size_t>(options.min_num_inliers)) {
      geometry.config = TwoViewConfig::kCalibrated;
      geometry.E = E;
      const Eigen::Quaterniond q = cam1_from_cam0.rotation;
      geometry.qvec = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
      geometry.tvec = t;
      ++stats.verified_pairs;
      stats.inliers += geometry.inlier_matches.size();
    } else {
      geometry = TwoViewGeometry{};
      geometry.config = TwoViewConfig::kDegenerate;
    }
    database.WriteTwoViewGeometry(data->id0, data->id1, geometry, /*overwrite=*/true);
  }
  transaction.Commit();
  return stats;
}

}  // namespace sceneglue
