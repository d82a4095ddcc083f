#include "synthetic/textured_scene.h"

#include <opencv2/imgproc.hpp>
#include <random>

#include "util/error.h"

namespace sceneglue {

void TexturedSceneOptions::Check() const {
  SG_CHECK(width >= 16 && height >= 16, "textured scene: size must be at least 16x16, got ", width, "x", height);
  SG_CHECK(num_shapes >= 0, "textured scene: num_shapes must be >= 0");
  SG_CHECK(background_cells >= 1, "textured scene: background_cells must be >= 1");
  SG_CHECK(blur_sigma >= 0, "textured scene: blur_sigma must be >= 0");
}

cv::Mat RenderTexturedScene(const TexturedSceneOptions& options, uint64_t seed) {
  options.Check();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };

  cv::Mat grid(options.background_cells, options.background_cells, CV_32F);
  for (int r = 0; r < grid.rows; ++r)
    for (int c = 0; c < grid.cols; ++c) grid.at<float>(r, c) = static_cast<float>(uniform(60, 190));
  cv::Mat background;
  cv::resize(grid, background, cv::Size(options.width, options.height), 0, 0, cv::INTER_CUBIC);
  cv::Mat image;
  background.convertTo(image, CV_8U);

  const double size = std::min(options.width, options.height);
  for (int i = 0; i < options.num_shapes; ++i) {
    const cv::Scalar color(uniform(0, 255));
    const cv::Point center(static_cast<int>(uniform(0, options.width)), static_cast<int>(uniform(0, options.height)));
    const double extent = size * uniform(0.01, 0.08);
    switch (static_cast<int>(uniform(0, 4))) {
      case 0:
        cv::ellipse(image, center, cv::Size(static_cast<int>(extent), static_cast<int>(extent * uniform(0.3, 1.0))),
                    uniform(0, 180), 0, 360, color, cv::FILLED, cv::LINE_AA);
        break;
      case 1: {
        const cv::RotatedRect rect(
            center, cv::Size2f(static_cast<float>(extent * 2), static_cast<float>(extent * uniform(0.5, 2.0))),
            static_cast<float>(uniform(0, 180)));
        cv::Point2f corners[4];
        rect.points(corners);
        std::vector<cv::Point> polygon(corners, corners + 4);
        cv::fillConvexPoly(image, polygon, color, cv::LINE_AA);
        break;
      }
      case 2: {
        std::vector<cv::Point> polygon;
        const int vertices = 3 + static_cast<int>(uniform(0, 4));
        for (int v = 0; v < vertices; ++v) {
          polygon.emplace_back(center.x + static_cast<int>(uniform(-extent, extent)),
                               center.y + static_cast<int>(uniform(-extent, extent)));
        }
        cv::fillPoly(image, std::vector<std::vector<cv::Point>>{polygon}, color, cv::LINE_AA);
        break;
      }
      default:
        cv::line(image, center,
                 cv::Point(center.x + static_cast<int>(uniform(-2, 2) * extent),
                           center.y + static_cast<int>(uniform(-2, 2) * extent)),
                 color, 1 + static_cast<int>(uniform(0, 3)), cv::LINE_AA);
    }
  }
  if (options.blur_sigma > 0) cv::GaussianBlur(image, image, cv::Size(0, 0), options.blur_sigma);
  return image;
}

}  // namespace sceneglue
