// Self-supervised training pairs (the paper's Oxford100k protocol): an image
// resized/cropped to 640x480, a random homography (a share with partial
// overlap so that invisible keypoints exist), photometric augmentation of
// both views, exactly K SIFT keypoints per view (random ones topped up), and
// ground truth from H.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "eval/homography_ground_truth.h"
#include "features/image_features.h"
#include "features/sift_extractor.h"
#include "synthetic/random_homography.h"

namespace sceneglue {

struct PhotometricOptions {
  double max_brightness = 25.0;  // additive, gray levels
  double max_contrast = 0.25;    // multiplicative factor in [1 - c, 1 + c]
  double max_noise_sigma = 6.0;  // Gaussian noise, gray levels
  double max_blur_sigma = 1.2;   // Gaussian blur, pixels (applied with probability 1/2)
  // The broad sampler's extra changes; the defaults switch them off (and draw
  // no random numbers, so narrow pairs stay exactly as they were).
  double max_gamma = 1.0;              // gamma log-uniform in [1/g, g] with probability 1/2; 1: off
  double low_light_probability = 0.0;  // night-like: darken to 15-45%, sensor noise, brighten back
  double jpeg_probability = 0.0;       // JPEG re-encoding at a quality in [min, max]
  int jpeg_min_quality = 30;
  int jpeg_max_quality = 95;
  void Check() const;
};

// The multi-scale descriptor ablation: SIFT at 1x, 2x, 4x and 8x the
// keypoint's size (our SIFT stand-in for the paper's four resolutions).
inline const std::vector<double> kMultiScaleDescriptorFactors = {1.0, 2.0, 4.0, 8.0};

// The scene and cameras of non-planar pairs (training/rendered_training_pairs.h).
struct RenderedPairOptions {
  double min_baseline_deg = 5.0;  // azimuth change between the views around the target
  double max_baseline_deg = 40.0;
  double min_distance_m = 4.0;  // camera to target
  double max_distance_m = 9.0;
  double max_distance_ratio = 1.6;  // scale change between the views
  double min_focal_ratio = 0.6;     // focal length / image width
  double max_focal_ratio = 1.1;
  double max_roll_deg = 15.0;
  int min_boxes = 3;
  int max_boxes = 7;
  int max_occluders = 3;  // thin panels between cameras and target
  // A projected point counts as the visible surface when its depth agrees
  // with the ray-cast depth in the other view within this fraction.
  double occlusion_depth_tolerance = 0.01;

  void Check() const;
};

struct TrainingPairOptions {
  int width = 640;
  int height = 480;
  int num_keypoints = 512;
  // Descriptor blocks per keypoint ({1}: plain SIFT, 128-d); see DescribeAtScales.
  std::vector<double> descriptor_scales = {1.0};
  HomographySamplerOptions homography;
  double partial_overlap_share = 0.3;  // this share of pairs uses the larger translation below
  double partial_overlap_translation = 0.35;
  PhotometricOptions photometric;
  HomographyGroundTruthOptions ground_truth;
  // This share of pairs is rendered from a 3D scene instead of warped by a
  // homography (0: planar only, the narrow and broad presets' default).
  double rendered_share = 0.0;
  RenderedPairOptions rendered;
  // Name of the sampler settings ("narrow": the defaults above); part of the
  // pair cache's signature, so caches of other settings are not reused.
  std::string sampler = "narrow";

  void Check() const;
};

// Sampler presets by name: "narrow" (the defaults: rotation <= 25 deg, scale
// 0.75-1.25, 12% perspective, mild photometry) and "broad" (rotation <= 45 deg,
// scale 0.5-2, 20% perspective, partial overlap, gamma, low light + noise,
// JPEG 30-95, blur), "rotation" (in-plane rotation 45-315 deg only) and
// "scale" (scale 0.2-0.9 only). Unknown names throw Error listing the known ones.
TrainingPairOptions TrainingPairPreset(const std::string& sampler);
const std::vector<std::string>& TrainingPairPresetNames();

struct TrainingPair {
  ImageFeatures features0, features1;  // exactly num_keypoints each
  HomographyGroundTruth ground_truth;  // matches0/1 with kGtUnmatched / kGtIgnored
  cv::Matx33d h;
};

// Brightness/contrast, gamma, low light + noise, blur, noise and JPEG as the
// options say, every draw from `rng`.
cv::Mat AugmentPhotometric(const cv::Mat& image, const PhotometricOptions& options, std::mt19937_64& rng);

// Scales `image` to cover width x height and centre-crops it (8-bit gray).
cv::Mat PrepareTrainingImage(const cv::Mat& image, int width, int height);

// Everything random in a pair derives from `seed`, so a pair is reproducible.
TrainingPair GenerateTrainingPair(const cv::Mat& prepared, const TrainingPairOptions& options, uint64_t seed);

// Splits image paths into train / validation by image (never by pair),
// deterministically for a seed.
struct ImageSplit {
  std::vector<std::string> train, validation;
};
ImageSplit SplitImages(std::vector<std::string> paths, double validation_fraction, uint64_t seed);
// "train <path>" / "val <path>" per line, atomically.
void WriteImageSplit(const std::string& path, const ImageSplit& split);
// Reads what WriteImageSplit wrote ("train PATH" / "val PATH" per line; a
// path may contain spaces); an unknown kind is an Error naming file and line.
ImageSplit ReadImageSplit(const std::string& path);

}  // namespace sceneglue
