#include "features/sift_extractor.h"

#include "features/image_header.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "features/image_resize.h"
#include "util/error.h"

namespace sceneglue {
namespace {

constexpr int kSiftDim = kSiftDescriptorDim;
constexpr float kRootSiftEps = 1e-8f;

// OpenCV's SIFT (4.6; 4.8+ unless enable_precise_upscale) detects on a base
// image doubled by a centre-aligned linear resize, whose pixel u shows the
// input at u / 2 - 0.25, but reports it at u / 2: its keypoints lie +0.25 px
// (x and y, in the detection image) from what they found
// (Sift.KeypointsSitOnTheBlobsTheyFound). compute() maps back the same way,
// so OpenCV's own positions are what it describes. Refinement across views
// aligns every observation to its anchor's patch, so an uncorrected offset
// comes back in each view scaled by its scale over the anchor's.
constexpr float kOpenCvSiftOffsetPx = 0.25f;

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
  if (image.channels() == 3)
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 4)
    cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
  else
    gray = image;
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
  return nlohmann::ordered_json{
      {"max_keypoints", options_.max_keypoints},     {"root_sift", options_.root_sift},
      {"resize_max", options_.resize_max},           {"resize_force", options_.resize_force},
      {"n_octave_layers", options_.n_octave_layers}, {"contrast_threshold", options_.contrast_threshold},
      {"edge_threshold", options_.edge_threshold},   {"sigma", options_.sigma}}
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
    features.keypoints[2 * i] = k.pt.x - kOpenCvSiftOffsetPx;
    features.keypoints[2 * i + 1] = k.pt.y - kOpenCvSiftOffsetPx;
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
  return TopUpWithRandomKeypoints(image, SiftExtractor(options).Extract(image), count, seed, fill_score);
}

ImageFeatures SiftExtractor::TopUpWithRandomKeypoints(const cv::Mat& image, ImageFeatures features, int count,
                                                      uint64_t seed, float fill_score) const {
  if (static_cast<int>(features.Size()) >= count) return features;
  const SiftOptions& options = options_;
  const size_t missing = static_cast<size_t>(count) - features.Size();
  const cv::Mat gray = ToGray8(image);
  std::vector<float> sizes = features.scales;
  std::nth_element(sizes.begin(), sizes.begin() + sizes.size() / 2, sizes.end());
  const float size = sizes.empty() ? 4.f : sizes[sizes.size() / 2];  // scales hold OpenCV's size (diameter)
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> x(0.f, gray.cols - 1.f), y(0.f, gray.rows - 1.f);
  std::vector<cv::KeyPoint> extra;
  for (size_t i = 0; i < missing; ++i) extra.emplace_back(x(rng), y(rng), size, 0.f);
  cv::Mat descriptors;
  cv::SIFT::create(0, options.n_octave_layers, options.contrast_threshold, options.edge_threshold, options.sigma)
      ->compute(gray, extra, descriptors);
  SG_CHECK(extra.size() == missing, "sift: OpenCV dropped random keypoints while describing them");
  for (size_t i = 0; i < missing; ++i) {
    features.keypoints.push_back(extra[i].pt.x - kOpenCvSiftOffsetPx);
    features.keypoints.push_back(extra[i].pt.y - kOpenCvSiftOffsetPx);
    features.scores.push_back(fill_score);
    features.scales.push_back(size);
    features.orientations.push_back(0.f);
    std::vector<float> d(kSiftDim);
    NormalizeSiftDescriptor(descriptors.ptr<float>(static_cast<int>(i)), options.root_sift, d.data());
    features.descriptors.insert(features.descriptors.end(), d.begin(), d.end());
  }
  return features;
}

