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
#include "features/match_file.h"
#include "features/sift_extractor.h"
#include "report/match_picture.h"
#include "util/error.h"

namespace sceneglue {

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
  auto point = [](const ImageFeatures& f, size_t i) { return cv::Point2f(f.keypoints[2 * i], f.keypoints[2 * i + 1]); };
  auto pixels = [](const ImageFeatures& f) {
    std::vector<Eigen::Vector2d> xy(f.Size());
    for (size_t i = 0; i < f.Size(); ++i) xy[i] = {f.keypoints[2 * i], f.keypoints[2 * i + 1]};
    return xy;
  };
  std::vector<PictureMatch> lines;
  for (size_t i = 0; i < m->matches0.size(); ++i) {
    if (m->matches0[i] >= 0) lines.push_back({static_cast<int>(i), m->matches0[i], HeatColor(m->scores0[i])});
  }
  cv::Mat canvas = DrawMatchPicture(gray0, gray1, pixels(f0), pixels(f1), lines, o.matches + ": pair " + o.pair);
  const size_t drawn = lines.size();
  if (o.visibility) {
    SG_CHECK(m->visibility0.size() == f0.Size() && m->visibility1.size() == f1.Size(), o.matches, ": pair ", name0, " ",
             name1, " has no visibility (only SceneGlue writes it)");
    const cv::Point2f offset(static_cast<float>(gray0.cols), 0.f);
    for (size_t i = 0; i < f0.Size(); ++i)
      cv::circle(canvas, point(f0, i), 3, HeatColor(m->visibility0[i]), cv::FILLED);
    for (size_t i = 0; i < f1.Size(); ++i)
      cv::circle(canvas, point(f1, i) + offset, 3, HeatColor(m->visibility1[i]), cv::FILLED);
  }
  SG_CHECK(cv::imwrite(o.out, canvas), o.out, ": cannot write the image");
  std::cout << "wrote " << o.out << " (" << drawn << " matches)\n";
}

}  // namespace sceneglue
