#include "training/training_pairs.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <random>

#include "util/error.h"
#include "util/file_utils.h"

namespace sceneglue {

void PhotometricOptions::Check() const {
  SG_CHECK(max_brightness >= 0 && max_contrast >= 0 && max_contrast < 1 && max_noise_sigma >= 0 && max_blur_sigma >= 0,
           "photometric options: values must be >= 0 and max_contrast < 1");
}

void TrainingPairOptions::Check() const {
  SG_CHECK(width >= 64 && height >= 64, "training pairs: image size must be at least 64x64");
  SG_CHECK(num_keypoints > 0, "training pairs: num_keypoints must be > 0");
  SG_CHECK(partial_overlap_share >= 0 && partial_overlap_share <= 1, "training pairs: partial_overlap_share in [0, 1]");
  SG_CHECK(!descriptor_scales.empty() && descriptor_scales[0] == 1.0,
           "training pairs: descriptor_scales must start with 1 (the detected scale)");
  for (double factor : descriptor_scales) SG_CHECK(factor > 0, "training pairs: descriptor scales must be > 0");
  homography.Check();
  photometric.Check();
  ground_truth.Check();
}

cv::Mat PrepareTrainingImage(const cv::Mat& image, int width, int height) {
  SG_CHECK(!image.empty(), "training pairs: empty image");
  const double scale = std::max(static_cast<double>(width) / image.cols, static_cast<double>(height) / image.rows);
  cv::Mat resized;
  cv::resize(image, resized,
             cv::Size(std::max(width, static_cast<int>(std::ceil(image.cols * scale))),
                      std::max(height, static_cast<int>(std::ceil(image.rows * scale)))),
             0, 0, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  const cv::Rect crop((resized.cols - width) / 2, (resized.rows - height) / 2, width, height);
  return resized(crop).clone();
}

namespace {

cv::Mat Augment(const cv::Mat& image, const PhotometricOptions& o, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  cv::Mat work;
  image.convertTo(work, CV_32F, 1.0 + (2 * unit(rng) - 1) * o.max_contrast, (2 * unit(rng) - 1) * o.max_brightness);
  if (unit(rng) < 0.5 && o.max_blur_sigma > 0) {
    cv::GaussianBlur(work, work, cv::Size(0, 0), 0.3 + unit(rng) * o.max_blur_sigma);
  }
  if (o.max_noise_sigma > 0) {
    cv::Mat noise(work.size(), CV_32F);
    cv::RNG cv_rng(rng());
    cv_rng.fill(noise, cv::RNG::NORMAL, 0.0, unit(rng) * o.max_noise_sigma);
    work += noise;
  }
  cv::Mat out;
  work.convertTo(out, CV_8U);  // saturates
  return out;
}

}  // namespace

TrainingPair GenerateTrainingPair(const cv::Mat& prepared, const TrainingPairOptions& options, uint64_t seed) {
  SG_CHECK(prepared.cols == options.width && prepared.rows == options.height && prepared.type() == CV_8UC1,
           "training pairs: expected a prepared ", options.width, "x", options.height, " 8-bit gray image");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  HomographySamplerOptions sampler = options.homography;
  if (unit(rng) < options.partial_overlap_share) sampler.max_translation = options.partial_overlap_translation;
  TrainingPair pair;
  pair.h = SampleHomography(sampler, options.width, options.height, rng);
  const cv::Mat view0 = Augment(prepared, options.photometric, rng);
  const cv::Mat view1 = Augment(WarpImage(prepared, pair.h, options.width, options.height), options.photometric, rng);
  SiftOptions sift_options;
  sift_options.resize_max = 0;
  const SiftExtractor sift(sift_options);
  pair.features0 = sift.ExtractExactly(view0, options.num_keypoints, rng());
  pair.features1 = sift.ExtractExactly(view1, options.num_keypoints, rng());
  pair.ground_truth = ComputeHomographyGroundTruth(pair.features0, pair.features1, pair.h, options.ground_truth);
  if (options.descriptor_scales.size() > 1) {
    pair.features0 = sift.DescribeAtScales(view0, pair.features0, options.descriptor_scales);
    pair.features1 = sift.DescribeAtScales(view1, pair.features1, options.descriptor_scales);
  }
  return pair;
}

ImageSplit SplitImages(std::vector<std::string> paths, double validation_fraction, uint64_t seed) {
  SG_CHECK(validation_fraction >= 0 && validation_fraction < 1, "image split: validation_fraction must lie in [0, 1)");
  std::sort(paths.begin(), paths.end());
  std::mt19937_64 rng(seed);
  std::shuffle(paths.begin(), paths.end(), rng);
  const size_t num_val = static_cast<size_t>(validation_fraction * paths.size() + 0.5);
  ImageSplit split;
  split.validation.assign(paths.begin(), paths.begin() + num_val);
  split.train.assign(paths.begin() + num_val, paths.end());
  std::sort(split.validation.begin(), split.validation.end());
  std::sort(split.train.begin(), split.train.end());
  return split;
}

void WriteImageSplit(const std::string& path, const ImageSplit& split) {
  std::string text;
  for (const auto& p : split.train) text += "train " + p + "\n";
  for (const auto& p : split.validation) text += "val " + p + "\n";
  WriteTextFileAtomically(path, text);
}

}  // namespace sceneglue