namespace {

// OpenCV's packed KeyPoint::octave (octave | layer << 8) for a keypoint of
// diameter `size`, so that compute() describes it on the pyramid level of its
// scale: size = 2 sigma 2^(octave + layer / layers). Clamped to the levels
// OpenCV builds for the image (octave -1 is its doubled base image).
int PackedOctave(double size, double sigma, int layers, int max_octave) {
  const double level = std::log2(std::max(size, 1e-3) / (2.0 * sigma));
  int octave = static_cast<int>(std::floor(level));
  int layer = static_cast<int>(std::lround((level - octave) * layers));
  if (layer >= layers) ++octave, layer = 0;
  if (octave < -1) octave = -1, layer = 0;
  if (octave > max_octave) octave = max_octave, layer = layers - 1;
  return (octave & 255) | (layer << 8);
}

}  // namespace

ImageFeatures SiftExtractor::DescribeAtScales(const cv::Mat& image, const ImageFeatures& features,
                                              const std::vector<double>& factors) const {
  SG_CHECK(!factors.empty(), "sift: DescribeAtScales needs at least one scale factor");
  SG_CHECK(features.descriptor_dim == kSiftDim, "sift: DescribeAtScales needs 128-d SIFT features, got ",
           features.descriptor_dim);
  SG_CHECK(features.scales.size() == features.Size() && features.orientations.size() == features.Size(),
           "sift: DescribeAtScales needs keypoint scales and orientations");
  const cv::Mat gray = ToGray8(image);
  const size_t n = features.Size();
  const size_t dim = kSiftDim * factors.size();
  // The coarsest octave OpenCV can build keeps a few pixels per side.
  constexpr int kSmallestOctaveSidePx = 8;
  const int max_octave =
      static_cast<int>(std::floor(std::log2(std::min(gray.cols, gray.rows) / kSmallestOctaveSidePx)));
  ImageFeatures out = features;
  out.descriptor_dim = static_cast<int>(dim);
  out.descriptors.assign(n * dim, 0.f);
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(0, options_.n_octave_layers, options_.contrast_threshold,
                                            options_.edge_threshold, options_.sigma);
  for (size_t s = 0; s < factors.size(); ++s) {
    SG_CHECK(factors[s] > 0, "sift: scale factors must be > 0, got ", factors[s]);
    if (factors[s] == 1.0) {
      for (size_t i = 0; i < n; ++i) {
        std::copy_n(features.descriptors.data() + i * kSiftDim, kSiftDim,
                    out.descriptors.data() + i * dim + s * kSiftDim);
      }
      continue;
    }
    std::vector<cv::KeyPoint> keypoints;
    for (size_t i = 0; i < n; ++i) {
      const double size = features.scales[i] * factors[s];
      keypoints.emplace_back(features.keypoints[2 * i] + kOpenCvSiftOffsetPx,
                             features.keypoints[2 * i + 1] + kOpenCvSiftOffsetPx, static_cast<float>(size),
                             static_cast<float>(features.orientations[i] * 180.0 / CV_PI), 0.f,
                             PackedOctave(size, options_.sigma, options_.n_octave_layers, max_octave));
    }
    cv::Mat descriptors;
    if (n > 0) sift->compute(gray, keypoints, descriptors);
    SG_CHECK(keypoints.size() == n, "sift: OpenCV dropped keypoints while describing them at scale ", factors[s]);
    for (size_t i = 0; i < n; ++i) {
      NormalizeSiftDescriptor(descriptors.ptr<float>(static_cast<int>(i)), options_.root_sift,
                              out.descriptors.data() + i * dim + s * kSiftDim);
    }
  }
  return out;
}

cv::Mat ReadGrayImage(const std::string& path, bool apply_exif_orientation) {
  const int flags =
      cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR | (apply_exif_orientation ? 0 : cv::IMREAD_IGNORE_ORIENTATION);
  if (const auto header = ReadImageHeaderSize(path)) CheckImageSizeLimit(path, header->width, header->height);
  cv::Mat image;
  try {
    image = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    throw Error(path + ": cannot decode the image: " + e.err);
  }
  SG_CHECK(!image.empty(), path, ": cannot read the image (missing, unreadable or an unsupported format)");
  CheckImageSizeLimit(path, image.cols, image.rows);  // formats without a header check
  return ToGray8(image);
}

}  // namespace sceneglue
