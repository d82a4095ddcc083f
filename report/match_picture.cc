#include "report/match_picture.h"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "report/report_page.h"
#include "util/error.h"

namespace sceneglue {

cv::Scalar HeatColor(double t) {
  cv::Mat value(1, 1, CV_8U, cv::Scalar(static_cast<int>(std::clamp(t, 0.0, 1.0) * 255)));
  cv::Mat color;
  cv::applyColorMap(value, color, cv::COLORMAP_JET);
  const cv::Vec3b c = color.at<cv::Vec3b>(0, 0);
  return {double(c[0]), double(c[1]), double(c[2])};
}

cv::Mat DrawMatchPicture(const cv::Mat& gray0, const cv::Mat& gray1, const std::vector<Eigen::Vector2d>& keypoints0,
                         const std::vector<Eigen::Vector2d>& keypoints1, const std::vector<PictureMatch>& matches,
                         const std::string& what) {
  SG_CHECK(gray0.type() == CV_8U && gray1.type() == CV_8U, what, ": match pictures need 8-bit grey images");
  const int height = std::max(gray0.rows, gray1.rows);
  cv::Mat canvas(height, gray0.cols + gray1.cols, CV_8UC3, cv::Scalar::all(255));
  cv::cvtColor(gray0, canvas(cv::Rect(0, 0, gray0.cols, gray0.rows)), cv::COLOR_GRAY2BGR);
  cv::cvtColor(gray1, canvas(cv::Rect(gray0.cols, 0, gray1.cols, gray1.rows)), cv::COLOR_GRAY2BGR);
  const int thickness = std::max(1, height / 600);
  for (const PictureMatch& m : matches) {
    SG_CHECK(m.index0 >= 0 && static_cast<size_t>(m.index0) < keypoints0.size() && m.index1 >= 0 &&
                 static_cast<size_t>(m.index1) < keypoints1.size(),
             what, ": match ", m.index0, " -> ", m.index1, " is out of range (", keypoints0.size(), " and ",
             keypoints1.size(), " keypoints)");
    const Eigen::Vector2d& a = keypoints0[m.index0];
    const Eigen::Vector2d& b = keypoints1[m.index1];
    cv::line(canvas, cv::Point2d(a.x(), a.y()), cv::Point2d(b.x() + gray0.cols, b.y()), m.color, thickness,
             cv::LINE_AA);
  }
  return canvas;
}

std::string JpegDataUri(const cv::Mat& image, int long_side, int quality) {
  SG_CHECK(!image.empty(), "JpegDataUri: empty image");
  cv::Mat small = image;
  const int side = std::max(image.cols, image.rows);
  if (side > long_side) {
    const double s = static_cast<double>(long_side) / side;
    cv::resize(image, small, cv::Size(), s, s, cv::INTER_AREA);
  }
  std::vector<uint8_t> bytes;
  SG_CHECK(cv::imencode(".jpg", small, bytes, {cv::IMWRITE_JPEG_QUALITY, quality}),
           "JpegDataUri: JPEG encoding failed");
  return "data:image/jpeg;base64," + Base64Encode(bytes);
}

}  // namespace sceneglue
