#include "pipelines/bench_refine.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "util/error.h"
#include "util/process_memory.h"
#include "util/statistics.h"

namespace sceneglue {
namespace {

constexpr int kLatticePx = 5;            // the texture's value-noise cell
constexpr double kKeypointSizePx = 6.0;  // SIFT-like diameter: 3 px sample spacing at the default patch scale
constexpr int kBorderPx = 40;            // keypoints stay this far from the image edges

// Value noise of world lattice point (x, y) in [0, 1): a hash, so any image
// of the sequence renders the same world.
double LatticeValue(int64_t x, int64_t y, uint64_t seed) {
  uint64_t h =
      seed ^ (static_cast<uint64_t>(x) * 0x9E3779B97F4A7C15ull) ^ (static_cast<uint64_t>(y) * 0xC2B2AE3D27D4EB4Full);
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 29;
  return static_cast<double>(h >> 11) / static_cast<double>(1ull << 53);
}

// Image `index`: world columns [index * pan, index * pan + width), bilinear value noise.
cv::Mat RenderImage(const BenchRefineOptions& o, size_t index) {
  cv::Mat image(o.height, o.width, CV_8UC1);
  const int64_t x0 = static_cast<int64_t>(index) * o.pan_px;
  for (int y = 0; y < o.height; ++y) {
    for (int x = 0; x < o.width; ++x) {
      const int64_t wx = x0 + x;
      const int64_t cx = wx / kLatticePx, cy = y / kLatticePx;
      const double fx = static_cast<double>(wx % kLatticePx) / kLatticePx,
                   fy = static_cast<double>(y % kLatticePx) / kLatticePx;
      const double v = (1 - fy) * ((1 - fx) * LatticeValue(cx, cy, o.seed) + fx * LatticeValue(cx + 1, cy, o.seed)) +
                       fy * ((1 - fx) * LatticeValue(cx, cy + 1, o.seed) + fx * LatticeValue(cx + 1, cy + 1, o.seed));
      image.at<uint8_t>(y, x) = static_cast<uint8_t>(std::lround(40 + 175 * v));
    }
  }
  return image;
}

}  // namespace

void BenchRefineOptions::Check() const {
  SG_CHECK(images >= 2, "bench refine: --images must be >= 2, got ", images);
  SG_CHECK(points_per_image >= 1, "bench refine: --points-per-image must be >= 1");
  SG_CHECK(track_length >= 2 && track_length <= images, "bench refine: --track-length must lie in [2, --images]");
  SG_CHECK(width > 2 * kBorderPx + (track_length - 1) * pan_px && height > 2 * kBorderPx && pan_px >= 0,
           "bench refine: the image is too small for the border and the pan over one track");
  SG_CHECK(perturbation_px >= 0 && perturbation_px < 3, "bench refine: --perturbation must lie in [0, 3)");
}

BenchRefineSummary RunBenchRefine(const BenchRefineOptions& o) {
  o.Check();
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> noise(-o.perturbation_px, o.perturbation_px);
  const size_t n = static_cast<size_t>(o.images);
  std::vector<ImageFeatures> features(n);
  for (ImageFeatures& f : features) f.width = o.width, f.height = o.height;
  std::vector<Track> tracks;
  std::vector<std::vector<std::pair<double, double>>> true_positions(n);
  for (size_t first = 0; first + o.track_length <= n; ++first) {
    // World x such that the point stays kBorderPx inside every image of its track.
    std::uniform_real_distribution<double> wx(first * o.pan_px + (o.track_length - 1) * o.pan_px + kBorderPx,
                                              first * o.pan_px + o.width - kBorderPx);
    std::uniform_real_distribution<double> wy(kBorderPx, o.height - kBorderPx);
    for (int p = 0; p < o.points_per_image; ++p) {
      const double x = wx(rng), y = wy(rng);
      Track track;
      for (int j = 0; j < o.track_length; ++j) {
        const size_t image = first + j;
        ImageFeatures& f = features[image];
        const double tx = x - static_cast<double>(image) * o.pan_px, ty = y;
        const bool anchor = j == 0;
        f.keypoints.push_back(static_cast<float>(anchor ? tx : tx + noise(rng)));
        f.keypoints.push_back(static_cast<float>(anchor ? ty : ty + noise(rng)));
        f.scores.push_back(anchor ? 1.0f : 0.5f);
        f.scales.push_back(static_cast<float>(kKeypointSizePx));
        true_positions[image].emplace_back(tx, ty);
        track.observations.push_back({static_cast<int>(image), static_cast<int>(f.Size() - 1), 1});
      }
      tracks.push_back(std::move(track));
    }
  }
  const std::vector<ImageFeatures> start = features;
  KeypointRefinementOptions options;
  options.threads = o.threads;
  double render_seconds = 0;
  const auto begin = std::chrono::steady_clock::now();
  BenchRefineSummary s;
  s.refinement = RefineKeypoints(
      n,
      [&](size_t image) {
        const auto t = std::chrono::steady_clock::now();
        cv::Mat gray = RenderImage(o, image);
        render_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
        return gray;
      },
      features, tracks, options);
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count() - render_seconds;
  s.render_seconds = render_seconds;
  s.num_images = n;
  s.num_tracks = tracks.size();
  std::vector<double> before, after;
  for (size_t i = 0; i < n; ++i) {
    for (size_t k = 0; k < features[i].Size(); ++k) {
      if (start[i].scores[k] == 1.0f) continue;  // anchors
      const auto [tx, ty] = true_positions[i][k];
      before.push_back(std::hypot(start[i].keypoints[2 * k] - tx, start[i].keypoints[2 * k + 1] - ty));
      after.push_back(std::hypot(features[i].keypoints[2 * k] - tx, features[i].keypoints[2 * k + 1] - ty));
      ++s.num_observations;
    }
  }
  s.num_observations += tracks.size();  // the anchors
  s.median_error_before_px = Median(before);
  s.median_error_after_px = Median(after);
  s.peak_rss_mb = static_cast<double>(PeakResidentMemoryBytes()) / (1 << 20);
  return s;
}

}  // namespace sceneglue
