#include "training/training_pairs.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "util/error.h"
#include "util/file_utils.h"
#include "util/text_lines.h"

namespace sceneglue {

void PhotometricOptions::Check() const {
  SG_CHECK(max_brightness >= 0 && max_contrast >= 0 && max_contrast < 1 && max_noise_sigma >= 0 && max_blur_sigma >= 0,
           "photometric options: values must be >= 0 and max_contrast < 1");
  SG_CHECK(max_gamma >= 1, "photometric options: max_gamma must be >= 1 (1: off), got ", max_gamma);
  SG_CHECK(low_light_probability >= 0 && low_light_probability <= 1 && jpeg_probability >= 0 && jpeg_probability <= 1,
           "photometric options: probabilities must lie in [0, 1]");
  SG_CHECK(jpeg_min_quality >= 1 && jpeg_min_quality <= jpeg_max_quality && jpeg_max_quality <= 100,
           "photometric options: need 1 <= jpeg_min_quality <= jpeg_max_quality <= 100, got ", jpeg_min_quality,
           " and ", jpeg_max_quality);
}

const std::vector<std::string>& TrainingPairPresetNames() {
  static const std::vector<std::string> names = {"narrow", "broad", "rotation", "scale"};
  return names;
}

TrainingPairOptions TrainingPairPreset(const std::string& sampler) {
  TrainingPairOptions o;
  if (sampler == "narrow") return o;
  SG_CHECK(sampler == "broad" || sampler == "rotation" || sampler == "scale", "unknown pair sampler '", sampler,
           "' (known: narrow, broad, rotation, scale)");
  o.sampler = sampler;
  if (sampler == "rotation" || sampler == "scale") {
    // Issue #26's invariance checks: one change at a time, full overlap, the narrow photometry.
    o.homography.max_perspective = 0.0;
    o.homography.max_translation = 0.0;
    o.partial_overlap_share = 0.0;
    o.homography.min_scale = o.homography.max_scale = 1.0;
    o.homography.max_rotation_deg = o.homography.min_rotation_deg = 0.0;
    if (sampler == "rotation") {
      o.homography.min_rotation_deg = 45.0;  // |angle| in [45, 180]: 45-315 deg
      o.homography.max_rotation_deg = 180.0;
    } else {
      o.homography.min_scale = 0.2;
      o.homography.max_scale = 0.9;
    }
    return o;
  }
  o.homography.max_rotation_deg = 45.0;
  o.homography.min_scale = 0.5;
  o.homography.max_scale = 2.0;
  o.homography.max_perspective = 0.2;
  o.homography.max_translation = 0.15;
  o.partial_overlap_share = 0.3;
  o.partial_overlap_translation = 0.35;
  o.photometric.max_brightness = 40.0;
  o.photometric.max_contrast = 0.4;
  o.photometric.max_noise_sigma = 8.0;
  o.photometric.max_blur_sigma = 2.0;
  o.photometric.max_gamma = 2.0;
  o.photometric.low_light_probability = 0.15;
  o.photometric.jpeg_probability = 0.5;
  return o;
}

void TrainingPairOptions::Check() const {
  SG_CHECK(width >= 64 && height >= 64, "training pairs: image size must be at least 64x64");
  SG_CHECK(num_keypoints > 0, "training pairs: num_keypoints must be > 0");
  SG_CHECK(partial_overlap_share >= 0 && partial_overlap_share <= 1, "training pairs: partial_overlap_share in [0, 1]");
  SG_CHECK(!descriptor_scales.empty() && descriptor_scales[0] == 1.0,
           "training pairs: descriptor_scales must start with 1 (the detected scale)");
  for (double factor : descriptor_scales) SG_CHECK(factor > 0, "training pairs: descriptor scales must be > 0");
  SG_CHECK(rendered_share >= 0 && rendered_share <= 1, "training pairs: rendered_share must lie in [0, 1], got ",
           rendered_share);
  if (rendered_share > 0) rendered.Check();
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

// Night-like exposure: the darkening, sensor-noise sigma and the gain back.
constexpr double kLowLightMinGain = 0.15, kLowLightMaxGain = 0.45, kLowLightMaxNoise = 4.0;

}  // namespace

cv::Mat AugmentPhotometric(const cv::Mat& image, const PhotometricOptions& o, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  cv::Mat work;
  image.convertTo(work, CV_32F, 1.0 + (2 * unit(rng) - 1) * o.max_contrast, (2 * unit(rng) - 1) * o.max_brightness);
  if (o.max_gamma > 1.0 && unit(rng) < 0.5) {
    const double gamma = std::exp((2 * unit(rng) - 1) * std::log(o.max_gamma));
    cv::Mat normalized = cv::max(work, 0.0) / 255.0;
    cv::pow(normalized, gamma, normalized);
    work = normalized * 255.0;
  }
  if (o.low_light_probability > 0 && unit(rng) < o.low_light_probability) {
    const double gain = kLowLightMinGain + unit(rng) * (kLowLightMaxGain - kLowLightMinGain);
    cv::Mat noise(work.size(), CV_32F);
    cv::RNG cv_rng(rng());
    cv_rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0 + unit(rng) * kLowLightMaxNoise);
    work = (work * gain + noise) * (1.0 / gain);
  }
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
  if (o.jpeg_probability > 0 && unit(rng) < o.jpeg_probability) {
    const int quality =
        o.jpeg_min_quality + static_cast<int>(unit(rng) * (o.jpeg_max_quality - o.jpeg_min_quality + 1));
    std::vector<uchar> bytes;
    cv::imencode(".jpg", out, bytes, {cv::IMWRITE_JPEG_QUALITY, std::min(quality, o.jpeg_max_quality)});
    out = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
  }
  return out;
}

TrainingPair GenerateTrainingPair(const cv::Mat& prepared, const TrainingPairOptions& options, uint64_t seed) {
  SG_CHECK(prepared.cols == options.width && prepared.rows == options.height && prepared.type() == CV_8UC1,
           "training pairs: expected a prepared ", options.width, "x", options.height, " 8-bit gray image");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  HomographySamplerOptions sampler = options.homography;
  if (unit(rng) < options.partial_overlap_share) sampler.max_translation = options.partial_overlap_translation;
  TrainingPair pair;
  pair.h = SampleHomography(sampler, options.width, options.height, rng);
  const cv::Mat view0 = AugmentPhotometric(prepared, options.photometric, rng);
  const cv::Mat view1 =
      AugmentPhotometric(WarpImage(prepared, pair.h, options.width, options.height), options.photometric, rng);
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

ImageSplit ReadImageSplit(const std::string& path) {
  ImageSplit split;
  ForEachDataLine(path, "split file", [&](const std::string& line, size_t number) {
    const size_t space = line.find(' ');
    const std::string kind = line.substr(0, space);
    SG_CHECK(space != std::string::npos && space + 1 < line.size() && (kind == "train" || kind == "val"), path, ":",
             number, ": expected 'train PATH' or 'val PATH'");
    (kind == "train" ? split.train : split.validation).push_back(line.substr(space + 1));
  });
  return split;
}

void WriteImageSplit(const std::string& path, const ImageSplit& split) {
  std::string text;
  for (const auto& p : split.train) text += "train " + p + "\n";
  for (const auto& p : split.validation) text += "val " + p + "\n";
  WriteTextFileAtomically(path, text);
}

}  // namespace sceneglue
