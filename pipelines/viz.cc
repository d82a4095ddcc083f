// `sceneglue viz matches`: the two images side by side with match lines
// coloured by confidence, optionally each keypoint's visibility probability
// as a heat colour (the paper's visualization).
#include "pipelines/viz.h"
#include "pipelines/option_vocabulary.h"

#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include "features/feature_file.h"
#include "features/sift_extractor.h"
#include "features/match_file.h"
#include "util/error.h"

namespace sceneglue {
namespace {

// Turbo-like colour for t in [0, 1] through OpenCV's JET map.
cv::Scalar HeatColor(double t) {
  cv::Mat value(1, 1, CV_8U, cv::Scalar(static_cast<int>(std::clamp(t, 0.0, 1.0) * 255)));
  cv::Mat color;
  cv::applyColorMap(value, color, cv::COLORMAP_JET);
  const cv::Vec3b c = color.at<cv::Vec3b>(0, 0);
  return {double(c[0]), double(c[1]), double(c[2])};
}

}  // namespace

void VizOptions::Check() const {
  SG_CHECK(!images.empty() && !features.empty() && !matches.empty() && !pair.empty() && !out.empty(),
           "viz: --images, --features, --matches, --pair and --out are required");
}

void RunViz(const VizOptions& o) {
  o.Check();
  std::istringstream names(o.pair);
  std::string name0, name1;
  names >> name0 >> name1;
  SG_CHECK(!name1.empty(), "--pair must hold two names separated by a space, got '", o.pair, "'");
  const FeatureFileReader features(o.features);
  const ImageFeatures f0 = features.Read(name0), f1 = features.Read(name1);
  const H5File matches_file(o.matches, H5Mode::kReadOnly);
  const auto m = ReadPairMatches(matches_file, name0, name1, f0.Size(), f1.Size());
  SG_CHECK(m.has_value(), o.matches, ": no matches for pair ", name0, " ", name1);
  cv::Mat gray0 = ReadGrayImage(o.images + "/" + name0), gray1 = ReadGrayImage(o.images + "/" + name1);
  const int height = std::max(gray0.rows, gray1.rows);
  cv::Mat canvas(height, gray0.cols + gray1.cols, CV_8UC3, cv::Scalar::all(255));
  cv::Mat left = canvas(cv::Rect(0, 0, gray0.cols, gray0.rows)), right = canvas(cv::Rect(gray0.cols, 0, gray1.cols, gray1.rows));
  cv::cvtColor(gray0, left, cv::COLOR_GRAY2BGR);
  cv::cvtColor(gray1, right, cv::COLOR_GRAY2BGR);
  const cv::Point2f offset(static_cast<float>(gray0.cols), 0.f);
  auto point = [](const ImageFeatures& f, size_t i) { return cv::Point2f(f.keypoints[2 * i], f.keypoints[2 * i + 1]); };
  if (o.visibility) {
    SG_CHECK(m->visibility0.size() == f0.Size() && m->visibility1.size() == f1.Size(), o.matches, ": pair ", name0, " ",
             name1, " has no visibility (only SceneGlue writes it)");
    for (size_t i = 0; i < f0.Size(); ++i) cv::circle(canvas, point(f0, i), 3, HeatColor(m->visibility0[i]), cv::FILLED);
    for (size_t i = 0; i < f1.Size(); ++i)
      cv::circle(canvas, point(f1, i) + offset, 3, HeatColor(m->visibility1[i]), cv::FILLED);
  }
  size_t drawn = 0;
  for (size_t i = 0; i < m->matches0.size(); ++i) {
    if (m->matches0[i] < 0) continue;
    cv::line(canvas, point(f0, i), point(f1, m->matches0[i]) + offset, HeatColor(m->scores0[i]), 1, cv::LINE_AA);
    ++drawn;
  }
  SG_CHECK(cv::imwrite(o.out, canvas), o.out, ": cannot write the image");
  std::cout << "wrote " << o.out << " (" << drawn << " matches)\n";
}


}  // namespace sceneglue
