#include "features/sift_extractor.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "features/image_resize.h"
#include "util/error.h"

namespace sceneglue {
namespace {

constexpr int kSiftDim = 128;
constexpr float kRootSiftEps = 1e-8f;

// RootSIFT (L1-normalise, square root: unit L2 by construction) or plain
// L2-normalised SIFT, from OpenCV's raw descriptor `src` into `dst`.
void NormalizeSiftDescriptor(const float* src, bool root_sift, float* dst) {
  if (root_sift) {
    float l1 = 0.f;
    for (int d = 0; d < kSiftDim; ++d) l1 += std::abs(src[d]);
    for (int d = 0; d < kSiftDim; ++d) dst[d] = std::sqrt(std::abs(src[d]) / (l1 + kRootSiftEps));
  } else {
    float l2 = 0.f;
    for (int d = 0; d < kSiftDim; ++d) l2 += src[d] * src[d];
    const float inv = 1.f / std::sqrt(l2 + kRootSiftEps);
    for (int d = 0; d < kSiftDim; ++d) dst[d] = src[d] * inv;
  }
}

cv::Mat ToGray8(const cv::Mat& image) {
  cv::Mat gray;
  if (image.channels() == 3) cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 4) cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
  else gray = image;
  if (gray.depth() != CV_8U) {
    double lo = 0, hi = 0;
    cv::minMaxLoc(gray, &lo, &hi);
    const double scale = gray.depth() == CV_16U ? 255.0 / 65535.0 : (hi > 1.0 ? 255.0 / hi : 255.0);
    gray.convertTo(gray, CV_8U, scale);
  }
  return gray;
}

}  // namespace

void SiftOptions::Check() const {
  SG_CHECK(max_keypoints == -1 || max_keypoints > 0, "sift: max_keypoints must be -1 (all) or > 0, got ",
           max_keypoints);
  SG_CHECK(resize_max >= 0, "sift: resize_max must be >= 0, got ", resize_max);
  SG_CHECK(n_octave_layers > 0, "sift: n_octave_layers must be > 0");
  SG_CHECK(contrast_threshold > 0, "sift: contrast_threshold must be > 0");
  SG_CHECK(edge_threshold > 0, "sift: edge_threshold must be > 0");
  SG_CHECK(sigma > 0, "sift: sigma must be > 0");
}

SiftExtractor::SiftExtractor(const SiftOptions& options) : options_(options) { options_.Check(); }

std::string SiftExtractor::OptionsJson() const {
  return nlohmann::ordered_json{{"max_keypoints", options_.max_keypoints},
                                {"root_sift", options_.root_sift},
                                {"resize_max", options_.resize_max},
                                {"resize_force", options_.resize_force},
                                {"n_octave_layers", options_.n_octave_layers},
                                {"contrast_threshold", options_.contrast_threshold},
                                {"edge_threshold", options_.edge_threshold},
                                {"sigma", options_.sigma}}
      .dump();
}

ImageFeatures SiftExtractor::Extract(const cv::Mat& image) const {
  SG_CHECK(!image.empty(), "sift: empty image");
  const cv::Mat gray = ToGray8(image);
  ImageFeatures features;
  features.width = gray.cols;
  features.height = gray.rows;
  features.descriptor_dim = kSiftDim;

  const ResizedImage resized = ResizeForExtraction(gray, options_.resize_max, options_.resize_force);
  const cv::Mat& work = resized.image;

  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(0, options_.n_octave_layers, options_.contrast_threshold,
                                            options_.edge_threshold, options_.sigma);
  std::vector<cv::KeyPoint> keypoints;
  sift->detect(work, keypoints);
  // Strongest first; stable so equal responses keep OpenCV's order.
  std::stable_sort(keypoints.begin(), keypoints.end(),
                   [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
  if (options_.max_keypoints > 0 && static_cast<int>(keypoints.size()) > options_.max_keypoints) {
    keypoints.resize(options_.max_keypoints);
  }
  cv::Mat descriptors;
  if (!keypoints.empty()) sift->compute(work, keypoints, descriptors);
  const size_t n = keypoints.size();
  float max_response = 0.f;
  for (const auto& k : keypoints) max_response = std::max(max_response, k.response);

  features.keypoints.resize(2 * n);
  features.scores.resize(n);
  features.scales.resize(n);
  features.orientations.resize(n);
  features.descriptors.resize(n * kSiftDim);
  for (size_t i = 0; i < n; ++i) {
    const cv::KeyPoint& k = keypoints[i];
    features.keypoints[2 * i] = k.pt.x;
    features.keypoints[2 * i + 1] = k.pt.y;
    features.scores[i] = max_response > 0 ? std::max(k.response / max_response, 1e-6f) : 1.f;
    features.scales[i] = static_cast<float>(k.size * 0.5 * (resized.scale_x + resized.scale_y));
    features.orientations[i] = static_cast<float>(k.angle * CV_PI / 180.0);
    NormalizeSiftDescriptor(descriptors.ptr<float>(static_cast<int>(i)), options_.root_sift,
                            features.descriptors.data() + i * kSiftDim);
  }
  MapKeypointsToOriginal(resized, &features.keypoints);
  return features;
}

ImageFeatures SiftExtractor::ExtractExactly(const cv::Mat& image, int count, uint64_t seed, float fill_score) const {
  SG_CHECK(count > 0, "sift: ExtractExactly needs count > 0");
  SiftOptions options = options_;
  options.max_keypoints = count;
  options.resize_max = 0;
  ImageFeatures features = SiftExtractor(options).Extract(image);
  const size_t missing = static_cast<size_t>(count) - features.Size();
  if (missing == 0) return features;
  const cv::Mat gray = ToGray8(image);
  std::vector<float> sizes = features.scales;
  std::nth_element(sizes.begin(), sizes.begin() + sizes.size() / 2, sizes.end());
  const float size = sizes.empty() ? 4.f : 2.f * sizes[sizes.size() / 2];  // scales hold size / 2
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> x(0.f, gray.cols - 1.f), y(0.f, gray.rows - 1.f);
  std::vector<cv::KeyPoint> extra;
  for (size_t i = 0; i < missing; ++i) extra.emplace_back(x(rng), y(rng), size, 0.f);
  cv::Mat descriptors;
  cv::SIFT::create(0, options.n_octave_layers, options.contrast_threshold, options.edge_threshold, options.sigma)
      ->compute(gray, extra, descriptors);
  SG_CHECK(extra.size() == missing, "sift: OpenCV dropped random keypoints while describing them");
  for (size_t i = 0; i < missing; ++i) {
    features.keypoints.push_back(extra[i].pt.x);
    features.keypoints.push_back(extra[i].pt.y);
    features.scores.push_back(fill_score);
    features.scales.push_back(size / 2.f);
    features.orientations.push_back(0.f);
    std::vector<float> d(kSiftDim);
    NormalizeSiftDescriptor(descriptors.ptr<float>(static_cast<int>(i)), options.root_sift, d.data());
    features.descriptors.insert(features.descriptors.end(), d.begin(), d.end());
  }
  return features;
}

cv::Mat ReadGrayImage(const std::string& path, bool apply_exif_orientation) {
  const int flags = cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR | (apply_exif_orientation ? 0 : cv::IMREAD_IGNORE_ORIENTATION);
  const cv::Mat image = cv::imread(path, flags);
  SG_CHECK(!image.empty(), path, ": cannot read the image (missing, unreadable or an unsupported format)");
  return ToGray8(image);
}

}  // namespace sceneglue
